"""Statements: what /explain told a robot that named its episode, committed before the answer.

A statement the robot was given must not be lost, so the answer waits for its commit; the
statements of the requests waiting at one time share one transaction (`StatementWriter`, as
`service.explain.freshness.CoalescedStamps` shares the stamp query), so a loaded worker makes
one commit per round trip instead of one per request.
"""

from __future__ import annotations

import asyncio
from collections import Counter
from collections.abc import Sequence
from datetime import timedelta
from typing import Any

import orjson
from sqlalchemy import Connection, Engine, func, select
from sqlalchemy.exc import IntegrityError
from starlette.concurrency import run_in_threadpool

from service import errors
from service.explain.answer import Answer
from service.models import Statement, driver_insert, driver_timestamp, utcnow
from service.registry.rules import METHOD_ORDER
from service.runtime.observability import STATEMENTS, child


def statement_rows(answer: Answer, agent_id: int, version_id: int, episode_id: str,
                   steps: Sequence[int | None]) -> list[dict[str, Any]]:
    """The statements of an answer, one per state asked (`steps` in order): the lead method,
    the chosen action, and every compared action's probability by every method reported."""
    stated = _stated(answer)
    return [{"agent_id": agent_id, "version_id": version_id, "episode_id": episode_id,
             "step": step, **stated[r]}
            for r, step in zip(answer.order.tolist(), steps, strict=True)]


def _stated(a: Answer) -> list[dict[str, Any]]:
    """What each distinct row of the answer states."""
    p = {m: e.p.tolist() for m, e in a.estimates.items()}
    stated = []
    for i, j in enumerate(a.chosen_columns):
        probabilities = {m: dict(zip(a.actions, rows[i], strict=True)) for m, rows in p.items()}
        stated.append({"method": a.method, "chosen": a.actions[j],
                       "probabilities": probabilities,
                       **{f"p_{m}": p[m][i][j] if m in p else None for m in METHOD_ORDER}})
    return stated


_COLUMNS = ("agent_id", "version_id", "episode_id", "step", "method", "chosen", "probabilities",
            *(f"p_{m}" for m in METHOD_ORDER))
_INSERTED = (*_COLUMNS, "created_at", "expires_at")
"""The columns inserted: the rows' own, then the timestamps that all of a commit share."""


class StatementWriter:
    """Commits the statements of the requests waiting together in one transaction.

    Requests that arrive while a commit is out wait for the next, sent when it returns; each
    is answered only once its statements are committed. If a shared commit fails, each
    request's statements are committed on their own, so one bad request (its version deleted
    meanwhile) fails alone.
    """

    def __init__(self, engine: Engine, ttl_s: float, max_per_episode: int = 10_000):
        self.engine = engine
        self.ttl = timedelta(seconds=ttl_s)
        self.max_per_episode = max_per_episode
        self._loop: asyncio.AbstractEventLoop | None = None
        self._waiting: list[tuple[asyncio.Future[None], list[dict[str, Any]]]] = []
        self._task: asyncio.Task[None] | None = None
        self.commits = 0
        """Transactions committed (tests watch it)."""

    async def record(self, rows: list[dict[str, Any]]) -> None:
        loop = asyncio.get_running_loop()
        if loop is not self._loop:  # a new event loop (tests start several): start afresh
            self._loop, self._waiting, self._task = loop, [], None
        done: asyncio.Future[None] = loop.create_future()
        self._waiting.append((done, rows))
        if self._task is None:
            self._task = loop.create_task(self._run())
        await asyncio.shield(done)  # one client going away must not cancel the others' commit

    async def _run(self) -> None:
        try:
            while self._waiting:
                batch, self._waiting = self._waiting, []
                try:
                    await run_in_threadpool(self.commit, [r for _, rs in batch for r in rs])
                    outcomes: list[BaseException | None] = [None] * len(batch)
                except Exception as e:
                    if len(batch) == 1:
                        outcomes = [e]
                    else:
                        outcomes = [await self._alone(rows) for _, rows in batch]
                for (done, _), error in zip(batch, outcomes, strict=True):
                    if error is None:
                        done.set_result(None)
                    else:
                        done.set_exception(error)
        finally:
            self._task = None

    async def _alone(self, rows: list[dict[str, Any]]) -> BaseException | None:
        try:
            await run_in_threadpool(self.commit, rows)
            return None
        except Exception as e:
            return e

    def commit(self, rows: list[dict[str, Any]]) -> None:
        now = utcnow()
        try:
            with self.engine.begin() as conn:
                self._check_episodes(conn, rows)
                dialect = conn.dialect
                stamps = (driver_timestamp(dialect, now), driver_timestamp(dialect, now + self.ttl))
                # ON CONFLICT DO NOTHING: a retried question (same episode and step) is kept
                # once, as it was first answered. As the driver's own SQL: most of a commit's
                # cost was SQLAlchemy's per-row parameter processing.
                sql = driver_insert("statements", _INSERTED, "probabilities", dialect.name,
                                    dialect.paramstyle, " ON CONFLICT DO NOTHING")
                conn.exec_driver_sql(sql, [
                    (*(orjson.dumps(r[c]).decode() if c == "probabilities" else r[c]
                       for c in _COLUMNS), *stamps) for r in rows])
                self.commits += 1
            child(STATEMENTS, "recorded").inc(len(rows))
        except IntegrityError as e:  # the version went away while it was being explained
            raise errors.Conflict("the version explained was deleted before its statement "
                                  "could be recorded; ask again") from e

    def _check_episodes(self, conn: Connection, rows: list[dict[str, Any]]) -> None:
        """Refuse statements without a step that would take their episode past
        XRL_MAX_STATEMENTS_PER_EPISODE of them: one count per agent, in the commit's
        transaction (two workers committing to one episode at the same moment may each pass
        it by their own rows). Those with a step need no count: their steps are below the cap
        (`check_steps`), and a step is recorded once."""
        adding = Counter((r["agent_id"], r["episode_id"]) for r in rows if r["step"] is None)
        for agent_id in {a for a, _ in adding}:
            episodes = [e for a, e in adding if a == agent_id]
            held: dict[str, int] = {e: n for e, n in conn.execute(
                select(Statement.episode_id, func.count()).where(
                    Statement.agent_id == agent_id, Statement.episode_id.in_(episodes),
                    Statement.step.is_(None))
                .group_by(Statement.episode_id))}
            for episode in episodes:
                n = held.get(episode, 0)
                if n + adding[(agent_id, episode)] > self.max_per_episode:
                    raise errors.InvalidInput("episode_id", (
                        f"episode {episode!r} holds {n} statements without a step; "
                        f"{adding[(agent_id, episode)]} more would pass the "
                        f"{self.max_per_episode} one episode may hold (setting "
                        "XRL_MAX_STATEMENTS_PER_EPISODE)"))


def check_steps(steps: Sequence[int | None], cap: int, field: str) -> None:
    """Steps of an episode run from 0 to `cap` - 1 (XRL_MAX_STATEMENTS_PER_EPISODE): with one
    statement per step, an episode holds at most `cap` of them."""
    for i, step in enumerate(steps):
        if step is not None and step >= cap:
            raise errors.InvalidInput(field if field == "step" else [field, i], (
                f"step {step} is past the {cap} statements one episode may hold (setting "
                f"XRL_MAX_STATEMENTS_PER_EPISODE): steps run from 0 to {cap - 1}"))
