"""What calibration adds to /explain: the version's summary (its calibration in the answer,
the hedge, the best-calibrated lead) and the statements recorded for a named episode."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import Engine
from starlette.concurrency import run_in_threadpool

from service import errors
from service.calibration.statements import StatementWriter, statement_rows
from service.calibration.summary import Summary, SummaryCache
from service.explain.answer import Answer
from service.explain.loaded import AgentDef, LoadedVersion


class Calibration:
    """One per app: the statement writer and the summaries of the versions asked about."""

    def __init__(self, engine: Engine, ttl_s: float, max_per_episode: int = 10_000):
        self.writer = StatementWriter(engine, ttl_s, max_per_episode)
        self.summaries = SummaryCache(engine)

    def summary(self, d: AgentDef, lv: LoadedVersion, memory_stamp: int) -> Summary:
        return self.summaries.get(d.name, lv.number, lv.id, memory_stamp, d.calibration_min_n)

    async def record(self, d: AgentDef, lv: LoadedVersion, answer: Answer, episode_id: str,
                     steps: Sequence[int | None]) -> None:
        """Commit the statements of an answer (with those of the requests waiting at the same
        time); returns once they are committed."""
        if answer.count <= 64:
            rows = statement_rows(answer, d.id, lv.id, episode_id, steps)
        else:  # a large batch's rows take a while: off the event loop
            rows = await run_in_threadpool(statement_rows, answer, d.id, lv.id, episode_id, steps)
        await self.writer.record(rows)


def batch_steps(n_states: int, steps: Sequence[int] | None) -> list[int | None]:
    """The step of each state of an /explain/batch question with an `episode_id`."""
    if steps is None:
        return list(range(n_states))
    if len(steps) != n_states:
        raise errors.BadShape("steps", f"has {len(steps)} entries; expected one per state "
                                       f"({n_states})")
    return list(steps)
