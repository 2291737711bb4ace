"""Usefulness ratings of explanations read on an agent's page or its live view: rows in, rows
out, and the interval of their mean (studies: service.studies).

The paper's real-world test (Cruz et al., 2021, 5.4) had a person rate each explanation for
usefulness.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from service import errors
from service.explain.cache import AgentCache
from service.explain.questions import parse_states
from service.models import Rating, utcnow
from service.schemas import RatingCreate, RatingPublic

SCALE = (1, 5)
EXPORT_COLUMNS = ("id", "study", "participant", "source", "agent", "version", "state",
                  "chosen_action", "style", "method", "rating", "shown_at", "rated_at",
                  "explanation")


def add_rating(session: Session, cache: AgentCache, body: RatingCreate) -> Rating:
    """A rating of an explanation the service could have given: an agent, version, state and
    action that exist (404 for the agent or version, 422 naming the field otherwise; nothing
    kept). It outlives the agent, as the explanation the person read does."""
    d, _ = cache.get(body.agent, body.version, None)
    if d.discrete:
        parse_states(d, [body.state], batch=False)
    if body.chosen_action not in d.action_ids:
        raise errors.UnknownAction(body.chosen_action, d.action_ids, "chosen_action")
    now = utcnow()
    row = Rating(created_at=now, study_id=None, participant=body.participant, source=body.source,
                 agent=body.agent, version=body.version, state=str(body.state),
                 chosen_action=body.chosen_action, style=body.style, method=body.method,
                 explanation=body.explanation, rating=body.rating, rated_at=now)
    session.add(row)
    session.commit()
    return row


def ratings_of(session: Session, agent: str | None = None) -> list[Rating]:
    """The ratings given outside studies."""
    q = select(Rating).where(Rating.rating.is_not(None), Rating.study_id.is_(None)).order_by(
        Rating.id)
    if agent is not None:
        q = q.where(Rating.agent == agent)
    return list(session.scalars(q).all())


def rating_public(row: Rating, study: str | None) -> RatingPublic:
    return RatingPublic(id=row.id, study=study, participant=row.participant, source=row.source,
                        agent=row.agent, version=row.version, state=row.state,
                        chosen_action=row.chosen_action, style=row.style,
                        method=row.method, explanation=row.explanation,  # type: ignore
                        rating=row.rating, shown_at=row.created_at, rated_at=row.rated_at)


def to_csv(rows: Iterable[RatingPublic]) -> str:
    """CSV of the export; a cell a spreadsheet would run as a formula is quoted with '."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(EXPORT_COLUMNS)
    for r in rows:
        d = r.model_dump(mode="json")
        w.writerow([_cell(d[c]) for c in EXPORT_COLUMNS])
    return out.getvalue()


def _cell(v: Any) -> Any:
    if isinstance(v, str) and v[:1] in ("=", "+", "-", "@", "\t", "\r"):
        return "'" + v
    return "" if v is None else v


def mean_interval(values: Sequence[float], bounds: tuple[float, float] | None = SCALE
                  ) -> tuple[float | None, float | None, float | None]:
    """Mean and 95% interval of the mean (Student's t), clipped to `bounds` (a scale's ends;
    None: not clipped); the interval needs two values."""
    n = len(values)
    if n == 0:
        return None, None, None
    mean = sum(values) / n
    if n < 2:
        return mean, None, None
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = t_quantile(0.975, n - 1) * sd / math.sqrt(n)
    if bounds is None:
        return mean, mean - half, mean + half
    return mean, max(mean - half, bounds[0]), min(mean + half, bounds[1])


def t_quantile(p: float, df: int) -> float:
    """Student's t quantile for 0.5 <= p < 1 with `df` degrees of freedom.

    Here rather than SciPy's `stats.t.ppf` (the same numbers, tests/service/test_studies.py):
    SciPy is 170 MB of the install for this one number. With y = t^2 / (df + t^2), the
    probability of |T| <= t is I_y(1/2, df/2) (Abramowitz and Stegun 26.7.1 and 26.5.27);
    bisection finds the y where it is 2p - 1.
    """
    if not 0.5 <= p < 1 or df < 1:
        raise ValueError(f"t_quantile needs 0.5 <= p < 1 and df >= 1, got p={p}, df={df}")
    target, low, high = 2 * p - 1, 0.0, 1.0
    while high - low > 1e-17 * high:
        mid = (low + high) / 2
        if mid in (low, high):
            break
        low, high = (mid, high) if _beta_regularized(0.5, df / 2, mid) < target else (low, mid)
    y = (low + high) / 2
    return math.sqrt(df * y / (1 - y))


def _beta_regularized(a: float, b: float, x: float) -> float:
    """I_x(a, b), the regularized incomplete beta function, by its continued fraction
    (Numerical Recipes, 3rd ed., 6.4: modified Lentz), on the side where it converges fast."""
    if x <= 0 or x >= 1:
        return 0.0 if x <= 0 else 1.0
    if x > (a + 1) / (a + b + 2):
        return 1 - _beta_regularized(b, a, 1 - x)
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                     + a * math.log(x) + b * math.log1p(-x))
    tiny = 1e-300
    c, d = 1.0, 1 - (a + b) * x / (a + 1)
    d = 1 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 100_000):
        for num in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                    -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1 + num * d
            d = 1 / (d if abs(d) > tiny else tiny)
            c = 1 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1) < 1e-16:
            break
    return front * h / a
