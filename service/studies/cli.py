"""`xrl study create FILE`: a study from its definition file (YAML), in the settings' database,
as PUT /v1/studies/{name} makes it from the same document as JSON."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

app = typer.Typer(help="User studies: made from a definition file (YAML).",
                  no_args_is_help=True)


def read_definition(file: Path) -> tuple[str | None, dict[str, Any]]:
    """The file's `name` (if it has one) and the rest: the body of PUT /v1/studies/{name}."""
    try:
        import yaml
    except ImportError:
        typer.echo("reading a study file needs PyYAML: pip install 'xrl-explain[studies]'",
                   err=True)
        raise typer.Exit(1) from None
    try:
        doc = yaml.safe_load(file.read_text())
    except (OSError, yaml.YAMLError) as e:
        typer.echo(f"{file}: {e}", err=True)
        raise typer.Exit(1) from None
    if not isinstance(doc, dict):
        typer.echo(f"{file}: a study file is a mapping (agent:, states:, design:, ...)",
                   err=True)
        raise typer.Exit(1)
    name = doc.pop("name", None)
    return (str(name) if name is not None else None), doc


@app.command("create")
def create(file: Path = typer.Argument(..., help="The study's definition (YAML)."),  # noqa: B008
           name: str | None = typer.Option(None, help="The study's name (default: the "
                                           "file's `name`, else its stem).")) -> None:
    """Create a study from its definition file, or change one no participant has started."""
    from pydantic import ValidationError

    from service import errors
    from service.cli import database
    from service.db import session_factory
    from service.explain.cache import AgentCache
    from service.schemas.studies import StudyCreate
    from service.studies import flow

    named, doc = read_definition(file)
    study = name or named or file.stem
    try:
        body = StudyCreate.model_validate(doc)
    except ValidationError as e:
        for err in e.errors():
            where = ".".join(str(x) for x in err["loc"]) or "(file)"
            typer.echo(f"{file}: {where}: {err['msg']}", err=True)
        raise typer.Exit(1) from None
    with database() as (_, engine):
        try:
            with session_factory(engine)() as s:
                st, created = flow.create_study(s, AgentCache(engine), study, body)
                version = st.version
        except errors.ServiceError as e:
            typer.echo(f"{file}: {e.message}", err=True)
            raise typer.Exit(1) from None
        finally:
            engine.dispose()
    typer.echo(f"study {study!r} {'created' if created else 'changed'}: version {version}, "
               f"participants at /study/{study}?token=... (POST /v1/studies/{study}/"
               "participants invites one)")
