"""Typer options generated from a config dataclass, as CleanRL's `Args` gives tyro flags.

One option per field: its name (`memory_size` -> `--memory-size`), type and default come from
the field, its help from the docstring under it, and `min`/`max` from its `metadata`. So a new
hyperparameter is one edit, in the dataclass.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import textwrap
import typing
from collections.abc import Callable, Collection, Mapping
from typing import Any, TypeVar

import typer

F = TypeVar("F", bound=Callable[..., Any])
FieldPath = tuple[str, ...]
"""A field's place in nested configs: ("dqn", "r_t") is `settings.dqn.r_t`."""


def field_docs(cls: type) -> dict[str, str]:
    """Each field's docstring (the string literal under it), folded into one line."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            source = inspect.getsource(klass)
        except (OSError, TypeError):  # defined where no source is kept (a REPL, say)
            continue
        body = ast.parse(textwrap.dedent(source)).body[0]
        assert isinstance(body, ast.ClassDef)
        for node, after in zip(body.body, body.body[1:], strict=False):
            if (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)
                    and isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant)
                    and isinstance(after.value.value, str)):
                docs[node.target.id] = " ".join(after.value.value.split())
    return docs


@dataclasses.dataclass(frozen=True)
class _Flag:
    path: FieldPath
    annotation: Any
    option: Any


def _flags(cls: type, prefix: FieldPath, exclude: Collection[str], aliases: Mapping[str, str],
           limits: Mapping[str, Mapping[str, Any]]) -> list[_Flag]:
    hints, docs = typing.get_type_hints(cls), field_docs(cls)
    flags: list[_Flag] = []
    for f in dataclasses.fields(cls):
        path = (*prefix, f.name)
        dotted = ".".join(path)
        if dotted in exclude:
            continue
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            flags += _flags(kind, path, exclude, aliases, limits)  # type: ignore[arg-type]
            continue
        if f.default is dataclasses.MISSING:
            raise TypeError(f"{cls.__name__}.{f.name} needs a default to become an option")
        bounds = {k: v for k, v in {**f.metadata, **limits.get(dotted, {})}.items()
                  if k in ("min", "max")}
        decls = [f"--{f.name.replace('_', '-')}"]
        if dotted in aliases:
            decls.append(aliases[dotted])
        if kind is bool:
            decls = [f"{decls[0]}/--no-{decls[0][2:]}"]
        option = typer.Option(f.default, *decls, help=docs.get(f.name),
                              rich_help_panel=f"Hyperparameters ({cls.__name__})", **bounds)
        flags.append(_Flag(path, kind, option))
    return flags


def _build(cls: type, prefix: FieldPath, values: Mapping[FieldPath, Any]) -> Any:
    kwargs: dict[str, Any] = {}
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        path = (*prefix, f.name)
        if path in values:
            kwargs[f.name] = values[path]
        elif dataclasses.is_dataclass(hints[f.name]):
            kwargs[f.name] = _build(hints[f.name], path, values)
    return cls(**kwargs)


def config_options(param: str, cls: type, *, exclude: Collection[str] = (),
                   aliases: Mapping[str, str] | None = None,
                   limits: Mapping[str, Mapping[str, Any]] | None = None) -> Callable[[F], F]:
    """Replace a command's parameter `param` (a `cls`) by one option per field of `cls`.

    The command still receives one `cls` instance. Fields that are dataclasses are flattened
    (their fields become options too). `exclude` names fields left at their defaults, dotted
    for nested ones ("dqn.r_t"); `aliases` gives a field a second flag name ("--warmup");
    `limits` adds `min`/`max` to fields whose metadata lacks them.
    """

    def decorate(func: F) -> F:
        sig = inspect.signature(func, eval_str=True)
        if param not in sig.parameters:
            raise TypeError(f"{func.__name__} has no parameter {param!r}")
        flags = _flags(cls, (), exclude, aliases or {}, limits or {})
        kept = [p for p in sig.parameters.values() if p.name != param]
        names = [p.name for p in kept] + [fl.path[-1] for fl in flags]
        if len(set(names)) != len(names):
            clash = sorted({n for n in names if names.count(n) > 1})
            raise TypeError(f"{func.__name__}: options {clash} come twice; exclude one")
        added = [inspect.Parameter(fl.path[-1], inspect.Parameter.KEYWORD_ONLY,
                                   default=fl.option, annotation=fl.annotation) for fl in flags]

        @functools.wraps(func)
        def command(*args: Any, **kwargs: Any) -> Any:
            values = {fl.path: kwargs.pop(fl.path[-1]) for fl in flags}
            return func(*args, **kwargs, **{param: _build(cls, (), values)})

        params = kept + added
        command.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]
        command.__annotations__ = {p.name: p.annotation for p in params}
        command.__annotations__["return"] = sig.return_annotation
        return command  # type: ignore[return-value]

    return decorate
