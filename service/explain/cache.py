"""The two caches of a worker: loaded agents (`AgentCache`) and made answers (`AnswerCache`).

/explain never reads or deserialises artifacts per request: a loaded agent stays here until
its stamp row (service.explain.freshness) says that its versions or aliases changed; a
change of its memory counts (episodes) reloads only the counts.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sized
from dataclasses import dataclass, field
from typing import Any

from sqlalchemy import Engine, select
from sqlalchemy.orm import Session, sessionmaker

from service import errors
from service.db import session_factory
from service.explain.answer import Answer
from service.explain.freshness import CoalescedStamps, SqliteStamps, pooled_stamps
from service.explain.kinds import load_version
from service.explain.loaded import (
    AgentDef,
    LoadedVersion,
    load_memory,
    reissued,
)
from service.models import Agent, Alias, Version
from service.registry.rules import LATEST, version_number
from service.runtime.observability import CACHE, child
from service.settings import ModelLimits, RunLimits


@dataclass(frozen=True)
class Made:
    """An answer and its body, as the answer cache keeps them."""

    answer: Answer
    body: bytes

    def __len__(self) -> int:
        return 2 * len(self.body)  # the value holds about what its body does, once more


@dataclass
class AgentEntry:
    definition: AgentDef
    stamp: int
    created: Any
    """The agent row's created_at: tells a deleted agent from a new one of the same name."""
    aliases: dict[str, int]
    version_ids: dict[int, int]
    versions: dict[int, LoadedVersion] = field(default_factory=dict)


class AnswerCache:
    """The last `size` answers of /explain, least recently used out, and at most `max_bytes`
    of them (answers and keys) at once.

    An answer is a pure function of the version's tables, the memory counts and the request,
    so the key holds the loaded version's `token` (a new one whenever the agent's stamp makes
    it load again) and its memory stamp beside the request's own fields: a new version, alias
    or episode is never hidden.
    Robots ask about the same few states again and again; this spares recomputing them.
    """

    ENTRY_OVERHEAD = 200
    """Bytes an entry costs beside its answer and the text of its key (the dict slot, the
    tuple, the bytes object's header): an estimate, on the safe side."""

    def __init__(self, size: int, max_bytes: int = 64 * 1024 * 1024):
        self.size = size
        self.max_bytes = max_bytes
        self.bytes = 0
        self._answers: OrderedDict[tuple[Any, ...], tuple[Sized, int]] = OrderedDict()

    def get(self, key: tuple[Any, ...]) -> Any:
        found = self._answers.get(key)
        if found is None:
            return None
        self._answers.move_to_end(key)
        return found[0]

    @classmethod
    def cost(cls, key: tuple[Any, ...], answer: Sized) -> int:
        text = sum(len(x) if isinstance(x, str | bytes) else
                   sum(len(y) + 50 for y in x) if isinstance(x, tuple) else 8 for x in key)
        return cls.ENTRY_OVERHEAD + len(answer) + text

    def put(self, key: tuple[Any, ...], answer: Sized) -> None:
        if self.size <= 0:
            return
        cost = self.cost(key, answer)
        if cost > self.max_bytes:
            return
        old = self._answers.pop(key, None)
        if old is not None:
            self.bytes -= old[1]
        self._answers[key] = (answer, cost)
        self.bytes += cost
        while len(self._answers) > self.size or self.bytes > self.max_bytes:
            _, (_, c) = self._answers.popitem(last=False)
            self.bytes -= c


_NOT_READ = object()


class AgentCache:
    """In-process cache of loaded agents keyed by name, then version number."""

    def __init__(self, engine: Engine, sessions: sessionmaker[Session] | None = None,
                 runtime: str = "onnx", limits: ModelLimits | None = None,
                 run_limits: RunLimits | None = None, deadlines: Any = None):
        """`sessions`: the app's session factory (service.db.session_factory of `engine`);
        `runtime`: what Q-networks compute on (XRL_NETWORK_RUNTIME); `limits`, `run_limits`
        and `deadlines`: the budgets and watchdog of ONNX models (service.explain.runner)."""
        self.engine = engine
        self.runtime = runtime
        self.limits, self.run_limits, self.deadlines = limits, run_limits, deadlines
        self.sessions = sessions or session_factory(engine)
        self._fresh: CoalescedStamps | SqliteStamps = (
            CoalescedStamps(engine.url) if engine.dialect.name == "postgresql"
            else SqliteStamps(engine))
        self._entries: dict[str, AgentEntry] = {}
        self._lock = threading.Lock()
        self.loads = 0
        """How many times artifacts were read from the database (tests watch it)."""

    @property
    def coalesced(self) -> CoalescedStamps | None:
        return self._fresh if isinstance(self._fresh, CoalescedStamps) else None

    def action_count(self, name: str, default: int) -> int:
        """The number of actions of `name` when it is loaded already, else `default`."""
        entry = self._entries.get(name)
        return len(entry.definition.action_ids) if entry is not None else default

    def clear(self) -> None:
        self._entries.clear()

    async def stamps(self, name: str) -> Any:
        """The stamp row of `name` for a request on the event loop, read after the request
        arrived: coalesced on PostgreSQL, from the kept connection on SQLite (a look at shared
        memory, no query, when nothing changed)."""
        if isinstance(self._fresh, CoalescedStamps):
            return await self._fresh.get(name)
        return self._fresh.get(name)

    def loaded(self, name: str, version: int | None, alias: str | None, row: Any) -> bool:
        """Whether `get` with the stamp row `row` answers from memory, reading nothing from
        the database and building no model (else /explain calls it in the thread pool)."""
        entry = self._entries.get(name)
        if row is None:
            return True
        if entry is None or self._stale(entry, row):
            return False
        try:
            number = version_number(entry.aliases, entry.version_ids.keys(), name, version,
                                    alias)
        except errors.ServiceError:
            return True  # get raises the same, from memory
        lv = entry.versions.get(number)
        return lv is not None and (lv.memory_stamp == row[2] or not entry.definition.discrete)

    @staticmethod
    def _stale(entry: AgentEntry, row: Any) -> bool:
        agent_id, stamp, _, created = row
        return bool(entry.definition.id != agent_id or entry.stamp != stamp
                    or entry.created != created)

    def get(self, name: str, version: int | None, alias: str | None,
            row: Any = _NOT_READ) -> tuple[AgentDef, LoadedVersion]:
        """The agent's definition and loaded version; `row` is its stamp row when the caller
        read it already (`stamps`, on the event loop), else it is read here."""
        if row is _NOT_READ:
            row = pooled_stamps(self.engine, name)
        if row is None:
            self._entries.pop(name, None)
            raise errors.UnknownAgent(name)
        agent_id, stamp, memory_stamp, created = row
        entry = self._entries.get(name)
        if entry is None or self._stale(entry, row):
            child(CACHE, "miss").inc()
            with self._lock:
                old = self._entries.get(name)
                entry = self._load_entry(name, agent_id, stamp, created)
                if old is not None and old.definition.id == agent_id and old.created == created:
                    # The same agent: its versions are immutable (an alias moved, say), so
                    # their loaded models are kept rather than built again, each under a new
                    # token (answers made from the old entry are not reused).
                    for n, kept in old.versions.items():
                        if entry.version_ids.get(n) == kept.id:
                            entry.versions[n] = reissued(kept)
                self._entries[name] = entry
        else:
            child(CACHE, "hit").inc()
        number = version_number(entry.aliases, entry.version_ids.keys(), name, version, alias)
        lv = entry.versions.get(number)
        if lv is None:
            with self._lock, self.sessions() as session:
                lv = entry.versions.get(number)  # another thread may have loaded it meanwhile
                if lv is None:
                    self.loads += 1
                    lv = load_version(session, entry.definition, entry.version_ids[number],
                                      number, self.runtime, self.limits, self.run_limits,
                                      self.deadlines)
                    entry.versions[number] = lv
        if lv.memory_stamp != memory_stamp and entry.definition.discrete:
            with self._lock, self.sessions() as session:
                load_memory(session, entry.definition, lv, memory_stamp)
        return entry.definition, lv

    def _load_entry(self, name: str, agent_id: int, stamp: int, created: Any) -> AgentEntry:
        with self.sessions() as s:
            a = s.get(Agent, agent_id)
            if a is None:  # deleted since its stamp row was read
                raise errors.UnknownAgent(name)
            versions = dict(s.execute(select(Version.number, Version.id)
                                      .where(Version.agent_id == agent_id)).all())
            aliases = dict(s.execute(select(Alias.name, Version.number)
                                     .join(Version, Alias.version_id == Version.id)
                                     .where(Alias.agent_id == agent_id)).all())
            definition = AgentDef.of(a)
        # Each SELECT sees the database as it is then (read committed; SQLite's reads run
        # one by one): an alias may already point at a version the first read did not see.
        # Such an entry is stale anyway (its stamp is older), so the next request reloads it.
        aliases = {a: n for a, n in aliases.items() if n in versions}
        if versions:
            aliases[LATEST] = max(versions)
        return AgentEntry(definition, stamp, created, aliases, versions)
