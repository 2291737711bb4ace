"""The calibration sums read back: per version, source and method (`read`), the statements'
counts, what /explain's answers say of it (`Summary`: calibration, hedge bias, best method),
and the reliability diagram."""

from __future__ import annotations

import io
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from sqlalchemy import Engine, case, func, select
from sqlalchemy.engine import Connection

from service.calibration.scoring import EPISODES_SOURCE, STATEMENTS_SOURCE
from service.models import CalibrationBin, ExpiredStatements, Statement, utcnow
from service.runtime.observability import CALIBRATION_BRIER, CALIBRATION_ECE
from xrl_core.calibration import BINS, BinSums

SOURCES = (STATEMENTS_SOURCE, EPISODES_SOURCE)

_SUMS = select(CalibrationBin.source, CalibrationBin.method, CalibrationBin.bin,
               CalibrationBin.count, CalibrationBin.sum_p, CalibrationBin.sum_y,
               CalibrationBin.sum_sq)


def read(conn: Connection | Any, version_id: int) -> dict[tuple[str, str], BinSums]:
    """(source, method) -> the version's sums."""
    out: dict[tuple[str, str], BinSums] = {}
    for source, method, b, count, sum_p, sum_y, sum_sq in conn.execute(
            _SUMS.where(CalibrationBin.version_id == version_id)):
        s = out.setdefault((source, method), BinSums.empty())
        if 0 <= b < BINS:
            s.count[b], s.sum_p[b], s.sum_y[b], s.sum_sq[b] = count, sum_p, sum_y, sum_sq
    return out


def statement_counts(conn: Connection | Any, version_id: int) -> dict[str, int]:
    """recorded, resolved, pending (waiting for their episode) and unresolved (expired: the
    rows not yet deleted, and the count of those that were), in one query: one snapshot,
    whatever an expiry does meanwhile."""
    now = utcnow()
    s = Statement
    expired = (select(ExpiredStatements.count)
               .where(ExpiredStatements.version_id == version_id).scalar_subquery())
    rows, resolved, pending, gone = conn.execute(select(
        func.count(), func.count(s.resolved_at),
        func.coalesce(func.sum(case((s.resolved_at.is_(None) & (s.expires_at >= now), 1),
                                    else_=0)), 0),
        func.coalesce(expired, 0))
        .where(s.version_id == version_id)).one()
    pending, gone = int(pending), int(gone)
    return {"recorded": rows + gone, "resolved": resolved, "pending": pending,
            "unresolved": rows - resolved - pending + gone}


def publish(agent: str, number: int, sums: dict[tuple[str, str], BinSums]) -> None:
    """The gauges on /metrics, as last read."""
    for (source, method), s in sums.items():
        if s.n:
            labels = (agent, str(number), method, source)
            CALIBRATION_ECE.labels(*labels).set(s.ece or 0.0)
            CALIBRATION_BRIER.labels(*labels).set(s.brier or 0.0)


@dataclass
class Summary:
    """What /explain says of each method's calibration for one version: the statements'
    sums where there are enough of them, else the episodes' (prequential) sums."""

    per_method: dict[str, tuple[str, BinSums]]
    """method -> (source, sums), methods with at least `min_n` resolved only."""

    @classmethod
    def of(cls, sums: dict[tuple[str, str], BinSums], min_n: int) -> Summary:
        per: dict[str, tuple[str, BinSums]] = {}
        for source in reversed(SOURCES):  # statements win where both have enough
            for (src, method), s in sums.items():
                if src == source and s.n >= min_n:
                    per[method] = (source, s)
        return cls(per)

    def best(self, methods: Sequence[str]) -> str | None:
        """The method among `methods` with the lowest Brier score, if any has enough."""
        scored = [(s.brier, m) for m, (_, s) in self.per_method.items()
                  if m in methods and s.brier is not None]
        return min(scored)[1] if scored else None

    def brief(self, reported: Sequence[str]) -> dict[str, dict[str, Any]] | None:
        """The `calibration` of an answer that reports the methods `reported` (None: none of
        them has enough resolved)."""
        cal = {m: {"ece": round(s.ece or 0.0, 6), "brier": round(s.brier or 0.0, 6),
                   "n": s.n, "source": source}
               for m, (source, s) in self.per_method.items() if m in reported}
        return cal or None

    def hedge_bias(self, lead: str, style: str, hedge_ece: float | None) -> float | None:
        """The bias (mean stated - observed) the sentences led by `lead` are hedged with, or
        None when they need no hedge: its ECE is not above `hedge_ece`, or they quote Q-values."""
        known = self.per_method.get(lead)
        if (known is None or hedge_ece is None or style != "probability"
                or (known[1].ece or 0.0) <= hedge_ece):
            return None
        return known[1].bias or 0.0


class SummaryCache:
    """Per version: the summary as of a memory stamp (every episode upload moves it, and only
    episode uploads change the sums), read again when the stamp moved."""

    MAX = 4096

    def __init__(self, engine: Engine):
        self.engine = engine
        self._kept: dict[int, tuple[int, Summary]] = {}
        self._lock = threading.Lock()

    def get(self, agent: str, number: int, version_id: int, memory_stamp: int,
            min_n: int) -> Summary:
        kept = self._kept.get(version_id)
        if kept is not None and kept[0] == memory_stamp:
            return kept[1]
        with self._lock, self.engine.connect() as conn:
            sums = read(conn, version_id)
        publish(agent, number, sums)
        summary = Summary.of(sums, min_n)
        if len(self._kept) >= self.MAX:
            self._kept.clear()
        self._kept[version_id] = (memory_stamp, summary)
        return summary


def reliability_png(title: str, sums: dict[str, BinSums]) -> bytes:
    """The reliability diagram: per method, observed frequency against mean stated
    probability per bin, with the observed rate's Wilson interval; the diagonal is truth."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5, 5), dpi=100)
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], color="0.6", linestyle="--", linewidth=1, label="calibrated")
    for method, s in sums.items():
        rows = s.table()
        if not rows:
            continue
        x = np.array([r["mean_p"] for r in rows])
        y = np.array([r["observed"] for r in rows])
        lo = y - np.array([r["low_ci"] for r in rows])
        hi = np.array([r["high_ci"] for r in rows]) - y
        ax.errorbar(x, y, yerr=[lo, hi], marker="o", capsize=3,
                    label=f"{method} (n={s.n}, ECE={s.ece:.3f})")
    ax.set(xlim=(0, 1), ylim=(0, 1), xlabel="stated probability of success",
           ylabel="observed frequency of success", title=title)
    ax.legend(loc="upper left", fontsize=8)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def calibration_of(session: Any, name: str, version: int | None, methods: Sequence[str] | None,
                   sources: Sequence[str]) -> tuple[int, dict[tuple[str, str], BinSums],
                                                    dict[str, int]]:
    """The version a request names (as /explain picks it), its sums of `sources` and `methods`
    (all when None) and its statements' counts."""
    from service.models import Version
    from service.registry import crud
    from service.registry.rules import version_number

    agent = crud.get_agent(session, name)
    ids = dict(session.execute(select(Version.number, Version.id)
                               .where(Version.agent_id == agent.id)).all())
    number = version_number(crud.aliases_of(session, agent.id), ids.keys(), name, version)
    sums = {k: s for k, s in read(session, ids[number]).items()
            if k[0] in sources and (methods is None or k[1] in methods)}
    publish(name, number, sums)
    return number, sums, statement_counts(session, ids[number])
