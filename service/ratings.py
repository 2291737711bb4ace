"""Usefulness ratings and studies: rows in, rows out, and the owner's summary.

The paper's real-world test (Cruz et al., 2021, 5.4) had a person rate each explanation for
usefulness; a study here shows participants explanations of one agent's states, each in a
style drawn at random (or from a fixed design), and never tells them which style it was.
"""

from __future__ import annotations

import csv
import io
import json
import math
import secrets
from collections.abc import Iterable, Sequence
from typing import Any

from sqlalchemy import func, select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service import errors
from service.explain.answers import explain
from service.explain.cache import AgentCache
from service.explain.questions import parse_states
from service.models import Rating, Study, utcnow
from service.registry import crud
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
              style: str, chosen_action: str | None = None) -> dict[str, Any]:
    """The /explain answer for one state: the same code, the same numbers and sentences."""
    d, lv = cache.get(agent, None, None)
    body = explain(d, lv, [state], None,
                             [chosen_action] if chosen_action is not None else None, None,
                             style, batch=False)  # type: ignore[arg-type]
    out: dict[str, Any] = json.loads(body)
    return out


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
            answer = answer_of(cache, study.agent, _state(pending.state), pending.style,
                               pending.chosen_action)
            return _trial(study, pending, answer, len(shown))
        number = len(shown)
        if number >= len(study.states):
            return None
        state = study.states[number]
        style = (secrets.choice(study.styles) if study.design == "random"
                 else study.styles[number % len(study.styles)])
        answer = answer_of(cache, study.agent, state, style)
        pending = Rating(study_id=study.id, participant=participant, source="study",
                         agent=study.agent, version=answer["version"], state=str(state),
                         chosen_action=answer["chosen_action"], style=style,
                         method=answer["method"], explanation=answer["explanation"],
                         number=number + 1)
        session.add(pending)
        try:
            session.commit()
        except IntegrityError:  # made meanwhile by the same participant's other request
            session.rollback()
            continue
        return _trial(study, pending, answer, number + 1)
    raise errors.Conflict("this participant's next explanation was asked for several times "
                          "at once; ask again")


def _trial(study: Study, row: Rating, answer: dict[str, Any], number: int) -> TrialPublic:
    return TrialPublic(trial=row.id, study=study.name, number=number,
                       total=len(study.states), agent=study.agent,
                       state_label=answer["state_label"], chosen_action=row.chosen_action,
                       explanation=row.explanation, counterfactuals=answer["counterfactuals"])


def _state(text: str) -> int | str:
    return int(text) if text.isdigit() else text


def rate_trial(session: Session, study: Study, trial: int, participant: str,
               rating: int) -> Rating:
    row = session.scalar(select(Rating).where(Rating.id == trial, Rating.study_id == study.id))
    if row is None or row.participant != participant:
        raise errors.NotFound(f"study {study.name!r} has no explanation {trial} shown to "
                              "this participant")
    row.rating = rating
    row.rated_at = utcnow()
    session.commit()
    return row


def add_rating(session: Session, body: RatingCreate) -> Rating:
    """A rating of an explanation of an agent that exists (404 otherwise, nothing kept); it
    outlives the agent, as the explanation the person read does."""
    crud.get_agent(session, body.agent)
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
    from scipy import stats  # here, not at import: scipy.stats costs a worker about 64 MB

    half = float(stats.t.ppf(0.975, n - 1)) * sd / math.sqrt(n)
    return mean, max(mean - half, SCALE[0]), min(mean + half, SCALE[1])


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
