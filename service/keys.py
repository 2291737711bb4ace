"""API keys and what each may do: roles on agents, as MLflow's auth grants permissions per
registered model.

Roles: `read` (reads, /explain), `robot` (/explain with an `episode_id`, which records
statements; outcome reports; driving the live view) and `manage` (register, change and delete
agents, versions and aliases; studies and the ratings' exports). `robot` and `manage` include
`read`.

Keys come from two places, read once when the app is made:

- `XRL_API_KEYS`: comma-separated keys, each with every role on every agent (as before
  scoped keys existed);
- `XRL_API_KEYS_FILE`: a TOML file of named, scoped keys, one table each, the key itself or
  only its SHA-256 (so that the file need not hold the secret)::

      [keys.nav-robot]
      sha256 = "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08"
      roles = ["robot"]
      agents = ["navigation-deterministic"]   # omitted or ["*"]: every agent

No key at all is local mode (service.cli serves it on loopback addresses only), in which the
local user may do everything.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, get_args

Role = Literal["read", "robot", "manage"]
ROLES: tuple[Role, ...] = get_args(Role)
_IMPLIED: dict[str, frozenset[str]] = {"read": frozenset({"read"}),
                                       "robot": frozenset({"read", "robot"}),
                                       "manage": frozenset({"read", "manage"})}
_SHA256 = re.compile(r"^[0-9a-f]{64}$")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")


def digest(token: str) -> bytes:
    return hashlib.sha256(token.encode()).digest()


@dataclass(frozen=True)
class ApiKey:
    """One key: its name (in logs and errors, never the secret), the SHA-256 of the secret,
    its roles (with those they include) and its agents (None: every agent)."""

    name: str
    digest: bytes
    roles: frozenset[str]
    agents: frozenset[str] | None = None

    @property
    def id(self) -> str:
        """A stable identifier of the key for counters (rate limits, caps): not the secret."""
        return self.digest[:16].hex()

    def can(self, role: Role, agent: str | None) -> bool:
        """Whether the key has `role` on `agent` (None: on every agent, e.g. an export of
        all agents' ratings)."""
        if role not in self.roles:
            return False
        if self.agents is None:
            return True
        return agent is not None and agent in self.agents

    def can_some(self, role: Role) -> bool:
        """Whether the key has `role` on at least one agent (listing, docs, metrics)."""
        return role in self.roles and (self.agents is None or bool(self.agents))

    def describe(self) -> str:
        agents = "every agent" if self.agents is None else ", ".join(sorted(self.agents))
        return f"API key {self.name!r} (roles {', '.join(sorted(self.roles))} on {agents})"


LOCAL = ApiKey(name="local", digest=b"", roles=frozenset(ROLES))
"""The local user of local mode (no key configured): every role on every agent."""


class KeyFileError(ValueError):
    pass


def _roles(names: Iterable[str]) -> frozenset[str]:
    out: set[str] = set()
    for r in names:
        out |= _IMPLIED[r]
    return frozenset(out)


def plain_keys(api_keys: str) -> list[ApiKey]:
    """The keys of XRL_API_KEYS: every role on every agent."""
    tokens = [k.strip() for k in api_keys.split(",") if k.strip()]
    return [ApiKey(name=f"XRL_API_KEYS[{i}]", digest=digest(t), roles=frozenset(ROLES))
            for i, t in enumerate(tokens)]


def file_keys(path: str | Path) -> list[ApiKey]:
    """The scoped keys of an XRL_API_KEYS_FILE; a mistake is a KeyFileError naming the key
    and the field (the service does not start)."""
    where = f"XRL_API_KEYS_FILE={str(path)!r}"
    try:
        doc = tomllib.loads(Path(path).read_text())
    except OSError as e:
        raise KeyFileError(f"{where}: cannot be read ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise KeyFileError(f"{where}: not valid TOML: {e}") from None
    unknown = set(doc) - {"keys"}
    if unknown:
        raise KeyFileError(f"{where}: unknown top-level entries {sorted(unknown)}; expected "
                           "[keys.<name>] tables")
    tables = doc.get("keys", {})
    if not isinstance(tables, dict):
        raise KeyFileError(f"{where}: `keys` must be tables, [keys.<name>]")
    out = []
    for name, entry in tables.items():
        at = f"{where}: keys.{name}"
        if not _NAME.match(name):
            raise KeyFileError(f"{at}: the name must be letters, digits, . _ - (64 at most)")
        if not isinstance(entry, dict):
            raise KeyFileError(f"{at}: expected a table with `key` or `sha256`, `roles`")
        fields = set(entry) - {"key", "sha256", "roles", "agents"}
        if fields:
            raise KeyFileError(f"{at}: unknown fields {sorted(fields)}; expected key or sha256, "
                               "roles, agents")
        if ("key" in entry) == ("sha256" in entry):
            raise KeyFileError(f"{at}: give the key as exactly one of `key` or `sha256`")
        if "key" in entry:
            if not isinstance(entry["key"], str) or not entry["key"].strip():
                raise KeyFileError(f"{at}.key: expected a non-empty string")
            key_digest = digest(entry["key"].strip())
        else:
            if not isinstance(entry["sha256"], str) or not _SHA256.match(entry["sha256"]):
                raise KeyFileError(f"{at}.sha256: expected 64 lowercase hex digits, the "
                                   "SHA-256 of the key")
            key_digest = bytes.fromhex(entry["sha256"])
        roles = entry.get("roles")
        if (not isinstance(roles, list) or not roles
                or any(r not in ROLES for r in roles)):
            raise KeyFileError(f"{at}.roles: expected a list of roles from {list(ROLES)}")
        agents = entry.get("agents", ["*"])
        if (not isinstance(agents, list) or not agents
                or any(not isinstance(a, str) or not (a == "*" or _NAME.match(a))
                       for a in agents)):
            raise KeyFileError(f"{at}.agents: expected a list of agent names, or [\"*\"] for "
                               "every agent")
        out.append(ApiKey(name=name, digest=key_digest, roles=_roles(roles),
                          agents=None if "*" in agents else frozenset(agents)))
    return out


class KeyRing:
    """Every key of the service; empty in local mode."""

    def __init__(self, keys: Iterable[ApiKey]):
        self.keys = tuple(keys)
        seen: dict[bytes, str] = {}
        for k in self.keys:
            if k.digest in seen:
                raise KeyFileError(f"keys {seen[k.digest]!r} and {k.name!r} are the same key")
            seen[k.digest] = k.name

    @classmethod
    def of(cls, api_keys: str, api_keys_file: str = "") -> KeyRing:
        scoped = file_keys(api_keys_file) if api_keys_file else []
        if api_keys_file and not scoped:  # not local mode by mistake: refuse to start
            raise KeyFileError(f"XRL_API_KEYS_FILE={api_keys_file!r} has no [keys.<name>]")
        return cls([*plain_keys(api_keys), *scoped])

    def __bool__(self) -> bool:
        return bool(self.keys)
