"""Loaded agents, their cache, and the vectorised explanation of a batch of states.

/explain never reads or deserialises artifacts per request: a loaded agent stays in an
in-process cache until the agent's `stamp` (versions, aliases) changes, which every request
checks, reading the stamps after it arrived (on SQLite only when the database changed; on
PostgreSQL one query serves the requests waiting together), so several worker processes stay
correct. Memory counts, which every episode upload changes, have their own `memory_stamp`: a
change reloads only the counts.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import json
import os
import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy import Engine, bindparam, select
from sqlalchemy.exc import OperationalError
from sqlalchemy.orm import Session

from service import errors, fastjson
from service.models import Agent, Alias, Artifact, Version
from service.networks import decode_png, to_input
from service.observability import CACHE, child
from service.registry import (
    LATEST,
    MEMORY_KINDS,
    ArtifactCorrupt,
    default_version,
    npy_to_array,
    sha256,
)
from xrl_core.agents.policy import softmax_policy
from xrl_core.explain import Style, Templates, explain_rows, sentence_pieces
from xrl_core.success import (
    METHODS,
    IntrospectionEstimator,
    LearningEstimator,
    MemoryEstimator,
    estimated_distance,
)


@dataclass
class AgentDef:
    """What an agent's explanations need from its definition, read once per stamp."""

    id: int
    name: str
    action_ids: list[str]
    phrases: list[str]
    templates: Templates
    observation: dict[str, Any]
    labels: list[str] | None
    label_index: dict[str, int]
    r_t: float
    sigma: float
    gamma: float
    temperature: float | None
    r_min: float | None
    default_method: str
    min_evidence: int

    def __post_init__(self) -> None:
        esc = fastjson.escape
        t = self.templates
        self.json_templates = Templates(esc(t.goal), tuple(esc(x) for x in t.phrases),
                                        tuple(esc(x) for x in t.gerunds))
        """The same templates with JSON-escaped words, for sentences written into JSON."""
        self._json_labels: NDArray[np.object_] | None = None
        self._json_places: NDArray[np.object_] | None = None

    def json_labels(self) -> NDArray[np.object_]:
        if self._json_labels is None:
            self._json_labels = _objects(
                [fastjson.js(x).encode() for x in self.labels or []])
        return self._json_labels

    def json_places(self) -> NDArray[np.object_]:
        if self._json_places is None:
            self._json_places = _objects(
                [fastjson.escape("from " + x).encode() for x in self.labels or []])
        return self._json_places

    @property
    def discrete(self) -> bool:
        return bool(self.observation["type"] == "discrete")

    @property
    def n_states(self) -> int:
        return int(self.observation.get("n", 0))


_LOADS = itertools.count()


@dataclass
class LoadedVersion:
    """A version's artifacts, deserialised and checked against their sha256 once."""

    id: int
    number: int
    kind: str
    introspection: IntrospectionEstimator
    q_table: NDArray[np.float64] | None = None
    learning: LearningEstimator | None = None
    net: Any = None
    architecture: str | None = None
    success_head: bool = False
    memory: MemoryEstimator | None = None
    memory_stamp: int = -1
    token: int = field(default_factory=lambda: next(_LOADS))
    """Unique to this load in this process: answers made from it are keyed by it."""

    @property
    def methods(self) -> list[str]:
        out = ["introspection"]
        if self.learning is not None or self.success_head:
            out.insert(0, "learning")
        if self.memory is not None:
            out.insert(0, "memory")
        return out


@dataclass
class AgentEntry:
    definition: AgentDef
    stamp: int
    aliases: dict[str, int]
    version_ids: dict[int, int]
    versions: dict[int, LoadedVersion] = field(default_factory=dict)
    created: Any = None


# created_at tells a deleted agent from a new one of the same name: SQLite reuses row ids.
_STAMP = (select(Agent.id, Agent.stamp, Agent.memory_stamp, Agent.created_at)
          .where(Agent.name == bindparam("name")))


class AnswerCache:
    """The last `size` answers of /explain, least recently used out.

    An answer is a pure function of the version's tables, the memory counts and the request,
    so the key holds the loaded version's `token` (a new one whenever the agent's stamp makes
    it load again) and its memory stamp beside the request's own fields: a new version, alias
    or episode is never hidden.
    Robots ask about the same few states again and again; this spares recomputing them.
    """

    def __init__(self, size: int):
        self.size = size
        self._answers: OrderedDict[tuple[Any, ...], bytes] = OrderedDict()

    def get(self, key: tuple[Any, ...]) -> bytes | None:
        answer = self._answers.get(key)
        if answer is not None:
            self._answers.move_to_end(key)
        return answer

    def put(self, key: tuple[Any, ...], answer: bytes) -> None:
        if self.size <= 0:
            return
        self._answers[key] = answer
        if len(self._answers) > self.size:
            self._answers.popitem(last=False)


class CoalescedStamps:
    """PostgreSQL: the stamp rows of every agent that requests waiting at the same time ask
    about, in one query on an asynchronous connection of the event loop.

    A query is a network round trip, which on the same machine costs more than the rest of a
    cached answer. Requests that arrive while one query is out wait for the next, sent when it
    returns, so each request still gets rows read after it arrived (a version committed
    before the request was sent is seen, on every worker), and a loaded worker sends one
    query per round trip instead of one per request.
    """

    SQL = ("SELECT name, id, stamp, memory_stamp, created_at FROM agents "
           "WHERE name = ANY(%s)")

    def __init__(self, url: Any):
        self.conninfo = url.set(drivername="postgresql").render_as_string(hide_password=False)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._conn: Any = None
        self._waiting: tuple[asyncio.Future[dict[str, Any]], set[str]] | None = None
        self._task: asyncio.Task[None] | None = None
        self.queries = 0
        """Queries sent (tests watch it)."""

    async def get(self, name: str) -> Any:
        loop = asyncio.get_running_loop()
        if loop is not self._loop:  # a new event loop (tests start several): start afresh
            self._loop, self._conn, self._waiting, self._task = loop, None, None, None
        if self._waiting is None:
            self._waiting = (loop.create_future(), set())
        rows, names = self._waiting
        names.add(name)
        if self._task is None:
            self._task = loop.create_task(self._run())
        return (await rows).get(name)

    async def _run(self) -> None:
        try:
            while self._waiting is not None:
                rows, names = self._waiting
                self._waiting = None  # who comes now waits for the next query
                try:
                    rows.set_result(await self._query(sorted(names)))
                except Exception as e:  # every waiting request gets the error (a 503)
                    rows.set_exception(e)
        finally:
            self._task = None

    async def _query(self, names: list[str]) -> dict[str, Any]:
        import psycopg

        try:
            if self._conn is None or self._conn.closed:
                self._conn = await psycopg.AsyncConnection.connect(
                    self.conninfo, autocommit=True, connect_timeout=10)
            cur = await self._conn.execute(self.SQL, (names,))
            self.queries += 1
            return {row[0]: row[1:] for row in await cur.fetchall()}
        except psycopg.Error as e:
            conn, self._conn = self._conn, None
            if conn is not None:
                with contextlib.suppress(Exception):
                    await conn.close()
            # As the pool's errors are: the 503 handler answers it, the next query reconnects.
            raise OperationalError(self.SQL, None, e) from e


_NOT_READ = object()


class AgentCache:
    """In-process cache of loaded agents keyed by name, then version number."""

    def __init__(self, engine: Engine):
        self.engine = engine
        self.coalesced = (CoalescedStamps(engine.url) if engine.dialect.name == "postgresql"
                          else None)
        self._entries: dict[str, AgentEntry] = {}
        self._lock = threading.Lock()
        self._local = threading.local()
        self.loads = 0
        """How many times artifacts were read from the database (tests watch it)."""

    def _stamps(self, name: str) -> Any:
        """The stamp row (id, stamp, memory_stamp, created_at) of an agent, read now on a
        pooled connection: for the sync routes, which run in a thread pool."""
        with self.engine.connect() as pooled:
            return pooled.execute(_STAMP, {"name": name}).first()

    def _sqlite_stamps(self, name: str) -> Any:
        """The stamp row for a request on the event loop (SQLite), read again only when the
        database changed.

        The event loop keeps a connection open in autocommit: no pool checkout, no ROLLBACK
        on return, no old snapshot. SQLite tells a connection whether any other one committed
        since it last asked (PRAGMA data_version, a look at the WAL index in shared memory,
        other processes included), and this one only reads; the version is asked before the
        rows are read, so a commit in between makes the next request read them again. A
        failed read drops the connection; the error goes on to the 503 handler and the next
        request connects afresh.
        """
        conn = getattr(self._local, "conn", None)
        if conn is not None and not self._still_there(conn):
            conn = None
        if conn is None:
            conn = self.engine.connect().execution_options(isolation_level="AUTOCOMMIT")
            self._local.conn = conn
            self._local.seen = (None, {})
        try:
            sqlite: Any = conn.connection.driver_connection
            version = sqlite.execute("PRAGMA data_version").fetchone()[0]
            seen_version, rows = self._local.seen
            if version != seen_version:
                rows = {}
                self._local.seen = (version, rows)
            if name not in rows:
                if len(rows) >= 1024:  # names asked about, unknown ones too: keep it bounded
                    rows.clear()
                rows[name] = conn.execute(_STAMP, {"name": name}).first()
            return rows[name]
        except Exception:
            self._local.conn = None
            conn.invalidate()
            raise

    def _still_there(self, conn: Any) -> bool:
        # The pool's checkout check (service.db) sees a vanished SQLite file only on
        # checkout; a kept connection would go on reading the unlinked file.
        path = self.engine.url.database
        if self.engine.url.get_backend_name() != "sqlite" or not path or path == ":memory:":
            return True
        if os.path.exists(path):
            return True
        self._local.conn = None
        conn.invalidate()
        return False

    def clear(self) -> None:
        self._entries.clear()

    async def stamps(self, name: str) -> Any:
        """The stamp row of `name` for a request on the event loop, read after the request
        arrived: coalesced on PostgreSQL, from the kept connection on SQLite (a look at shared
        memory, no query, when nothing changed)."""
        if self.coalesced is not None:
            return await self.coalesced.get(name)
        return self._sqlite_stamps(name)

    def get(self, name: str, version: int | None, alias: str | None,
            row: Any = _NOT_READ) -> tuple[AgentDef, LoadedVersion]:
        """The agent's definition and loaded version; `row` is its stamp row when the caller
        read it already (`stamps`, on the event loop), else it is read here."""
        if row is _NOT_READ:
            row = self._stamps(name)
        if row is None:
            self._entries.pop(name, None)
            raise errors.UnknownAgent(name)
        agent_id, stamp, memory_stamp, created = row
        entry = self._entries.get(name)
        if (entry is None or entry.definition.id != agent_id or entry.stamp != stamp
                or entry.created != created):
            child(CACHE, "miss").inc()
            with self._lock:
                entry = self._load_entry(agent_id, stamp)
                entry.created = created
                self._entries[name] = entry
        else:
            child(CACHE, "hit").inc()
        if version is not None:
            number = version
            if number not in entry.version_ids:
                raise errors.UnknownVersion(name, number)
            if alias is not None and entry.aliases.get(alias) != number:
                if alias not in entry.aliases:
                    raise errors.UnknownAlias(name, alias)
                raise errors.Conflict(f"alias {alias!r} of agent {name!r} points to version "
                                      f"{entry.aliases[alias]}, not {number}")
        elif alias is not None:
            if alias not in entry.aliases:
                if not entry.aliases:
                    raise errors.NoVersion(name)
                raise errors.UnknownAlias(name, alias)
            number = entry.aliases[alias]
        else:
            number = default_version(entry.aliases, name)
        lv = entry.versions.get(number)
        if lv is None:
            with self._lock:
                lv = self._load_version(entry, number)
                entry.versions[number] = lv
        if lv.memory_stamp != memory_stamp and entry.definition.discrete:
            with self._lock:
                self._load_memory(entry.definition, lv, memory_stamp)
        return entry.definition, lv

    def _load_entry(self, agent_id: int, stamp: int) -> AgentEntry:
        with Session(self.engine) as s:
            a = s.get_one(Agent, agent_id)
            versions = dict(s.execute(select(Version.number, Version.id)
                                      .where(Version.agent_id == agent_id)).all())
            aliases = dict(s.execute(select(Alias.name, Version.number)
                                     .join(Version, Alias.version_id == Version.id)
                                     .where(Alias.agent_id == agent_id)).all())
        if versions:
            aliases[LATEST] = max(versions)
        labels = a.observation.get("labels")
        templates = Templates.from_phrases(a.goal, [x["phrase"] for x in a.actions],
                                           [x.get("gerund") for x in a.actions])
        d = AgentDef(
            id=a.id, name=a.name, action_ids=[x["id"] for x in a.actions],
            phrases=[x["phrase"] for x in a.actions], templates=templates,
            observation=a.observation, labels=labels,
            label_index={lab: i for i, lab in enumerate(labels or [])}, r_t=a.r_t,
            sigma=a.sigma, gamma=a.gamma, temperature=a.temperature, r_min=a.r_min,
            default_method=a.default_method, min_evidence=a.min_evidence,
        )
        return AgentEntry(d, stamp, aliases, versions)

    def _load_version(self, entry: AgentEntry, number: int) -> LoadedVersion:
        self.loads += 1
        d = entry.definition
        vid = entry.version_ids[number]
        with Session(self.engine) as s:
            kind = s.scalar(select(Version.kind).where(Version.id == vid))
            arts = {a.kind: a for a in s.scalars(select(Artifact).where(
                Artifact.version_id == vid, Artifact.kind.not_in(MEMORY_KINDS)))}
        if kind is None:  # deleted since the stamp was read: the next request reloads
            raise errors.UnknownVersion(d.name, number)

        def table(k: str) -> NDArray[np.float64] | None:
            a = arts.get(k)
            if a is None:
                return None
            return npy_to_array(a.data, a.sha256, f"{k} of {d.name} v{number}").astype(np.float64)

        if kind == "tabular":
            q = table("q_table")
            assert q is not None
            p = table("p_table")
            lv = LoadedVersion(vid, number, kind, IntrospectionEstimator(q, d.r_t, d.sigma,
                                                                         d.r_min), q_table=q)
            lv.learning = LearningEstimator(p) if p is not None else None
            return lv
        from xrl_core.agents.networks import build_network, load_weights

        art = arts["q_network"]
        if sha256(art.data) != art.sha256:
            raise ArtifactCorrupt(f"q_network of {d.name} v{number}")
        net = load_weights(build_network(art.meta["architecture"], art.meta["spec"]), art.data)
        return LoadedVersion(vid, number, kind,
                             IntrospectionEstimator(lambda x: x, d.r_t, d.sigma, d.r_min),
                             net=net, architecture=art.meta["architecture"],
                             success_head=bool(art.meta.get("success_head")))

    def _load_memory(self, d: AgentDef, lv: LoadedVersion, memory_stamp: int) -> None:
        with Session(self.engine) as s:
            arts = {a.kind: a for a in s.scalars(select(Artifact).where(
                Artifact.version_id == lv.id, Artifact.kind.in_(MEMORY_KINDS)))}
        if len(arts) == 2:
            t = {k: npy_to_array(a.data, a.sha256, f"{k} of {d.name} v{lv.number}")
                 for k, a in arts.items()}
            lv.memory = MemoryEstimator(t["t_total"], t["t_success"])
        lv.memory_stamp = memory_stamp


class _StateNames:
    """Stands in for labels of discrete agents without any: "state 3"."""

    def __getitem__(self, i: int) -> str:
        return f"state {i}"

    def __len__(self) -> int:
        return 0


def _field(batch: bool, name: str, i: int) -> list[str | int] | str:
    return [name + "s", i] if batch else name


def parse_states(d: AgentDef, states: list[Any], batch: bool) -> NDArray[Any]:
    """State ids (N,) for discrete agents, observations (N, *shape) for box agents."""
    if d.discrete:
        n = d.n_states
        if all(type(s) is int for s in states):
            try:
                idx = np.array(states, dtype=np.int64)
            except OverflowError:
                idx = np.array([s if -1 < s < n else -1 for s in states], dtype=np.int64)
            bad = np.flatnonzero((idx < 0) | (idx >= n))
            if bad.size:
                i = int(bad[0])
                raise errors.StateOutOfRange(states[i], n, d.labels, _field(batch, "state", i))
            return idx
        out = np.empty(len(states), dtype=np.int64)
        for i, s in enumerate(states):
            if type(s) is int and 0 <= s < n:
                out[i] = s
            elif isinstance(s, str) and s in d.label_index:
                out[i] = d.label_index[s]
            elif isinstance(s, int | str):
                raise errors.StateOutOfRange(s, n, d.labels, _field(batch, "state", i))
            else:
                raise errors.BadShape(_field(batch, "state", i), "this agent has discrete "
                                      "states: expected a state id or label, not an array")
        return out
    shape = list(d.observation["shape"])
    dtype = d.observation["dtype"]
    obs = np.empty([len(states), *shape], dtype=np.float64)
    for i, s in enumerate(states):
        f = _field(batch, "state", i)
        if isinstance(s, str):
            obs[i] = decode_png(s, shape, f)
            continue
        if not isinstance(s, list):
            raise errors.BadShape(f, f"expected an array of shape {shape} or a base64 PNG")
        try:
            a = np.asarray(s, dtype=np.float64)
        except (ValueError, TypeError) as e:
            raise errors.BadShape(f, f"expected a numeric array of shape {shape}") from e
        if list(a.shape) != shape:
            raise errors.BadShape(f, f"has shape {list(a.shape)}; expected {shape}")
        if not np.isfinite(a).all():
            raise errors.NonFinite(f)
        if dtype == "uint8" and ((a < 0) | (a > 255) | (a != np.round(a))).any():
            raise errors.BadShape(f, "expected integers from 0 to 255 (dtype uint8)")
        obs[i] = a
    return obs


def _action_indices(d: AgentDef, ids: list[str], name: str, batch: bool) -> list[int]:
    index = {a: i for i, a in enumerate(d.action_ids)}
    out = []
    for i, a in enumerate(ids):
        if a not in index:
            raise errors.UnknownAction(a, d.action_ids, [name, i] if batch else name)
        out.append(index[a])
    return out


def _methods(d: AgentDef, lv: LoadedVersion,
             methods: Sequence[str] | None) -> tuple[list[str], str]:
    available = lv.methods
    if methods is None:
        chosen: list[str] = [m for m in METHODS if m in available]
        lead = d.default_method if d.default_method in available else "introspection"
        return chosen, lead
    for i, m in enumerate(methods):
        if m not in available:
            why = {"memory": "it has no memory counts (upload t_total and t_success, or report "
                             "episodes)",
                   "learning": "it has no P-table or success head"}[m]
            raise errors.MethodUnavailable(["methods", i], f"method {m!r} is not available for "
                                           f"version {lv.number} of agent {d.name!r}: {why}")
    return list(dict.fromkeys(methods)), methods[0]


@dataclass
class Asked:
    """An /explain question checked against the agent, its states parsed."""

    methods: list[str]
    """The estimates to give, in the order the answer lists them."""
    lead: str
    """The method the sentences quote: the first asked for, else the agent's default (which
    need not be first in `methods`)."""
    compared: list[int]
    """The actions compared (indices, ascending)."""
    chosen: NDArray[np.int64] | None
    """The chosen action of each state, when the request names them."""
    x: NDArray[Any]
    """State ids (N,) of a discrete agent, observations (N, *shape) of a box agent."""


def ask(d: AgentDef, lv: LoadedVersion, states: list[Any], actions: list[str] | None,
        chosen_actions: list[str] | None, methods: Sequence[str] | None, batch: bool) -> Asked:
    """Check an /explain (batch=False, one state) or /explain/batch question; raises its 4xx."""
    methods_out, lead = _methods(d, lv, methods)
    n_actions = len(d.action_ids)
    compared_set = set(_action_indices(d, actions, "actions", True) if actions
                       else range(n_actions))
    chosen_given: NDArray[np.int64] | None = None
    if chosen_actions is not None:
        if batch and len(chosen_actions) != len(states):
            raise errors.BadShape("chosen_actions", f"has {len(chosen_actions)} entries; "
                                  f"expected one per state ({len(states)})")
        chosen_given = np.asarray(_action_indices(
            d, chosen_actions, "chosen_actions" if batch else "chosen_action", batch),
            dtype=np.int64)
        compared_set.update(chosen_given.tolist())
    return Asked(methods_out, lead, sorted(compared_set), chosen_given,
                 parse_states(d, states, batch))


def explain(d: AgentDef, lv: LoadedVersion, states: list[Any], actions: list[str] | None,
            chosen_actions: list[str] | None, methods: Sequence[str] | None, style: Style,
            batch: bool) -> bytes:
    """The JSON body of /explain (batch=False, one state) or /explain/batch."""
    asked = ask(d, lv, states, actions, chosen_actions, methods, batch)
    if not batch:
        return answers(d, lv, asked, style)[0]
    # Rows that are the same question (same state, same chosen action) are answered once.
    x, chosen_given = asked.x, asked.chosen
    if d.discrete and len(x) > 1:
        key = x * (len(d.action_ids) + 1) + (0 if chosen_given is None else chosen_given + 1)
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        ux = x[first]
    else:
        first = np.arange(len(states))
        inverse = first
        ux = x
    numbers, chosen, values, evidence = _answer(
        d, lv, asked, ux, None if chosen_given is None else chosen_given[first], style)
    head = json.dumps({"agent": d.name, "version": lv.number, "method": asked.lead,
                       "style": style, "count": len(states)})[:-1] + ', "results": ['
    if FAST_BATCH and fastjson.fits(*[numbers[k] for k in ("q", "distance")]):
        return _fast_batch(d, ux, chosen, asked.compared, numbers, asked.methods, values,
                           evidence, style, inverse, head)
    rows = _sentenced_rows(d, asked, ux, numbers, chosen, values, evidence, style)
    try:
        frags = [json.dumps(r, allow_nan=False) for r in rows]
    except ValueError as e:
        raise errors.InvalidInput("states", "the agent's Q-network gives non-finite values "
                                  "for this input") from e
    encoded = [f.encode() for f in frags]
    parts = [encoded[i] for i in inverse.tolist()]
    parts[0] = head.encode() + parts[0]  # one join, so the (large) body is copied once
    parts[-1] = parts[-1] + b"]}"
    return b", ".join(parts)


def answers(d: AgentDef, lv: LoadedVersion, asked: Asked, style: Style) -> list[bytes]:
    """The /explain body of each state of `asked`, as if each had been asked on its own.

    Several states: questions that came together (see `service.batching`), the Q-network run
    once for all of them.
    """
    numbers, chosen, values, evidence = _answer(d, lv, asked, asked.x, asked.chosen, style)
    rows = _sentenced_rows(d, asked, asked.x, numbers, chosen, values, evidence, style)
    head = {"agent": d.name, "version": lv.number, "method": asked.lead, "style": style}
    try:
        return [json.dumps({**head, **row}, allow_nan=False).encode() for row in rows]
    except ValueError as e:
        raise errors.InvalidInput("state", "the agent's Q-network gives non-finite values "
                                  "for this input") from e


def _answer(d: AgentDef, lv: LoadedVersion, asked: Asked, ux: NDArray[Any],
            chosen_given: NDArray[np.int64] | None, style: Style) -> tuple[
                dict[str, Any], NDArray[np.int64], NDArray[np.float64], NDArray[np.int64] | None]:
    """For the states `ux`: the numbers, the chosen actions, the values the sentences quote
    and the evidence behind them."""
    numbers = _numbers(d, lv, ux, asked.methods)
    cols = np.asarray(asked.compared)
    if chosen_given is not None:
        chosen = chosen_given
    else:
        chosen = cols[np.argmax(numbers["q"][:, cols], axis=1)]
    values = (numbers["q"] if style == "q_value" else numbers[asked.lead])[:, cols]
    evidence = lv.memory.t_total[ux][:, cols] if (lv.memory is not None and d.discrete) else None
    return numbers, chosen, values, evidence


def _sentenced_rows(d: AgentDef, asked: Asked, ux: NDArray[Any], numbers: dict[str, Any],
                    chosen: NDArray[np.int64], values: NDArray[np.float64],
                    evidence: NDArray[np.int64] | None, style: Style) -> list[dict[str, Any]]:
    places: Any = (d.labels or _StateNames()) if d.discrete else None
    explanations, counterfactuals = explain_rows(
        d.templates, chosen, asked.compared, values, style, evidence, d.min_evidence,
        places, ux if d.discrete else None)
    return _rows(d, ux, chosen, asked.compared, numbers, asked.methods, explanations,
                 counterfactuals)


FAST_BATCH = True
"""Batches go through `_fast_batch` (tests turn it off to compare with the plain encoder)."""


def _fast_batch(d: AgentDef, ux: NDArray[Any], chosen: NDArray[np.int64], compared: list[int],
                numbers: dict[str, Any], methods: list[str], values: NDArray[np.float64],
                evidence: NDArray[np.int64] | None, style: Style, inverse: NDArray[np.int64],
                head: str) -> bytes:
    """The batch body from byte matrices and sentence pieces: the same JSON, far faster."""
    fj = fastjson
    n, k = len(ux), len(compared)
    # The numbers of each row: ', "state": S, "actions": [...], "explanation": "', as byte
    # matrices. Every float goes through one fixed-point pass, every integer through another.
    dist = numbers["distance"]
    floats: list[NDArray[np.float64]] = []
    nulls: list[NDArray[np.bool_]] = []
    ints: list[NDArray[Any]] = [ux if d.discrete else np.zeros(n)]

    def add_float(col: NDArray[np.float64], null: NDArray[np.bool_] | None = None) -> int:
        floats.append(col)
        nulls.append(np.zeros(n, dtype=bool) if null is None else null)
        return len(floats) - 1

    def add_int(col: NDArray[Any]) -> int:
        ints.append(col)
        return len(ints) - 1

    layout: list[str | tuple[str, int]] = [', "state": ', ("i", 0) if d.discrete else "null",
                                           ', "actions": [']
    for j, a in enumerate(compared):
        layout += [(", " if j else "") + f'{{"action": {fj.js(d.action_ids[a])}, "phrase": '
                   f'{fj.js(d.phrases[a])}, "q_value": ', ("f", add_float(numbers["q"][:, a])),
                   ', "distance": ', ("f", add_float(dist[:, a], ~np.isfinite(dist[:, a]))),
                   ', "policy_probability": ',
                   ("f", add_float(numbers["policy"][:, a])) if numbers["policy"] is not None
                   else "null", ', "probabilities": {']
        for k_m, m in enumerate(methods):
            sep = ", " if k_m else ""
            if m == "memory":
                e = numbers["memory_est"]
                layout += [f'{sep}"memory": {{"p": ', ("f", add_float(e.p[:, a])),
                           ', "low": ', ("f", add_float(e.low[:, a])),
                           ', "high": ', ("f", add_float(e.high[:, a])),
                           ', "evidence": ', ("i", add_int(e.evidence[:, a])), "}"]
            else:
                layout += [f'{sep}"{m}": {{"p": ', ("f", add_float(numbers[m][:, a])), "}"]
        layout.append("}}")
    layout.append('], "explanation": "')
    float_cells = fj.columns(np.column_stack(floats), 6, np.column_stack(nulls))
    int_cells = fj.columns(np.column_stack(ints).astype(np.float64), 0)
    blocks: list[str | NDArray[np.uint8]] = [
        item if isinstance(item, str)
        else (float_cells if item[0] == "f" else int_cells)[:, item[1], :] for item in layout]
    middle = fj.rows_of(blocks, n, as_bytes=True)

    if d.discrete:
        places = (d.json_places()[ux] if d.labels
                  else _objects([b"from state %d" % i for i in ux.tolist()]))
        labels = d.json_labels()[ux] if d.labels else np.full(n, b"null", dtype=object)
    else:
        places, labels = None, np.full(n, b"null", dtype=object)
    expl, cf = sentence_pieces(d.json_templates, chosen, compared, values, style,
                               evidence, d.min_evidence, places, as_bytes=True)
    ids = _objects([fj.js(a).encode() for a in d.action_ids])
    n_pieces = 5 + 5 + 1 + (k - 1) * 8 + (1 if k == 1 else 0) + 1
    parts = np.empty((n, n_pieces), dtype=object)
    parts[:, 0] = b'{"state_label": '
    parts[:, 1] = labels
    parts[:, 2] = b', "chosen_action": '
    parts[:, 3] = ids[chosen]
    parts[:, 4] = _objects(middle)
    parts[:, 5:10] = expl
    c = 10
    if k == 1:
        parts[:, c] = b'", "counterfactuals": []}'
        c += 1
    else:
        parts[:, c] = b'", "counterfactuals": ["'
        c += 1
        for i in range(k - 1):
            parts[:, c:c + 7] = cf[:, i, :]
            parts[:, c + 7] = b'", "' if i < k - 2 else b'"]}'
            c += 8
    if len(inverse) == n and bool((inverse == np.arange(n)).all()):  # each row once
        parts[:, -1] = b", "
        parts[-1, -1] = b"]}"
        parts[0, 0] = head.encode() + parts[0, 0]  # no copy of the whole body for its ends
        return b"".join(parts.ravel().tolist())
    # Repeated questions: each distinct row is joined once, then placed wherever it is asked.
    distinct = [b"".join(r) for r in parts[:, :-1].tolist()]
    seq = [distinct[i] for i in inverse.tolist()]
    seq[0] = head.encode() + seq[0]
    seq[-1] = seq[-1] + b"]}"
    return b", ".join(seq)


def _objects(items: list[Any]) -> NDArray[np.object_]:
    """A 1-D object array of `items` (str or bytes), for lookups by index arrays."""
    out = np.empty(len(items), dtype=object)
    out[:] = items
    return out


def _numbers(d: AgentDef, lv: LoadedVersion, ux: NDArray[Any],
             methods: list[str]) -> dict[str, Any]:
    """Q, distance, policy and every requested method's estimate, for all rows at once."""
    out: dict[str, Any] = {}
    if lv.kind == "tabular":
        assert lv.q_table is not None
        q = lv.q_table[ux]
        if "introspection" in methods:
            out["introspection"] = lv.introspection.estimate(ux).p
        if "learning" in methods and lv.learning is not None:
            out["learning"] = lv.learning.estimate(ux).p
    else:
        import torch

        with torch.inference_mode():
            qt, pt = lv.net.forward_both(to_input(ux, lv.architecture or "",
                                                  d.observation["dtype"]))
        q = qt.double().numpy()
        if not np.isfinite(q).all():
            raise errors.InvalidInput("state", "the agent's Q-network gives non-finite "
                                               "Q-values for this input")
        if "introspection" in methods:
            out["introspection"] = lv.introspection.from_q(q).p
        if "learning" in methods and pt is not None:
            p = np.nan_to_num(pt.double().numpy(), nan=0.0)
            out["learning"] = LearningEstimator(lambda _s: p).estimate(None).p
    if "memory" in methods and lv.memory is not None:
        out["memory_est"] = lv.memory.estimate(ux)
        out["memory"] = out["memory_est"].p
    out["q"] = q
    out["distance"] = estimated_distance(q, d.r_t, d.gamma)
    out["policy"] = softmax_policy(q, d.temperature) if d.temperature else None
    return out


def _rows(d: AgentDef, ux: NDArray[Any], chosen: NDArray[np.int64], compared: list[int],
          numbers: dict[str, Any], methods: list[str], explanations: list[str],
          counterfactuals: list[list[str]]) -> list[dict[str, Any]]:
    cols = np.asarray(compared)

    def r(a: NDArray[Any]) -> list[Any]:  # 6 decimals: shorter JSON, nothing a reader needs
        return np.round(a[:, cols], 6).tolist()  # type: ignore[no-any-return,unused-ignore]

    q = r(numbers["q"])
    dist = numbers["distance"]
    dist_l = r(np.where(np.isfinite(dist), dist, np.nan))
    pol = r(numbers["policy"]) if numbers["policy"] is not None else None
    per: dict[str, Any] = {}
    for m in methods:
        if m == "memory":
            e = numbers["memory_est"]
            per[m] = (r(e.p), r(e.low), r(e.high), e.evidence[:, cols].tolist())
        else:
            per[m] = r(numbers[m])
    ids = [d.action_ids[a] for a in compared]
    phrases = [d.phrases[a] for a in compared]
    states = ux.tolist() if d.discrete else [None] * len(ux)
    labels = d.labels
    chosen_l = chosen.tolist()
    rows = []
    for i, s in enumerate(states):
        acts = []
        for j in range(len(compared)):
            probs: dict[str, Any] = {}
            for m, v in per.items():
                if m == "memory":
                    probs[m] = {"p": v[0][i][j], "low": v[1][i][j], "high": v[2][i][j],
                                "evidence": v[3][i][j]}
                else:
                    probs[m] = {"p": v[i][j]}
            dj = dist_l[i][j]
            acts.append({"action": ids[j], "phrase": phrases[j], "q_value": q[i][j],
                         "distance": None if dj != dj else dj,
                         "policy_probability": None if pol is None else pol[i][j],
                         "probabilities": probs})
        rows.append({"state": s, "state_label": labels[s] if (labels and s is not None) else None,
                     "chosen_action": d.action_ids[chosen_l[i]], "actions": acts,
                     "explanation": explanations[i], "counterfactuals": counterfactuals[i]})
    return rows
