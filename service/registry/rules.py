"""The rules that the registry's writers and /explain's readers share, each in one place:
aliases and `latest`, which version a request gets, which methods a version can answer, and
which method leads an explanation."""

from __future__ import annotations

from collections.abc import Collection, Sequence

from service import errors
from xrl_core.success.estimators import METHODS

LATEST = "latest"
"""Kept by the service: always the newest version."""
PRODUCTION = "production"
"""The version a request that names none gets, when it is set; else `latest`."""
METHOD_ORDER = METHODS
"""The methods in the order answers list them (the core's estimators')."""
BEST_CALIBRATED = "best_calibrated"
"""An agent's default method that picks, per version, the best-calibrated one."""


def check_settable(alias: str, field: str | Sequence[str | int]) -> None:
    """Refuse `latest` as an alias a client points somewhere."""
    if alias == LATEST:
        raise errors.InvalidInput(field, "`latest` is maintained by the service (it always "
                                  "points to the newest version) and cannot be set")


def version_number(aliases: dict[str, int], versions: Collection[int], agent: str,
                   version: int | None = None, alias: str | None = None) -> int:
    """The version a request for `agent` gets: the one it names (which `alias` must point at,
    when it names both), else its alias's, else `production`, else `latest`.

    `aliases` includes `latest` whenever the agent has a version.
    """
    if version is not None:
        if version not in versions:
            raise errors.UnknownVersion(agent, version)
        if alias is not None and aliases.get(alias) != version:
            if alias not in aliases:
                raise errors.UnknownAlias(agent, alias)
            raise errors.Conflict(f"alias {alias!r} of agent {agent!r} points to version "
                                  f"{aliases[alias]}, not {version}")
        return version
    if alias is not None:
        if alias not in aliases:
            if not aliases:
                raise errors.NoVersion(agent)
            raise errors.UnknownAlias(agent, alias)
        return aliases[alias]
    for name in (PRODUCTION, LATEST):
        if name in aliases:
            return aliases[name]
    raise errors.NoVersion(agent)


def methods_of(has_success_estimate: bool, has_memory: bool) -> list[str]:
    """The methods a version can answer: introspection always (it needs only Q-values),
    learning with a P-table or a success head, memory with memory counts."""
    present = {"introspection": True, "learning": has_success_estimate, "memory": has_memory}
    return [m for m in METHOD_ORDER if present[m]]


def lead_method(asked: Sequence[str] | None, default_method: str, available: Sequence[str]) -> str:
    """The method an explanation's sentences quote: the first asked for, else the agent's
    default where the version has it, else introspection."""
    if asked:
        return asked[0]
    return default_method if default_method in available else "introspection"
