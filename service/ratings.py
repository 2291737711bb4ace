"""Usefulness ratings and studies: rows in, rows out, and the owner's summary.

The paper's real-world test (Cruz et al., 2021, 5.4) had a person rate each explanation for
usefulness; a study here shows participants explanations of one agent's states, each in a
style drawn at random (or from a fixed design), and never tells them which style it was.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import secrets
from collections.abc import Iterable, Sequence
from typing import Any

from sqlalchemy import func, select, update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service import errors
from service.explain.answer import Answer, Said, explain, sentences
from service.explain.cache import AgentCache
from service.explain.questions import ask, parse_states
from service.models import Rating, Study, StudyParticipant, utcnow
from service.schemas import (
    RatingCreate,
    RatingPublic,
    StudyCreate,
    StudyPublic,
    StudySummary,
    StyleSummary,
    TrialPublic,
)

SCALE = (1, 5)
EXPORT_COLUMNS = ("id", "study", "participant", "source", "agent", "version", "state",
                  "chosen_action", "style", "method", "rating", "shown_at", "rated_at",
                  "explanation")


class UnknownStudy(errors.NotFound):
    def __init__(self, name: str):
        super().__init__(f"unknown study {name!r}")


class StudyExists(errors.Conflict):
    def __init__(self, name: str, existing: str | None = None):
        if existing is None or existing == name:
            super().__init__(f"a study named {name!r} already exists")
        else:
            super().__init__(f"a study named {existing!r} already exists, and {name!r} differs "
                             "from it only in case or in its trailing . _ -: pick a name people "
                             "cannot mistake for it")


def folded(name: str) -> str:
    """A study's name as people read it: `pilot`, `Pilot` and `pilot.` are one study to a
    participant typing or being sent its address, so no two studies may share this."""
    return name.lower().rstrip("._-")


def create_study(session: Session, cache: AgentCache, name: str,
                 body: StudyCreate) -> Study:
    d, _ = cache.get(body.agent, None, None)
    if not d.discrete:
        raise errors.InvalidInput("agent", f"agent {body.agent!r} has image observations; a "
                                  "study shows states of an agent with discrete states")
    parse_states(d, list(body.states), batch=True)  # each state must exist
    # Studies are few (a name a research question): comparing every name costs nothing. Two
    # creates of near-duplicate names at the same moment can both pass; of the same name, the
    # unique constraint below still refuses one.
    for existing in session.scalars(select(Study.name)):
        if folded(existing) == folded(name):
            raise StudyExists(name, existing)
    study = Study(name=name, description=body.description, agent=body.agent,
                  states=list(body.states), design=body.design, styles=list(body.styles))
    session.add(study)
    try:
        session.commit()
    except IntegrityError as e:  # a concurrent create of the same name
        session.rollback()
        raise StudyExists(name) from e
    return study


def get_study(session: Session, name: str) -> Study:
    study = session.scalar(select(Study).where(Study.name == name))
    if study is None:
        raise UnknownStudy(name)
    return study


def study_public(study: Study) -> StudyPublic:
    return StudyPublic(name=study.name, agent=study.agent, states=study.states,
                       design=study.design, styles=study.styles,  # type: ignore[arg-type]
                       description=study.description, created_at=study.created_at)


def answer_of(cache: AgentCache, agent: str, state: Any,
              style: str, chosen_action: str | None = None) -> tuple[Answer, Said]:
    """The /explain answer for one state and its words: the same code, the same numbers and
    sentences."""
    d, lv = cache.get(agent, None, None)
    a = explain(d, lv, ask(d, lv, [state], None,
                           [chosen_action] if chosen_action is not None else None, None,
                           False, style))  # type: ignore[arg-type]
    return a, sentences(a)


def next_trial(session: Session, cache: AgentCache, study: Study,
               participant: str) -> TrialPublic | None:
    """The participant's unrated explanation, else the next one; None when all are rated.

    Asked twice at once (a double click, a retried request), it makes one trial: a trial's
    number in its participant's sequence is unique, so the later insert fails, and that
    request answers with the trial the other one made.
    """
    for _ in range(2):
        shown = session.scalars(select(Rating).where(
            Rating.study_id == study.id, Rating.participant == participant)
            .order_by(Rating.id)).all()
        pending = next((r for r in shown if r.rating is None), None)
        if pending is not None:  # shown again after a reload: the same question, asked again
            made = answer_of(cache, study.agent, _state(pending.state), pending.style,
                             pending.chosen_action)
            return _trial(study, pending, made, len(shown))
        number = len(shown)
        if number >= len(study.states):
            return None
        state = study.states[number]
        style = (secrets.choice(study.styles) if study.design == "random"
                 else study.styles[number % len(study.styles)])
        made = answer_of(cache, study.agent, state, style)
        answer, said = made
        pending = Rating(study_id=study.id, participant=participant, source="study",
                         agent=study.agent, version=answer.version, state=str(state),
                         chosen_action=answer.chosen_actions[0],
                         style=style, method=answer.method, explanation=said.explanations[0],
                         number=number + 1)
        session.add(pending)
        try:
            session.commit()
        except IntegrityError:  # made meanwhile by the same participant's other request
            session.rollback()
            continue
        return _trial(study, pending, made, number + 1)
    raise errors.Conflict("this participant's next explanation was asked for several times "
                          "at once; ask again")


def _trial(study: Study, row: Rating, made: tuple[Answer, Said], number: int) -> TrialPublic:
    answer, said = made
    return TrialPublic(trial=row.id, study=study.name, number=number,
                       total=len(study.states), agent=study.agent,
                       state_label=answer.state_label[0], chosen_action=row.chosen_action,
                       explanation=row.explanation, counterfactuals=said.counterfactuals[0])


def _state(text: str) -> int | str:
    return int(text) if text.isdigit() else text


def rate_trial(session: Session, study: Study, trial: int, participant: str,
               rating: int) -> Rating:
    """The participant's rating of a trial shown to them, given once (409 after)."""
    row = session.scalar(select(Rating).where(Rating.id == trial, Rating.study_id == study.id))
    if row is None or row.participant != participant:
        raise errors.NotFound(f"study {study.name!r} has no explanation {trial} shown to "
                              "this participant")
    # Set only while unset, in the UPDATE itself: two ratings at once keep the first.
    done = session.execute(update(Rating).where(Rating.id == row.id, Rating.rating.is_(None))
                           .values(rating=rating, rated_at=utcnow()))
    if getattr(done, "rowcount", 1) != 1:
        session.rollback()
        raise errors.Conflict(f"explanation {trial} of study {study.name!r} is rated already; "
                              "a participant rates each explanation once")
    session.commit()
    session.refresh(row)
    return row


class TokenRefused(errors.Forbidden):
    def __init__(self, study: str):
        super().__init__(f"the participant token is not one study {study!r} issued")


def invite(session: Session, study: Study, participant: str) -> str:
    """A new participant of `study` and their token (only its SHA-256 is kept): 409 when the
    participant was invited already."""
    token = secrets.token_urlsafe(32)
    session.add(StudyParticipant(study_id=study.id, participant=participant,
                                 token_sha256=hashlib.sha256(token.encode()).hexdigest()))
    try:
        session.commit()
    except IntegrityError as e:
        session.rollback()
        raise errors.Conflict(f"participant {participant!r} of study {study.name!r} was "
                              "invited already") from e
    return token


def participant_of(session: Session, study: Study, token: str) -> str:
    """The participant that `token` names in `study` (403 for any other token)."""
    name = session.scalar(select(StudyParticipant.participant).where(
        StudyParticipant.study_id == study.id,
        StudyParticipant.token_sha256 == hashlib.sha256(token.encode()).hexdigest()))
    if name is None:
        raise TokenRefused(study.name)
    return name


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


def ratings_of(session: Session, study: Study | None,
               agent: str | None = None) -> list[Rating]:
    """The rated rows of a study (or, without one, the ratings given outside studies)."""
    q = select(Rating).where(Rating.rating.is_not(None)).order_by(Rating.id)
    q = q.where(Rating.study_id == study.id) if study is not None else q.where(
        Rating.study_id.is_(None))
    if agent is not None:
        q = q.where(Rating.agent == agent)
    return list(session.scalars(q).all())


def rating_public(row: Rating, study: str | None) -> RatingPublic:
    return RatingPublic(id=row.id, study=study, participant=row.participant, source=row.source,
                        agent=row.agent, version=row.version, state=row.state,
                        chosen_action=row.chosen_action, style=row.style,  # type: ignore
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


def mean_interval(values: Sequence[int]) -> tuple[float | None, float | None, float | None]:
    """Mean and 95% interval of the mean (Student's t), within the 1-5 scale; the interval
    needs two ratings."""
    n = len(values)
    if n == 0:
        return None, None, None
    mean = sum(values) / n
    if n < 2:
        return mean, None, None
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = t_quantile(0.975, n - 1) * sd / math.sqrt(n)
    return mean, max(mean - half, SCALE[0]), min(mean + half, SCALE[1])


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


def summary(session: Session, study: Study) -> StudySummary:
    rows = ratings_of(session, study)
    per: list[StyleSummary] = []
    for style in dict.fromkeys(study.styles):
        values = [r.rating for r in rows if r.style == style and r.rating is not None]
        mean, low, high = mean_interval(values)
        per.append(StyleSummary(style=style, count=len(values), mean=mean,  # type: ignore
                                low=low, high=high))
    participants = session.scalar(select(func.count(func.distinct(Rating.participant))).where(
        Rating.study_id == study.id, Rating.rating.is_not(None))) or 0
    return StudySummary(study=study.name, participants=participants, count=len(rows),
                        styles=per)
