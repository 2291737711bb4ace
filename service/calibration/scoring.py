"""Scoring at episode ingestion, in the episode's own transaction: the statements made for
each new episode resolved against its outcome, and its steps scored prequentially.

Both only add to per-bin sums (`calibration_bins`), so the cost is constant per statement and
per step; a re-sent episode is not new, so it changes nothing here either.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from sqlalchemy import (
    ARRAY,
    JSON,
    Integer,
    String,
    Table,
    any_,
    bindparam,
    func,
    literal_column,
    select,
    text,
    update,
)
from sqlalchemy.engine import Connection

from service.models import Artifact, Base, Statement, utcnow
from service.registry.artifacts import npy_to_array
from service.registry.rules import METHOD_ORDER
from service.runtime.observability import STATEMENTS, child
from xrl_core.calibration import BinSums, prequential_memory
from xrl_core.success import IntrospectionEstimator

ENABLED = True
"""Score episodes as they are recorded (bench/ingest.py turns it off for its baseline)."""

STATEMENTS_SOURCE, EPISODES_SOURCE = "statements", "episodes"
TABLE_KINDS = ("q_table", "p_table")
"""The artifacts the prequential scores read besides the memory counts."""


class Stored(NamedTuple):
    """A version new episodes count into, as stored before them: its id, memory counts (None
    where it has none yet) and the sha256 of each of its TABLE_KINDS it has."""

    version_id: int
    t_total: NDArray[np.int64] | None
    t_success: NDArray[np.int64] | None
    tables: dict[str, str]



def core_table(model: type[Base]) -> Table:
    table = model.__table__
    assert isinstance(table, Table)
    return table


_STATEMENTS, _ARTIFACTS = core_table(Statement), core_table(Artifact)


@functools.cache
def _resolve(dialect: str) -> Any:
    """Resolve the agent's unexpired, unresolved statements of the episodes `ids`, those of
    `won` as successes: one UPDATE, each statement's chosen action's numbers returned."""
    s = _STATEMENTS.c

    # The ids as one parameter, as service.registry.episodes looks up known episodes: an array
    # on PostgreSQL, a JSON array read by json_each on SQLite (no list expanded per call).
    def among(name: str) -> Any:
        if dialect == "postgresql":
            return s.episode_id == any_(bindparam(name, type_=ARRAY(String)))
        return s.episode_id.in_(select(literal_column("value"))
                                .select_from(func.json_each(bindparam(name, type_=JSON))))

    return (update(_STATEMENTS)
            .where(s.agent_id == bindparam("b_agent_id", type_=Integer), among("ids"),
                   s.resolved_at.is_(None), s.expires_at >= bindparam("b_now"))
            .values(resolved_at=bindparam("b_now"), success=among("won"))
            .returning(s.version_id, s.success, *(s[f"p_{m}"] for m in METHOD_ORDER)))


_UPSERT = text(
    "INSERT INTO calibration_bins (version_id, source, method, bin, count, sum_p, sum_y, sum_sq) "
    "VALUES (:version_id, :source, :method, :bin, :count, :sum_p, :sum_y, :sum_sq) "
    "ON CONFLICT (version_id, source, method, bin) DO UPDATE SET "
    "count = calibration_bins.count + excluded.count, "
    "sum_p = calibration_bins.sum_p + excluded.sum_p, "
    "sum_y = calibration_bins.sum_y + excluded.sum_y, "
    "sum_sq = calibration_bins.sum_sq + excluded.sum_sq")

_DATA = select(_ARTIFACTS.c.data).where(_ARTIFACTS.c.version_id == bindparam("version_id"),
                                        _ARTIFACTS.c.kind == bindparam("kind"))
_DECODED: OrderedDict[str, NDArray[np.float64]] = OrderedDict()
"""Stored tables by sha256 (artifacts are immutable), the last few decoded."""
_DECODED_MAX = 32


def _table(conn: Connection, version_id: int, kind: str, digest: str) -> NDArray[np.float64]:
    table = _DECODED.get(digest)
    if table is None:
        data = conn.execute(_DATA, {"version_id": version_id, "kind": kind}).scalar_one()
        table = npy_to_array(data, digest, kind).astype(np.float64)
        _DECODED[digest] = table
        if len(_DECODED) > _DECODED_MAX:
            _DECODED.popitem(last=False)
    return table


def score_episodes(conn: Connection, agent: Any, flat: NDArray[np.int64],
                   lengths: Sequence[int], into: Sequence[int], success: Sequence[bool],
                   episode_ids: Sequence[str], memories: dict[int, Stored]) -> None:
    """Add the new episodes (`into[e]` >= 0: the version number episode e counts into) to the
    calibration sums.

    `agent`: its row (id, observation, actions, r_t, sigma, r_min); `flat`: every step's
    state * n_actions + action, the episodes end to end; `memories`: version number -> what
    that version had stored before this batch.
    """
    if not ENABLED:
        return
    scored = _Scored()
    _statements(conn, agent.id, into, success, episode_ids, scored)
    _prequential(conn, agent, flat, lengths, into, success, memories, scored)
    rows = [{"version_id": v, "source": source, "method": m, "bin": int(b),
             "count": int(s.count[b]), "sum_p": float(s.sum_p[b]), "sum_y": float(s.sum_y[b]),
             "sum_sq": float(s.sum_sq[b])}
            for (v, source, m), s in scored.sums() for b in np.flatnonzero(s.count)]
    if rows:
        conn.execute(_UPSERT, rows)


class _Scored:
    """Stated probabilities and outcomes per (version id, source, method), summed per bin in
    one pass at the end."""

    def __init__(self) -> None:
        self.keys: dict[tuple[int, str, str], int] = {}
        self.parts: list[tuple[int, NDArray[np.float64], NDArray[np.bool_]]] = []

    def add(self, key: tuple[int, str, str], p: NDArray[np.float64],
            y: NDArray[np.bool_]) -> None:
        if len(p):
            self.parts.append((self.keys.setdefault(key, len(self.keys)), p, y))

    def sums(self) -> list[tuple[tuple[int, str, str], BinSums]]:
        if not self.parts:
            return []
        group = np.concatenate([np.full(len(p), g) for g, p, _ in self.parts])
        sums = BinSums.of_groups(group, np.concatenate([p for _, p, _ in self.parts]),
                                 np.concatenate([y for _, _, y in self.parts]), len(self.keys))
        return sorted(zip(self.keys, sums, strict=True))


def _statements(conn: Connection, agent_id: int, into: Sequence[int], success: Sequence[bool],
                episode_ids: Sequence[str], scored: _Scored) -> None:
    new = [e for e, n in enumerate(into) if n >= 0]
    rows = conn.execute(_resolve(conn.dialect.name), {
        "b_agent_id": agent_id, "b_now": utcnow(), "ids": [episode_ids[e] for e in new],
        "won": [episode_ids[e] for e in new if success[e]]}).all()
    if not rows:
        return
    child(STATEMENTS, "resolved").inc(len(rows))
    by_version: dict[int, list[Any]] = {}
    for row in rows:
        by_version.setdefault(row[0], []).append(row[1:])
    for version_id, resolved in by_version.items():
        table = np.array(resolved, dtype=np.float64)  # success, then p per method; NaN: null
        for j, m in enumerate(METHOD_ORDER, start=1):
            stated = ~np.isnan(table[:, j])
            scored.add((version_id, STATEMENTS_SOURCE, m), table[stated, j],
                       table[stated, 0] > 0.5)


def _prequential(conn: Connection, agent: Any, flat: NDArray[np.int64], lengths: Sequence[int],
                 into: Sequence[int], success: Sequence[bool], memories: dict[int, Stored],
                 scored: _Scored) -> None:
    """Each step (s, a) of a new episode against its outcome: the memory-based estimate as the
    counts stood before the episode (pairs tried before only: from no evidence the service
    states nothing worth scoring), the learning- and introspection-based ones from the
    version's tables."""
    if not len(flat):  # outcomes only (agents without discrete states): nothing to score
        return
    step_into = np.repeat(np.asarray(into, dtype=np.int64), lengths)
    step_episode = np.repeat(np.arange(len(into)), lengths)
    step_success = np.repeat(np.asarray(success, dtype=bool), lengths)
    size = agent.observation["n"] * len(agent.actions)
    for number in sorted({n for n in into if n >= 0}):
        version_id, t_total, t_success, tables = memories[number]
        mask = step_into == number
        f, y = flat[mask], step_success[mask]
        zeros = np.zeros(size, np.int64)
        p, tries = prequential_memory(
            f, step_episode[mask], y, zeros if t_total is None else t_total.reshape(-1),
            zeros if t_success is None else t_success.reshape(-1))
        scored.add((version_id, EPISODES_SOURCE, "memory"), p[tries > 0], y[tries > 0])
        q_digest = tables.get("q_table")
        if q_digest is not None:
            q = _table(conn, version_id, "q_table", q_digest).reshape(-1)[f]
            pi = IntrospectionEstimator(lambda x: x, agent.r_t, agent.sigma,
                                        agent.r_min).from_q(q).p
            scored.add((version_id, EPISODES_SOURCE, "introspection"), pi, y)
        p_digest = tables.get("p_table")
        if p_digest is not None:
            pl = np.clip(_table(conn, version_id, "p_table", p_digest).reshape(-1)[f], 0, 1)
            scored.add((version_id, EPISODES_SOURCE, "learning"), pl, y)
