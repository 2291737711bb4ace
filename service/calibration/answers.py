"""What calibration adds to /explain: the version's summary (its calibration in the answer,
the hedge, the best-calibrated lead) and the statements recorded for a named episode."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import Engine

from service import errors
from service.calibration.statements import StatementWriter, statement_rows
from service.calibration.summary import Summary, SummaryCache
from service.explain.loaded import AgentDef, LoadedVersion

BEST_CALIBRATED = "best_calibrated"


class Calibration:
    """One per app: the statement writer and the summaries of the versions asked about."""

    def __init__(self, engine: Engine, ttl_s: float, max_per_episode: int = 10_000):
        self.writer = StatementWriter(engine, ttl_s, max_per_episode)
        self.summaries = SummaryCache(engine)

    def summary(self, d: AgentDef, lv: LoadedVersion, memory_stamp: int) -> Summary:
        return self.summaries.get(d.name, lv.number, lv.id, memory_stamp, d.calibration_min_n)

    @staticmethod
    def lead(d: AgentDef, summary: Summary, asked: Sequence[str] | None,
             reported: Sequence[str]) -> str | None:
        """The method that leads when the agent's default is `best_calibrated` and the request
        names none: the lowest Brier score among those with enough resolved statements."""
        if asked or d.default_method != BEST_CALIBRATED:
            return None
        return summary.best(reported)

    async def record(self, d: AgentDef, lv: LoadedVersion, content: bytes, episode_id: str,
                     steps: Sequence[int | None]) -> None:
        """Commit the statements of an answer; returns once they are committed."""
        await self.writer.record(statement_rows(content, d.id, lv.id, episode_id, steps))

    def record_now(self, d: AgentDef, lv: LoadedVersion, content: bytes, episode_id: str,
                   steps: Sequence[int | None]) -> None:
        """The same, from a thread (a batch: one commit of its own)."""
        self.writer.commit(statement_rows(content, d.id, lv.id, episode_id, steps))


def batch_steps(n_states: int, steps: Sequence[int] | None) -> list[int | None]:
    """The step of each state of an /explain/batch question with an `episode_id`."""
    if steps is None:
        return list(range(n_states))
    if len(steps) != n_states:
        raise errors.BadShape("steps", f"has {len(steps)} entries; expected one per state "
                                       f"({n_states})")
    return list(steps)
