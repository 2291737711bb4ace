"""The summary a study's owner reads: per item and condition n, mean, median and a 95%
interval, and the test the design calls for, with its effect size (SciPy).

The unit is the participant: a participant's value in a condition is the mean of their
scores on the item over that condition's trials. Between subjects the conditions' values
are independent samples (Mann-Whitney U for two, Kruskal-Wallis for more); within subjects
they are paired by participant, over those with every condition (Wilcoxon signed-rank for
two, Friedman for more). Random and fixed designs draw conditions per trial: described, not
tested. Everything is computed from the export's rows, so the export reproduces it.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Sequence

from sqlalchemy.orm import Session

from service.models import Study
from service.ratings import mean_interval
from service.schemas.studies import (
    ConditionStats,
    ItemSummary,
    ResponseRow,
    StudyCreate,
    StudySummary,
    StyleSummary,
    TestResult,
)
from service.studies import export
from service.studies.flow import definition
from xrl_core.extras import installed

NEEDS_SCIPY = "the test needs SciPy: pip install 'xrl-explain[studies]'"


def describe(condition: str, values: Sequence[float]) -> ConditionStats:
    mean, low, high = mean_interval(values, bounds=None)
    return ConditionStats(condition=condition, n=len(values), mean=mean,
                          median=statistics.median(values) if values else None,
                          low=low, high=high)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def between_test(groups: list[list[float]]) -> TestResult:
    from scipy import stats

    n = sum(len(g) for g in groups)
    if len(groups) == 2:
        r = stats.mannwhitneyu(groups[0], groups[1], alternative="two-sided")
        u = float(r.statistic)
        return TestResult(name="mann-whitney-u", statistic=u, p=_finite(r.pvalue),
                          effect="rank-biserial",
                          effect_size=2 * u / (len(groups[0]) * len(groups[1])) - 1, n=n)
    h = stats.kruskal(*groups)
    return TestResult(name="kruskal-wallis", statistic=float(h.statistic),
                      p=_finite(h.pvalue), effect="epsilon-squared",
                      effect_size=float(h.statistic) / (n - 1), n=n)


def within_test(columns: list[list[float]]) -> TestResult:
    from scipy import stats

    n = len(columns[0])
    if len(columns) == 2:
        d = [a - b for a, b in zip(columns[0], columns[1], strict=True)]
        r = stats.wilcoxon(columns[0], columns[1])
        nonzero = [x for x in d if x != 0]
        ranks = stats.rankdata([abs(x) for x in nonzero])
        plus = sum(rk for rk, x in zip(ranks, nonzero, strict=True) if x > 0)
        minus = sum(rk for rk, x in zip(ranks, nonzero, strict=True) if x < 0)
        return TestResult(name="wilcoxon", statistic=float(r.statistic), p=_finite(r.pvalue),
                          effect="rank-biserial",
                          effect_size=float((plus - minus) / (plus + minus)), n=n)
    f = stats.friedmanchisquare(*columns)
    k = len(columns)
    return TestResult(name="friedman", statistic=float(f.statistic), p=_finite(f.pvalue),
                      effect="kendall-w", effect_size=float(f.statistic) / (n * (k - 1)), n=n)


def item_summary(d: StudyCreate, data: list[ResponseRow], item: str,
                 scope: str) -> ItemSummary:
    names = [c.name for c in d.conditions]
    per: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in data:
        if r.item == item:
            per[r.condition][r.participant].append(r.score)
    if scope == "questionnaire" and d.design != "between":
        names = [""]
    values = {c: {p: statistics.fmean(v) for p, v in per[c].items()} for c in names}
    stats_ = [describe(c or "all", list(values[c].values())) for c in names]
    test, note = None, ""
    if d.design in ("random", "fixed"):
        note = "no test: this design draws the condition per trial"
    elif len(names) < 2:
        note = "no test: asked once per participant, after every condition"
    elif not installed("scipy"):
        note = NEEDS_SCIPY
    else:
        try:
            if d.design == "between":
                groups = [list(values[c].values()) for c in names]
                if min(len(g) for g in groups) >= 1 and sum(len(g) for g in groups) > 2:
                    test = between_test(groups)
                else:
                    note = "no test yet: too few participants"
            else:
                complete = sorted(set.intersection(*(set(values[c]) for c in names)))
                if len(complete) >= 2:
                    test = within_test([[values[c][p] for p in complete] for c in names])
                else:
                    note = "no test yet: too few participants with every condition"
        except ValueError as e:  # e.g. every value the same: SciPy has no test then
            test, note = None, f"no test: {e}"
    return ItemSummary(item=item, scope=scope, conditions=stats_, test=test,  # type: ignore
                       note=note)


def summary(session: Session, study: Study) -> StudySummary:
    d = definition(study)
    data = export.rows(session, study)
    first = d.items[0].id
    styles = []
    for c in d.conditions:
        scores = [r.score for r in data if r.item == first and r.condition == c.name]
        mean, low, high = mean_interval(scores, bounds=(d.items[0].min, d.items[0].max))
        styles.append(StyleSummary(style=c.name, count=len(scores), mean=mean, low=low,
                                   high=high))
    items = ([item_summary(d, data, i.id, "trial") for i in d.items]
             + [item_summary(d, data, i.id, "questionnaire") for i in d.questionnaire])
    checks = {i.id: str(i.expected) for i in d.questionnaire if i.expected is not None}
    failed = sorted({r.participant for r in data if r.trial is None and r.item in checks
                     and r.response != checks[r.item]})
    return StudySummary(study=study.name, version=study.version, design=d.design,
                        participants=len({r.participant for r in data}), count=len(data),
                        styles=styles, items=items, attention_failed=failed)
