"""The registry: agents, versions and their artifacts, aliases, and transition logs.

Every write runs in one transaction and validates everything before it commits, so a bad
request never leaves a half-written agent or version behind. Writes that change what
/explain answers bump the agent's `stamp` (versions, aliases) or `memory_stamp` (episodes);
the first statement of such a transaction is that UPDATE, which also serialises concurrent
writers of one agent on SQLite and PostgreSQL alike.
"""

from __future__ import annotations

import functools
import hashlib
import io
import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from datetime import datetime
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
    delete,
    false,
    func,
    insert,
    literal_column,
    or_,
    select,
    update,
)
from sqlalchemy.engine import Connection, Dialect
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service import errors
from service.models import Agent, Alias, Artifact, Base, Episode, Version, utcnow
from service.schemas import (
    AgentCreate,
    AgentPublic,
    ArtifactPublic,
    EpisodeIn,
    EpisodeResult,
    VersionCreate,
    VersionPublic,
)

LATEST = "latest"
PRODUCTION = "production"
TABLE_KINDS = ("q_table", "p_table", "t_total", "t_success")
MEMORY_KINDS = ("t_total", "t_success")


class _EpisodeAgent(Protocol):
    """What record_episodes reads of an agent (a row of `_LOCK_EPISODE_AGENT`)."""

    id: int
    observation: dict[str, Any]
    actions: list[dict[str, Any]]


def _core_table(model: type[Base]) -> Table:
    table = model.__table__
    assert isinstance(table, Table)
    return table


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def array_to_npy(a: NDArray[Any]) -> bytes:
    """The .npy bytes np.save writes for `a` (never pickles); plain numeric arrays are written
    as a cached header and their bytes, several times faster than np.save for small tables."""
    a = np.ascontiguousarray(a)
    if a.dtype.isbuiltin and not a.dtype.hasobject:
        return _npy_header(a.dtype.str, a.shape) + a.tobytes()
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=False)
    return buf.getvalue()


@functools.lru_cache(maxsize=256)
def _npy_header(descr: str, shape: tuple[int, ...]) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": descr, "fortran_order": False,
                                               "shape": shape})
    return buf.getvalue()


@functools.lru_cache(maxsize=256)
def _npy_layout(header: bytes) -> tuple[np.dtype[Any], tuple[int, ...], bool]:
    """dtype, shape and Fortran order of a version 1.0 .npy header, parsed by numpy."""
    fp = io.BytesIO(header)
    np.lib.format.read_magic(fp)
    shape, fortran, dtype = np.lib.format.read_array_header_1_0(fp)
    return dtype, shape, fortran


def npy_to_array(data: bytes, expected_sha: str, what: str) -> NDArray[Any]:
    """Load .npy bytes (never pickles) after checking their sha256. Headers already seen are
    not parsed again; anything but a plain numeric version 1.0 file goes through np.load."""
    if sha256(data) != expected_sha:
        raise ArtifactCorrupt(what)
    if data[:8] == b"\x93NUMPY\x01\x00" and len(data) >= 10:
        end = 10 + int.from_bytes(data[8:10], "little")
        dtype, shape, fortran = _npy_layout(bytes(data[:end]))
        if (dtype.isbuiltin and not dtype.hasobject
                and len(data) - end == dtype.itemsize * math.prod(shape)):
            flat = np.frombuffer(data, dtype, offset=end).copy()
            return flat.reshape(shape, order="F" if fortran else "C")
    return np.load(io.BytesIO(data), allow_pickle=False)


class ArtifactCorrupt(RuntimeError):
    def __init__(self, what: str):
        super().__init__(f"artifact {what} does not match its sha256: the stored bytes changed")


def get_agent(session: Session, name: str) -> Agent:
    agent = session.scalar(select(Agent).where(Agent.name == name))
    if agent is None:
        raise errors.UnknownAgent(name)
    return agent


def _bump(session: Session, agent: Agent, memory: bool = False) -> None:
    col = Agent.memory_stamp if memory else Agent.stamp
    session.execute(update(Agent).where(Agent.id == agent.id).values({col: col + 1}))


def aliases_of(session: Session, agent_id: int) -> dict[str, int]:
    """Alias -> version number, `latest` included (the newest version)."""
    rows = session.execute(
        select(Alias.name, Version.number).join(Version, Alias.version_id == Version.id)
        .where(Alias.agent_id == agent_id)
    ).all()
    out = {name: number for name, number in rows}
    latest = session.scalar(select(func.max(Version.number)).where(Version.agent_id == agent_id))
    if latest is not None:
        out[LATEST] = latest
    return dict(sorted(out.items()))


def agent_public(session: Session, agent: Agent) -> AgentPublic:
    n = session.scalar(select(func.count()).select_from(Version)
                       .where(Version.agent_id == agent.id)) or 0
    return AgentPublic.model_validate({
        "name": agent.name, "description": agent.description, "goal": agent.goal,
        "actions": agent.actions, "observation": agent.observation, "r_t": agent.r_t,
        "sigma": agent.sigma, "gamma": agent.gamma, "temperature": agent.temperature,
        "r_min": agent.r_min, "default_method": agent.default_method,
        "min_evidence": agent.min_evidence, "created_at": agent.created_at,
        "updated_at": agent.updated_at, "versions": n, "aliases": aliases_of(session, agent.id),
    })


def create_agent(session: Session, body: AgentCreate) -> Agent:
    if session.scalar(select(Agent.id).where(Agent.name == body.name)) is not None:
        raise errors.AgentExists(body.name)
    agent = Agent(
        name=body.name, description=body.description, goal=body.goal,
        actions=[a.model_dump() for a in body.actions], observation=body.observation.model_dump(),
        r_t=body.r_t, sigma=body.sigma, gamma=body.gamma, temperature=body.temperature,
        r_min=body.r_min, default_method=body.default_method, min_evidence=body.min_evidence,
        stamp=1, memory_stamp=1,
    )
    session.add(agent)
    try:
        session.commit()
    except IntegrityError as e:  # a concurrent create of the same name
        session.rollback()
        raise errors.AgentExists(body.name) from e
    return agent


def list_agents(session: Session, skip: int, limit: int) -> tuple[list[Agent], int]:
    count = session.scalar(select(func.count()).select_from(Agent)) or 0
    agents = session.scalars(select(Agent).order_by(Agent.name).offset(skip).limit(limit)).all()
    return list(agents), count


def delete_agent(session: Session, name: str) -> None:
    agent = get_agent(session, name)
    # Children first, so the delete needs no ON DELETE support from the database.
    session.execute(delete(Episode).where(Episode.agent_id == agent.id))
    session.execute(delete(Alias).where(Alias.agent_id == agent.id))
    version_ids = select(Version.id).where(Version.agent_id == agent.id)
    session.execute(delete(Artifact).where(Artifact.version_id.in_(version_ids)))
    session.execute(delete(Version).where(Version.agent_id == agent.id))
    session.execute(delete(Agent).where(Agent.id == agent.id))
    session.commit()


def _table(field: str, rows: Sequence[Sequence[float]] | None, n: int, k: int,
           integer: bool = False) -> NDArray[Any] | None:
    if rows is None:
        return None
    try:
        a = np.asarray(rows, dtype=np.int64 if integer else np.float64)
    except (ValueError, OverflowError) as e:
        raise errors.BadShape(field, f"expected a rectangular array of shape ({n}, {k})") from e
    if a.shape != (n, k):
        raise errors.BadShape(field, f"has shape {list(a.shape)}; expected ({n}, {k}): one row "
                                     f"per state and one column per action")
    if not integer and not np.isfinite(a).all():
        raise errors.NonFinite(field)
    if integer and (a < 0).any():
        raise errors.BadShape(field, "counts must be non-negative integers")
    return a


def _new_version(session: Session, agent: Agent, kind: str, description: str) -> Version:
    _bump(session, agent)  # takes the agent's write lock before reading the numbers
    number = (session.scalar(select(func.max(Version.number))
                             .where(Version.agent_id == agent.id)) or 0) + 1
    version = Version(agent_id=agent.id, number=number, kind=kind, description=description)
    session.add(version)
    session.flush()
    return version


def _add_artifact(session: Session, version: Version, kind: str, fmt: str, data: bytes,
                  meta: dict[str, Any] | None = None) -> None:
    session.add(Artifact(version_id=version.id, kind=kind, format=fmt, data=data,
                         sha256=sha256(data), meta=meta or {}))


def _check_alias_names(names: Sequence[str]) -> None:
    for i, a in enumerate(names):
        if a == LATEST:
            raise errors.InvalidInput(["aliases", i], "`latest` is maintained by the service "
                                      "(it always points to the newest version)")


def add_tabular_version(session: Session, name: str, body: VersionCreate) -> Version:
    agent = get_agent(session, name)
    obs = agent.observation
    if obs["type"] != "discrete":
        raise errors.InvalidInput("q_table", "this agent has box observations: add a Q-network "
                                  "version (POST .../versions/network) instead of tables")
    n, k = obs["n"], len(agent.actions)
    _check_alias_names(body.aliases)
    tables = {
        "q_table": _table("q_table", body.q_table, n, k),
        "p_table": _table("p_table", body.p_table, n, k),
        "t_total": _table("t_total", body.t_total, n, k, integer=True),
        "t_success": _table("t_success", body.t_success, n, k, integer=True),
    }
    if (tables["t_total"] is None) != (tables["t_success"] is None):
        raise errors.InvalidInput("t_success", "give both memory counts t_total and t_success, "
                                  "or neither")
    if tables["t_total"] is not None and (tables["t_success"] > tables["t_total"]).any():
        raise errors.InvalidInput("t_success", "T_s cannot exceed T_t for any state-action pair")
    version = _new_version(session, agent, "tabular", body.description)
    for kind, table in tables.items():
        if table is not None:
            _add_artifact(session, version, kind, "npy", array_to_npy(table))
    _point_aliases(session, agent, version, body.aliases)
    session.commit()
    return version


def add_network_version(session: Session, name: str, architecture: str, spec: dict[str, Any],
                        weights: bytes, description: str, aliases: Sequence[str],
                        max_parameters: int) -> Version:
    from service.networks import validate_network

    agent = get_agent(session, name)
    if agent.observation["type"] != "box":
        raise errors.InvalidInput("architecture", "this agent has discrete states: add a "
                                  "tabular version (JSON tables) instead of a Q-network")
    _check_alias_names(aliases)
    meta = validate_network(architecture, spec, weights, agent.observation,
                            len(agent.actions), max_parameters)
    version = _new_version(session, agent, "network", description)
    _add_artifact(session, version, "q_network", "safetensors", weights, meta)
    _point_aliases(session, agent, version, aliases)
    session.commit()
    return version


def _point_aliases(session: Session, agent: Agent, version: Version,
                   names: Sequence[str]) -> None:
    for alias in dict.fromkeys(names):
        row = session.scalar(select(Alias).where(Alias.agent_id == agent.id, Alias.name == alias))
        if row is None:
            session.add(Alias(agent_id=agent.id, name=alias, version_id=version.id))
        else:
            row.version_id = version.id


def get_version(session: Session, agent: Agent, number: int) -> Version:
    v = session.scalar(select(Version).where(Version.agent_id == agent.id,
                                             Version.number == number))
    if v is None:
        raise errors.UnknownVersion(agent.name, number)
    return v


def version_public(session: Session, agent: Agent, version: Version,
                   aliases: dict[str, int] | None = None) -> VersionPublic:
    aliases = aliases if aliases is not None else aliases_of(session, agent.id)
    arts = session.execute(
        select(Artifact.kind, Artifact.format, Artifact.sha256, func.length(Artifact.data),
               Artifact.meta).where(Artifact.version_id == version.id).order_by(Artifact.kind)
    ).all()
    kinds = {a[0] for a in arts}
    methods = ["introspection"]
    if "p_table" in kinds or any(a[0] == "q_network" and a[4].get("success_head") for a in arts):
        methods.insert(0, "learning")
    if "t_total" in kinds:
        methods.insert(0, "memory")
    return VersionPublic(
        agent=agent.name, number=version.number, kind=version.kind,  # type: ignore[arg-type]
        description=version.description, created_at=version.created_at,
        aliases=sorted(a for a, n in aliases.items() if n == version.number),
        artifacts=[ArtifactPublic(kind=k, format=f, sha256=s, size=int(size or 0), meta=m)
                   for k, f, s, size, m in arts],
        methods=methods,  # type: ignore[arg-type]
    )


def list_versions(session: Session, agent: Agent, skip: int,
                  limit: int) -> tuple[list[Version], int]:
    count = session.scalar(select(func.count()).select_from(Version)
                           .where(Version.agent_id == agent.id)) or 0
    rows = session.scalars(select(Version).where(Version.agent_id == agent.id)
                           .order_by(Version.number).offset(skip).limit(limit)).all()
    return list(rows), count


def set_alias(session: Session, name: str, alias: str, number: int) -> None:
    agent = get_agent(session, name)
    if alias == LATEST:
        raise errors.InvalidInput("alias", "`latest` is maintained by the service (it always "
                                  "points to the newest version) and cannot be set")
    version = get_version(session, agent, number)
    _bump(session, agent)
    _point_aliases(session, agent, version, [alias])
    session.commit()


def delete_alias(session: Session, name: str, alias: str) -> None:
    agent = get_agent(session, name)
    row = session.scalar(select(Alias).where(Alias.agent_id == agent.id, Alias.name == alias))
    if row is None:
        raise errors.UnknownAlias(name, alias)
    _bump(session, agent)
    session.delete(row)
    session.commit()


def resolve(session: Session, agent: Agent, alias: str) -> int:
    aliases = aliases_of(session, agent.id)
    if alias not in aliases:
        if not aliases:
            raise errors.NoVersion(agent.name)
        raise errors.UnknownAlias(agent.name, alias)
    return aliases[alias]


def default_version(aliases: dict[str, int], agent: str) -> int:
    """The version used when a request names none: `production`, else `latest`."""
    if PRODUCTION in aliases:
        return aliases[PRODUCTION]
    if LATEST in aliases:
        return aliases[LATEST]
    raise errors.NoVersion(agent)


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
                       .returning(_AGENTS.c.id, _AGENTS.c.observation, _AGENTS.c.actions))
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
    `latest`, as `default_version` picks it, when asked), each with its memory-count artifacts.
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
    return (select(_VERSIONS.c.id, _VERSIONS.c.number, is_default if with_default else false(),
                   _ARTIFACTS.c.id, _ARTIFACTS.c.kind, _ARTIFACTS.c.data, _ARTIFACTS.c.sha256)
            # kind = ... OR kind = ...: IN (...) of a list is expanded into the SQL per call
            .outerjoin(_ARTIFACTS, and_(_ARTIFACTS.c.version_id == _VERSIONS.c.id,
                                        or_(*(_ARTIFACTS.c.kind == k for k in MEMORY_KINDS))))
            .where(_VERSIONS.c.agent_id == agent_id, or_(*wanted)))


_EPISODE_COLUMNS = ("agent_id", "version_id", "episode_id", "success", "n_steps", "pairs",
                    "content_sha256", "created_at", "updated_at")


@functools.cache
def _episode_insert(dialect: str, paramstyle: str) -> str:
    """The INSERT of episode rows, as the driver's own SQL: rows go to its executemany as they
    are, without SQLAlchemy's per-row parameter processing (several times the insert's own cost
    at 100 episodes a batch). `pairs` comes as JSON text, serialised once; PostgreSQL casts it."""
    mark = "?" if paramstyle == "qmark" else "%s"
    marks = [f"CAST({mark} AS JSON)" if c == "pairs" and dialect == "postgresql" else mark
             for c in _EPISODE_COLUMNS]
    return f"INSERT INTO episodes ({', '.join(_EPISODE_COLUMNS)}) VALUES ({', '.join(marks)})"


def stored_timestamp(dialect: Dialect, value: datetime) -> Any:
    """`value` as the episodes' timestamp columns hand it to `dialect`'s driver (text on
    SQLite, where sqlite3 would otherwise convert a datetime in Python for every value)."""
    to_db = _EPISODES.c.created_at.type.dialect_impl(dialect).bind_processor(dialect)
    return value if to_db is None else to_db(value)


def _insert_episodes(conn: Connection, rows: list[tuple[Any, ...]]) -> None:
    """Insert rows of _EPISODE_COLUMNS but the timestamps, which are the same for all of them
    (one transaction), converted once as the column type converts them."""
    dialect = conn.dialect
    now = stored_timestamp(dialect, utcnow())
    conn.exec_driver_sql(_episode_insert(dialect.name, dialect.paramstyle),
                         [(*row, now, now) for row in rows])


@dataclass
class _Memory:
    """A version that new episodes count into, with its memory-count artifacts as stored."""

    version_id: int
    number: int
    stored: dict[str, tuple[int, bytes, str]] = field(default_factory=dict)
    """kind -> (artifact id, .npy bytes, sha256), for the kinds it has."""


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
        if kind is not None:
            memory.stored[kind] = (artifact_id, data, digest)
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
    if agent.observation["type"] != "discrete":
        raise errors.InvalidInput("episodes", "memory counts (and so episode logs) are kept for "
                                  "agents with discrete states only")
    shape = (agent.observation["n"], len(agent.actions))
    flat, bounds = _steps(agent, episodes)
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
    # Per version: the pairs of every new episode, and of the successful ones (Algorithm 1).
    step_into = np.repeat(into, lengths)
    step_success = np.repeat([ep.success for ep in episodes], lengths).astype(bool)
    _add_memory(conn, shape, [
        (memories[number], _counts(flat[step_into == number], shape),
         _counts(flat[(step_into == number) & step_success], shape))
        for number in sorted({n for n in into if n >= 0})])
    session.commit()
    return results


def _counts(flat: NDArray[np.int64], shape: tuple[int, int]) -> NDArray[np.int64]:
    return np.bincount(flat, minlength=shape[0] * shape[1]).astype(np.int64).reshape(shape)


def _add_memory(conn: Connection, shape: tuple[int, int],
                counts: list[tuple[_Memory, NDArray[np.int64], NDArray[np.int64]]]) -> None:
    """Add (total, success) counts to each version's t_total and t_success, making the missing
    ones: one UPDATE for all the stored artifacts, one INSERT for any new ones."""
    updates: list[dict[str, Any]] = []
    inserts: list[dict[str, Any]] = []
    for memory, total, success in counts:
        for kind, delta in (("t_total", total), ("t_success", success)):
            stored = memory.stored.get(kind)
            current = (np.zeros(shape, np.int64) if stored is None else npy_to_array(
                stored[1], stored[2], f"{kind} of version {memory.number}"))
            data = array_to_npy(current.astype(np.int64) + delta)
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
