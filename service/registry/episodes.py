"""Episode ingestion: transition logs stored, and added to the memory counts (Algorithm 1).

A batch of episodes is one transaction: validated as a whole, recorded, and counted into
each version's memory, or nothing. Episode ids make uploads idempotent (robots retry).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from sqlalchemy import (
    ARRAY,
    JSON,
    Integer,
    Select,
    String,
    Table,
    and_,
    any_,
    bindparam,
    case,
    false,
    func,
    insert,
    literal_column,
    null,
    or_,
    select,
    update,
)
from sqlalchemy.engine import Connection
from sqlalchemy.orm import Session

from service import errors
from service.calibration import scoring
from service.models import (
    Agent,
    Alias,
    Artifact,
    Base,
    Episode,
    Version,
    driver_insert,
    driver_timestamp,
    utcnow,
)
from service.registry.artifacts import (
    MAX_COUNT,
    MEMORY_KINDS,
    array_to_npy,
    npy_to_array,
    sha256,
)
from service.registry.rules import PRODUCTION
from service.schemas import EpisodeIn, EpisodeResult
from xrl_core.success.memory import EpisodicMemory


class _EpisodeAgent(Protocol):
    """What record_episodes reads of an agent (a row of `_LOCK_EPISODE_AGENT`)."""

    id: int
    observation: dict[str, Any]
    actions: list[dict[str, Any]]


def _core_table(model: type[Base]) -> Table:
    table = model.__table__
    assert isinstance(table, Table)
    return table


def _index_maps(agent: _EpisodeAgent) -> tuple[dict[str, int], dict[str, int]]:
    labels = agent.observation.get("labels") or []
    return {a["id"]: i for i, a in enumerate(agent.actions)}, {s: i for i, s in enumerate(labels)}


def _pairs(agent: _EpisodeAgent, ep: EpisodeIn, e: int, actions: dict[str, int],
           labels: dict[str, int]) -> list[list[int]]:
    """One episode's [state, action] indices, step by step: raises on its first bad step."""
    n = agent.observation["n"]
    pairs = []
    for t, step in enumerate(ep.steps):
        s = step["state"]
        if isinstance(s, str):
            if s not in labels:
                raise errors.StateOutOfRange(s, n, list(labels),
                                             ["episodes", e, "steps", t, "state"])
            s = labels[s]
        elif not 0 <= s < n:
            raise errors.StateOutOfRange(s, n, list(labels), ["episodes", e, "steps", t, "state"])
        if step["action"] not in actions:
            raise errors.UnknownAction(step["action"], list(actions),
                                       ["episodes", e, "steps", t, "action"])
        pairs.append([s, actions[step["action"]]])
    return pairs


def _steps(agent: _EpisodeAgent,
           episodes: Sequence[EpisodeIn]) -> tuple[NDArray[np.int64], list[int]]:
    """Every step as a flat state-action index (state * n_actions + action), the episodes end to
    end, and the bounds of each episode in it (len(episodes) + 1 offsets).

    The whole batch is checked at once; when something is wrong, `_pairs` goes through it step
    by step to raise the first bad step's error, with its place in the request.
    """
    actions, labels = _index_maps(agent)
    n, k = agent.observation["n"], len(actions)
    bounds = [0, *itertools.accumulate(len(ep.steps) for ep in episodes)]
    states = [step["state"] for ep in episodes for step in ep.steps]
    try:
        s = np.array(states, dtype=None if states else np.int64)
        if s.dtype != np.int64:  # labels (str), or integers beyond int64
            s = np.array([labels[x] if isinstance(x, str) else x for x in states], dtype=np.int64)
        a = np.array([actions[step["action"]] for ep in episodes for step in ep.steps],
                     dtype=np.int64)
        valid = not ((s < 0) | (s >= n)).any()
    except (KeyError, OverflowError):  # an unknown label or action, an integer beyond int64
        valid = False
    if not valid:
        pairs = [p for e, ep in enumerate(episodes) for p in _pairs(agent, ep, e, actions, labels)]
        s, a = np.array(pairs, dtype=np.int64).reshape(-1, 2).T
    return s * k + a, bounds


def _pairs_json(flat: NDArray[np.int64], bounds: list[int], shape: tuple[int, int]) -> list[str]:
    """Each episode's [[state, action], ...] as the very text json.dumps gives ("[[0, 1], [4, 2]]"),
    joined from the text of each pair (written once): several times faster than json.dumps of
    every episode's list of lists."""
    n, k = shape
    if n * k <= _PAIR_TEXTS_MAX:
        text = _pair_texts(n, k)[flat].tolist()
    else:  # a large state space: the text of the distinct pairs of this batch only
        distinct, which = np.unique(flat, return_inverse=True)
        text = _texts(distinct.tolist(), k)[which].tolist()
    return ["[" + ", ".join(text[i:j]) + "]" for i, j in itertools.pairwise(bounds)]


_PAIR_TEXTS_MAX = 1 << 14


@functools.lru_cache(maxsize=16)
def _pair_texts(n: int, k: int) -> NDArray[np.object_]:
    """The text of every pair of an n-state, k-action space, by flat index (at most about 1 MB
    for the largest space kept, 16 spaces kept)."""
    return _texts(range(n * k), k)


def _texts(flat: Iterable[int], k: int) -> NDArray[np.object_]:
    """The text json.dumps gives each pair [state, action] of flat indices state * k + action."""
    return np.array([f"[{p // k}, {p % k}]" for p in flat], dtype=object)


# The statements of record_episodes, built once: Core, so that neither building them nor the
# ORM's bookkeeping costs anything per batch (SQLAlchemy still caches their compiled form).
_AGENTS, _VERSIONS, _ALIASES, _ARTIFACTS, _EPISODES = (
    _core_table(m) for m in (Agent, Version, Alias, Artifact, Episode))
# The agent's write lock (the memory stamp's bump, as _bump takes it) and what record_episodes
# reads of the agent, in one statement: the first of the transaction, before anything is read.
_LOCK_EPISODE_AGENT = (update(_AGENTS).where(_AGENTS.c.name == bindparam("agent_name"))
                       .values(memory_stamp=_AGENTS.c.memory_stamp + 1)
                       .returning(_AGENTS.c.id, _AGENTS.c.observation, _AGENTS.c.actions,
                                  # what calibration.scoring needs of the agent
                                  _AGENTS.c.r_t, _AGENTS.c.sigma, _AGENTS.c.r_min))
_SET_ARTIFACT = (update(_ARTIFACTS).where(_ARTIFACTS.c.id == bindparam("artifact_id"))
                 .values(data=bindparam("new_data"), sha256=bindparam("new_sha256")))


@functools.cache
def _known_episodes(dialect: str) -> Select[Any]:
    """The agent's episodes among `ids`: id, content digest, number of the version counted into."""
    ids = _EPISODES.c.episode_id
    # The ids as one parameter: an array on PostgreSQL (hashed; a list of 100 parameters is ~3x
    # slower there), a JSON array read by json_each on SQLite (no statement to expand per call).
    if dialect == "postgresql":
        among = ids == any_(bindparam("ids", type_=ARRAY(String)))
    else:
        among = ids.in_(select(literal_column("value"))
                        .select_from(func.json_each(bindparam("ids", type_=JSON))))
    return (select(ids, _EPISODES.c.content_sha256, _VERSIONS.c.number)
            .join(_VERSIONS, _EPISODES.c.version_id == _VERSIONS.c.id)
            .where(_EPISODES.c.agent_id == bindparam("agent_id", type_=Integer), among))


@functools.cache
def _memories_query(with_default: bool, with_numbers: bool) -> Select[Any]:
    """The versions named by `numbers` (when asked) and the default one (`production` else
    `latest`, as `rules.version_number` picks it, when asked), each with its memory-count artifacts.
    Episodes seldom name a version: that query has no list to expand into the SQL each time."""
    agent_id = bindparam("agent_id", type_=Integer)
    production = (select(_VERSIONS.c.number)
                  .join(_ALIASES, _ALIASES.c.version_id == _VERSIONS.c.id)
                  .where(_ALIASES.c.agent_id == agent_id, _ALIASES.c.name == PRODUCTION)
                  .scalar_subquery())
    latest = (select(func.max(_VERSIONS.c.number)).where(_VERSIONS.c.agent_id == agent_id)
              .scalar_subquery())
    is_default = _VERSIONS.c.number == func.coalesce(production, latest)
    named = _VERSIONS.c.number.in_(bindparam("numbers", expanding=True))
    wanted = [c for c, asked in ((named, with_numbers), (is_default, with_default)) if asked]
    memory = or_(*(_ARTIFACTS.c.kind == k for k in MEMORY_KINDS))
    # The tables' digests come too (not their data: scoring keeps them decoded by digest).
    # kind = ... OR kind = ...: IN (...) of a list is expanded into the SQL per call.
    return (select(_VERSIONS.c.id, _VERSIONS.c.number, is_default if with_default else false(),
                   _ARTIFACTS.c.id, _ARTIFACTS.c.kind,
                   case((memory, _ARTIFACTS.c.data), else_=null()), _ARTIFACTS.c.sha256)
            .outerjoin(_ARTIFACTS, and_(_ARTIFACTS.c.version_id == _VERSIONS.c.id, or_(
                memory, *(_ARTIFACTS.c.kind == k for k in scoring.TABLE_KINDS))))
            .where(_VERSIONS.c.agent_id == agent_id, or_(*wanted)))


_EPISODE_COLUMNS = ("agent_id", "version_id", "episode_id", "success", "n_steps", "pairs",
                    "content_sha256", "created_at", "updated_at")


def _insert_episodes(conn: Connection, rows: list[tuple[Any, ...]]) -> None:
    """Insert rows of _EPISODE_COLUMNS but the timestamps, which are the same for all of them
    (one transaction), converted once as the column type converts them."""
    dialect = conn.dialect
    now = driver_timestamp(dialect, utcnow())
    conn.exec_driver_sql(driver_insert("episodes", _EPISODE_COLUMNS, "pairs", dialect.name,
                                       dialect.paramstyle), [(*row, now, now) for row in rows])


@dataclass
class _Memory:
    """A version that new episodes count into, with its memory-count artifacts as stored."""

    version_id: int
    number: int
    stored: dict[str, tuple[int, bytes, str]] = field(default_factory=dict)
    """kind -> (artifact id, .npy bytes, sha256), for the memory kinds it has."""
    tables: dict[str, str] = field(default_factory=dict)
    """kind -> sha256 of its Q- and P-table (scoring.TABLE_KINDS), for those it has."""


def _memories(conn: Connection, agent_id: int,
              numbers: set[int | None]) -> tuple[dict[int, _Memory], int | None]:
    """The versions `numbers` name (None: the default one) with their memory-count artifacts,
    in one query; and the default version's number (None when not asked for or when the agent
    has no version)."""
    named = [n for n in numbers if n is not None]
    rows = conn.execute(_memories_query(None in numbers, bool(named)), {
        "agent_id": agent_id, **({"numbers": named} if named else {})}).all()
    memories: dict[int, _Memory] = {}
    default = None
    for version_id, number, is_default, artifact_id, kind, data, digest in rows:
        memory = memories.setdefault(number, _Memory(version_id, number))
        if is_default:
            default = number
        if kind in MEMORY_KINDS:
            memory.stored[kind] = (artifact_id, data, digest)
        elif kind is not None:
            memory.tables[kind] = digest
    return memories, default


def record_episodes(session: Session, name: str,
                    episodes: Sequence[EpisodeIn]) -> list[EpisodeResult]:
    """Store the episodes and add them to memory counts (Algorithm 1), in one transaction.

    An `episode_id` already recorded with the same content is answered "already recorded"
    and changes nothing (robots retry); the same id with other content is a 409.
    """
    conn = session.connection()  # Core statements: the ORM has nothing to track here
    agent = conn.execute(_LOCK_EPISODE_AGENT, {"agent_name": name}).one_or_none()
    if agent is None:
        raise errors.UnknownAgent(name)
    discrete = agent.observation["type"] == "discrete"
    if not discrete and any(ep.steps for ep in episodes):
        raise errors.InvalidInput("episodes", "memory counts (and so episode logs) are kept for "
                                  "agents with discrete states only; other agents report "
                                  "outcomes only (`steps: []`), which resolve /explain's "
                                  "statements (calibration)")
    shape = (agent.observation["n"] if discrete else 0, len(agent.actions))
    flat, bounds = (_steps(agent, episodes) if discrete
                    else (np.zeros(0, np.int64), [0] * (len(episodes) + 1)))
    texts = _pairs_json(flat, bounds, shape)
    known = {eid: (sha, num) for eid, sha, num in conn.execute(_known_episodes(conn.dialect.name), {
        "agent_id": agent.id, "ids": [ep.episode_id for ep in episodes]})}
    wanted = {ep.version for ep in episodes if ep.episode_id not in known}
    memories, default = _memories(conn, agent.id, wanted) if wanted else ({}, None)
    # The text json.dumps([pairs, success]) gives: the digest stored rows were made with.
    digests = [sha256(f"[{text}, {'true' if ep.success else 'false'}]".encode())
               for ep, text in zip(episodes, texts, strict=True)]
    lengths = [j - i for i, j in itertools.pairwise(bounds)]
    rows: list[tuple[Any, ...]] = []
    into = [-1] * len(episodes)  # per episode: the version it counts into, if recorded
    results: list[EpisodeResult] = []
    for e, ep in enumerate(episodes):
        episode_id, digest = ep.episode_id, digests[e]
        if episode_id in known:
            sha, num = known[episode_id]
            if sha != digest:
                raise errors.Conflict(f"episode_id {episode_id!r} was already recorded with "
                                      "different steps or outcome; use a new episode_id")
            results.append(EpisodeResult(episode_id=episode_id, status="already recorded",
                                         version=num))
            continue
        number = ep.version if ep.version is not None else default
        if number is None:
            raise errors.NoVersion(name)
        if number not in memories:
            raise errors.InvalidInput(["episodes", e, "version"],
                                      errors.UnknownVersion(name, number).message)
        rows.append((agent.id, memories[number].version_id, episode_id, ep.success, lengths[e],
                     texts[e], digest))
        into[e] = number
        known[episode_id] = (digest, number)
        results.append(EpisodeResult(episode_id=episode_id, status="recorded", version=number))
    if not rows:
        session.rollback()  # only retries: not even the stamp moves
        return results
    _insert_episodes(conn, rows)
    before = _stored_counts(memories, into)
    scoring.score_episodes(conn, agent, flat, lengths, into, [ep.success for ep in episodes],
                           [ep.episode_id for ep in episodes], before)
    # Per version: the pairs of every new episode, and of the successful ones (Algorithm 1).
    step_into = np.repeat(into, lengths)
    step_success = np.repeat([ep.success for ep in episodes], lengths).astype(bool)
    _add_memory(conn, shape, [] if not discrete else [
        (memories[number], before[number], *_counts(flat[step_into == number],
                                                    step_success[step_into == number], shape))
        for number in sorted(before)])
    session.commit()
    return results


def _stored_counts(memories: dict[int, _Memory], into: list[int]) -> dict[int, scoring.Stored]:
    """Per version counted into: its id, memory counts as stored (before this batch) and its
    tables' digests; the counts decoded once, for the scores and for the counts' update."""
    out = {}
    for number in {n for n in into if n >= 0}:
        memory = memories[number]
        counts = [None if (st := memory.stored.get(k)) is None
                  else npy_to_array(st[1], st[2], f"{k} of version {number}")
                  for k in ("t_total", "t_success")]
        out[number] = scoring.Stored(memory.version_id, counts[0], counts[1], memory.tables)
    return out


def _counts(flat: NDArray[np.int64], success: NDArray[np.bool_],
            shape: tuple[int, int]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """What the steps add to T_t and T_s: Algorithm 1's memory, as the core counts it."""
    memory = EpisodicMemory(*shape)
    memory.add_steps(flat, success)
    return memory.t_total, memory.t_success


def _add_memory(conn: Connection, shape: tuple[int, int],
                counts: list[tuple[_Memory, scoring.Stored, NDArray[np.int64],
                                   NDArray[np.int64]]]) -> None:
    """Add (total, success) counts to each version's t_total and t_success (as stored before
    the batch, decoded by `_stored_counts`), making the missing ones: one UPDATE for all the
    stored artifacts, one INSERT for any new ones."""
    updates: list[dict[str, Any]] = []
    inserts: list[dict[str, Any]] = []
    for memory, before, total, success in counts:
        for kind, was, delta in (("t_total", before.t_total, total),
                                 ("t_success", before.t_success, success)):
            stored = memory.stored.get(kind)
            current = np.zeros(shape, np.int64) if was is None else was.astype(np.int64)
            if (current > MAX_COUNT - delta).any():  # no wrap: checked before the addition
                raise errors.InvalidInput("episodes", f"the episodes would take a memory count "
                                          f"({kind}) of version {memory.number} past "
                                          f"{MAX_COUNT}; nothing was recorded")
            data = array_to_npy(current + delta)
            if stored is None:
                inserts.append({"version_id": memory.version_id, "kind": kind, "format": "npy",
                                "data": data, "sha256": sha256(data), "meta": {}})
            else:
                updates.append({"artifact_id": stored[0], "new_data": data,
                                "new_sha256": sha256(data)})
    if updates:
        conn.execute(_SET_ARTIFACT, updates)
    if inserts:
        conn.execute(insert(_ARTIFACTS), inserts)


def list_episodes(session: Session, agent: Agent, skip: int,
                  limit: int) -> tuple[list[tuple[Episode, int]], int]:
    count = session.scalar(select(func.count()).select_from(Episode)
                           .where(Episode.agent_id == agent.id)) or 0
    rows = session.execute(
        select(Episode, Version.number).join(Version, Episode.version_id == Version.id)
        .where(Episode.agent_id == agent.id).order_by(Episode.id).offset(skip).limit(limit)
    ).all()
    return [(ep, num) for ep, num in rows], count


def get_episode(session: Session, agent: Agent, episode_id: str) -> tuple[Episode, int]:
    row = session.execute(
        select(Episode, Version.number).join(Version, Episode.version_id == Version.id)
        .where(Episode.agent_id == agent.id, Episode.episode_id == episode_id)).first()
    if row is None:
        raise errors.NotFound(f"agent {agent.name!r} has no episode {episode_id!r}")
    return row[0], row[1]
