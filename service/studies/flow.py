"""A study's rows in and out: its definition, its participants, and each participant's way
through it (consent, trials, questionnaire, debrief), which a reload resumes.

Every step is recorded once: a trial's number in its participant's sequence is unique (two
"next" requests at once make one trial), and so is a response's (participant, trial number,
item): a double submission is a 409, with nothing recorded twice.
"""

from __future__ import annotations

import hashlib
import secrets
from dataclasses import dataclass
from typing import Any

from sqlalchemy import delete, func, select, update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service import errors
from service.explain.cache import AgentCache
from service.explain.questions import parse_states
from service.models import Rating, Study, StudyParticipant, StudyResponse, utcnow
from service.schemas.studies import (
    Item,
    ParticipantWithdrawn,
    SessionPublic,
    StudyCreate,
    StudyPublic,
    TrialPublic,
)
from service.studies import design
from service.studies.shown import shown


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


class StudyLocked(errors.Conflict):
    def __init__(self, name: str):
        super().__init__(f"study {name!r} is locked (its first participant has started): its "
                         "definition cannot change; a change is a new study, under a new name")


class TokenRefused(errors.Forbidden):
    def __init__(self, study: str):
        super().__init__(f"the participant token is not one study {study!r} issued")


def folded(name: str) -> str:
    """A study's name as people read it: `pilot`, `Pilot` and `pilot.` are one study to a
    participant typing or being sent its address, so no two studies may share this."""
    return name.lower().rstrip("._-")


def definition(study: Study) -> StudyCreate:
    return StudyCreate.model_validate(study.definition, strict=False)


def create_study(session: Session, cache: AgentCache, name: str,
                 body: StudyCreate) -> tuple[Study, bool]:
    """The study made from `body` (True), or its unlocked namesake changed to it, one version
    on (False); 409 when it exists as it is, is locked, or a near namesake exists."""
    d, _ = cache.get(body.agent, None, None)
    if not d.discrete:
        raise errors.InvalidInput("agent", f"agent {body.agent!r} has image observations; a "
                                  "study shows states of an agent with discrete states")
    parse_states(d, list(body.states), batch=True)  # each state must exist
    wanted = body.model_dump(mode="json")
    same = session.scalar(select(Study).where(Study.name == name))
    if same is not None:
        if same.locked_at is not None:
            raise StudyLocked(name)
        wanted["seed"] = body.seed if body.seed is not None else same.seed  # none: kept
        if same.definition == wanted:
            raise StudyExists(name)
        same.definition, same.agent, same.seed = wanted, body.agent, wanted["seed"]
        same.version += 1
        session.commit()
        return same, False
    # Studies are few (a name a research question): comparing every name costs nothing. Two
    # creates of near-duplicate names at the same moment can both pass; of the same name, the
    # unique constraint below still refuses one.
    for existing in session.scalars(select(Study.name)):
        if folded(existing) == folded(name):
            raise StudyExists(name, existing)
    wanted["seed"] = body.seed if body.seed is not None else secrets.randbelow(2**31)
    study = Study(name=name, agent=body.agent, definition=wanted, seed=wanted["seed"],
                  version=1)
    session.add(study)
    try:
        session.commit()
    except IntegrityError as e:  # a concurrent create of the same name
        session.rollback()
        raise StudyExists(name) from e
    return study, True


def get_study(session: Session, name: str) -> Study:
    study = session.scalar(select(Study).where(Study.name == name))
    if study is None:
        raise UnknownStudy(name)
    return study


def study_public(study: Study) -> StudyPublic:
    d = definition(study)
    return StudyPublic(name=study.name, agent=study.agent, states=list(d.states),
                       design=d.design, styles=[c.style for c in d.conditions],
                       conditions=d.conditions, items=d.items, questionnaire=d.questionnaire,
                       consent=d.consent, debrief=d.debrief, description=d.description,
                       version=study.version, locked=study.locked_at is not None,
                       created_at=study.created_at)


def lock(session: Session, study: Study) -> Study:
    """No change to the definition from now on (as when the first participant starts)."""
    session.execute(update(Study).where(Study.id == study.id, Study.locked_at.is_(None))
                    .values(locked_at=utcnow()))
    session.commit()
    session.refresh(study)
    return study


# --- participants ----------------------------------------------------------------------------

def _sha(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


def invite(session: Session, study: Study, code: str | None) -> tuple[str, str]:
    """A new participant of `study` (a code made up when none is given) and their token (only
    its SHA-256 is kept): 409 when the code was invited already."""
    code = code if code is not None else "p-" + secrets.token_hex(4)
    token = secrets.token_urlsafe(32)
    session.add(StudyParticipant(study_id=study.id, participant=code, token_sha256=_sha(token)))
    try:
        session.commit()
    except IntegrityError as e:
        session.rollback()
        raise errors.Conflict(f"participant {code!r} of study {study.name!r} was "
                              "invited already") from e
    return code, token


def by_token(session: Session, study: Study, token: str) -> StudyParticipant:
    """The participant that `token` names in `study` (403 for any other token)."""
    p = session.scalar(select(StudyParticipant).where(
        StudyParticipant.study_id == study.id, StudyParticipant.token_sha256 == _sha(token)))
    if p is None:
        raise TokenRefused(study.name)
    return p


def by_code(session: Session, study: Study, code: str) -> StudyParticipant:
    """The participant the owner names (local mode, or with the owner's key): made on first
    use, with a token nobody is given."""
    for _ in range(2):
        p = session.scalar(select(StudyParticipant).where(
            StudyParticipant.study_id == study.id, StudyParticipant.participant == code))
        if p is not None:
            return p
        session.add(StudyParticipant(study_id=study.id, participant=code,
                                     token_sha256=_sha(secrets.token_urlsafe(32))))
        try:
            session.commit()
        except IntegrityError:  # made meanwhile by another request
            session.rollback()
    raise errors.Conflict(f"participant {code!r} was made several times at once; ask again")


def start(session: Session, study: Study, p: StudyParticipant) -> StudyParticipant:
    """Give `p` the lowest free slot and the conditions it assigns; the study locks."""
    if p.sequence is not None:
        return p
    d = definition(study)
    names = [c.name for c in d.conditions]
    for _ in range(20):
        taken = set(session.scalars(select(StudyParticipant.slot).where(
            StudyParticipant.study_id == study.id, StudyParticipant.slot.is_not(None))))
        slot = next(i for i in range(len(taken) + 1) if i not in taken)
        now = utcnow()
        done = session.execute(update(StudyParticipant).where(
            StudyParticipant.id == p.id, StudyParticipant.sequence.is_(None)).values(
            slot=slot, sequence=design.sequence(d.design, names, study.seed, slot),
            started_at=now))
        session.execute(update(Study).where(Study.id == study.id, Study.locked_at.is_(None))
                        .values(locked_at=now))
        try:
            session.commit()
        except IntegrityError:  # the slot was taken meanwhile by another participant
            session.rollback()
            continue
        session.refresh(p)
        if getattr(done, "rowcount", 1) == 1 or p.sequence is not None:
            return p
    raise errors.Conflict("many participants started at once; ask again")


def consent(session: Session, study: Study, p: StudyParticipant) -> None:
    start(session, study, p)


# --- trials and responses --------------------------------------------------------------------

@dataclass
class Progress:
    trials: list[Rating]
    answered: set[int]
    questionnaire_done: bool


def progress(session: Session, study: Study, code: str) -> Progress:
    trials = list(session.scalars(select(Rating).where(
        Rating.study_id == study.id, Rating.participant == code).order_by(Rating.number)))
    numbers = set(session.scalars(select(StudyResponse.number).where(
        StudyResponse.study_id == study.id, StudyResponse.participant == code).distinct()))
    return Progress(trials, numbers - {0}, 0 in numbers)


def total_trials(d: StudyCreate) -> int:
    """Trials per participant: within subjects, every condition's block of the states."""
    return len(d.states) * (len(d.conditions) if d.design == "within" else 1)


def _condition_of(d: StudyCreate, p: StudyParticipant, number: int) -> tuple[Any, str]:
    """The state and condition of trial `number` (1, 2, ...) of participant `p`."""
    n, j = len(d.states), number - 1
    names = [c.name for c in d.conditions]
    if d.design == "within":
        return d.states[j % n], (p.sequence or names)[j // n]
    if d.design == "between":
        return d.states[j], (p.sequence or names)[0]
    if d.design == "random":
        return d.states[j], secrets.choice(names)
    return d.states[j], names[j % len(names)]


def _label(cache: AgentCache, agent: str, state: str) -> str | None:
    """The label of a state stored as text (an id or a label)."""
    labels = cache.get(agent, None, None)[0].labels
    if not labels or state in labels:
        return state if labels else None
    return labels[int(state)] if state.isdigit() and int(state) < len(labels) else None


def _trial_public(study: Study, d: StudyCreate, row: Rating, label: str | None,
                  total: int) -> TrialPublic:
    return TrialPublic(trial=row.id, study=study.name, number=row.number or 0, total=total,
                       agent=study.agent, state_label=label, chosen_action=row.chosen_action,
                       explanation=row.explanation, counterfactuals=row.counterfactuals or [],
                       items=d.items)


def current_trial(session: Session, cache: AgentCache, study: Study,
                  p: StudyParticipant) -> TrialPublic | None:
    """The participant's unanswered trial, else the next one; None when all are answered.

    Asked twice at once (a double click, a retried request), it makes one trial: a trial's
    number in its participant's sequence is unique, so the later insert fails, and that
    request answers with the trial the other one made.
    """
    d = definition(study)
    total = total_trials(d)
    for _ in range(2):
        pr = progress(session, study, p.participant)
        pending = next((t for t in pr.trials if t.number not in pr.answered), None)
        if pending is not None:  # shown again after a reload: the same trial, asked again
            return _trial_public(study, d, pending, _label(cache, study.agent, pending.state),
                                 total)
        number = len(pr.trials) + 1
        if number > total:
            return None
        state, name = _condition_of(d, p, number)
        c = next(c for c in d.conditions if c.name == name)
        s = shown(cache, study.agent, state, c.style, c.counterfactuals, c.method)
        row = Rating(study_id=study.id, participant=p.participant, source="study",
                     agent=study.agent, version=s.version, state=str(state),
                     chosen_action=s.chosen_action, style=c.style, method=s.method,
                     explanation=s.explanation, counterfactuals=s.counterfactuals,
                     condition=c.name, number=number)
        session.add(row)
        try:
            session.commit()
        except IntegrityError:  # made meanwhile by the same participant's other request
            session.rollback()
            continue
        return _trial_public(study, d, row, s.state_label, total)
    raise errors.Conflict("this participant's next trial was asked for several times at "
                          "once; ask again")


def state_of(session: Session, cache: AgentCache, study: Study,
             p: StudyParticipant) -> SessionPublic:
    """Where `p` stands, and what to show them there."""
    d = definition(study)
    if p.sequence is None and d.consent:
        return SessionPublic(study=study.name, stage="consent", consent=d.consent, debrief="",
                             trial=None, questionnaire=[], done=0, total=total_trials(d))
    p = start(session, study, p)
    total = total_trials(d)
    trial = current_trial(session, cache, study, p)
    pr = progress(session, study, p.participant)
    done = len(pr.answered)
    if trial is not None:
        return SessionPublic(study=study.name, stage="trial", consent=d.consent, debrief="",
                             trial=trial, questionnaire=[], done=done, total=total)
    if d.questionnaire and not pr.questionnaire_done:
        return SessionPublic(study=study.name, stage="questionnaire", consent=d.consent,
                             debrief="", trial=None, questionnaire=d.questionnaire, done=done,
                             total=total)
    if p.finished_at is None:
        session.execute(update(StudyParticipant).where(StudyParticipant.id == p.id)
                        .values(finished_at=utcnow()))
        session.commit()
    return SessionPublic(study=study.name, stage="debrief", consent=d.consent,
                         debrief=d.debrief, trial=None, questionnaire=[], done=done,
                         total=total)


def _scored(items: list[Item], answers: dict[str, int | str]) -> list[tuple[Item, str, float]]:
    """Each item's response and score: every item answered, no other (422 naming it)."""
    ids = {i.id for i in items}
    for k in answers:
        if k not in ids:
            raise errors.InvalidInput(("responses", k), f"no item {k!r} is asked here; the "
                                      f"items are {sorted(ids)}")
    out = []
    for i in items:
        if i.id not in answers:
            raise errors.InvalidInput(("responses", i.id), f"item {i.id!r} needs a response")
        try:
            out.append((i, str(answers[i.id]), i.scored(answers[i.id])))
        except ValueError as e:
            raise errors.InvalidInput(("responses", i.id), str(e)) from None
    return out


def _record(session: Session, study: Study, code: str, number: int, trial_id: int | None,
            scored: list[tuple[Item, str, float]], what: str) -> None:
    now = utcnow()
    session.add_all([StudyResponse(study_id=study.id, participant=code, number=number,
                                   trial_id=trial_id, item=i.id, response=response,
                                   score=score, created_at=now, updated_at=now)
                     for i, response, score in scored])
    try:
        session.commit()
    except IntegrityError as e:  # the same answers sent twice (a double click, a retry)
        session.rollback()
        raise errors.Conflict(f"{what} of study {study.name!r} is answered already; a "
                              "participant answers each once") from e


def respond_trial(session: Session, study: Study, trial: int, p: StudyParticipant,
                  answers: dict[str, int | str]) -> None:
    """The participant's answers to a trial shown to them, given once (409 after)."""
    row = session.scalar(select(Rating).where(Rating.id == trial, Rating.study_id == study.id))
    if row is None or row.participant != p.participant or row.number is None:
        raise errors.NotFound(f"study {study.name!r} has no trial {trial} shown to this "
                              "participant")
    _record(session, study, p.participant, row.number, row.id,
            _scored(definition(study).items, answers), f"trial {trial}")


def rate_trial(session: Session, study: Study, trial: int, p: StudyParticipant,
               rating: int) -> None:
    """A 1-5 rating of a trial: the answer to a study whose one item is that rating."""
    items = definition(study).items
    if len(items) != 1 or items[0].kind != "likert":
        raise errors.InvalidInput("rating", f"study {study.name!r} asks {len(items)} items per "
                                  "trial: answer them with POST .../trials/{trial}/responses")
    respond_trial(session, study, trial, p, {items[0].id: rating})


def respond_questionnaire(session: Session, cache: AgentCache, study: Study,
                          p: StudyParticipant, answers: dict[str, int | str]) -> None:
    d = definition(study)
    if not d.questionnaire:
        raise errors.NotFound(f"study {study.name!r} has no questionnaire")
    if p.sequence is None or current_trial(session, cache, study, p) is not None:
        raise errors.Conflict("the questionnaire comes after the last trial")
    _record(session, study, p.participant, 0, None, _scored(d.questionnaire, answers),
            "the questionnaire")


def withdraw(session: Session, study: Study, code: str) -> ParticipantWithdrawn:
    """Delete everything `code` gave or was shown in `study`, and the participant; their slot
    goes to the next participant who starts."""
    where = (StudyResponse.study_id == study.id, StudyResponse.participant == code)
    responses = session.scalar(select(func.count()).select_from(StudyResponse).where(*where))
    trials = session.scalar(select(func.count()).select_from(Rating).where(
        Rating.study_id == study.id, Rating.participant == code))
    known = session.scalar(select(StudyParticipant.id).where(
        StudyParticipant.study_id == study.id, StudyParticipant.participant == code))
    if known is None and not trials:
        raise errors.NotFound(f"study {study.name!r} has no participant {code!r}")
    session.execute(delete(StudyResponse).where(*where))
    session.execute(delete(Rating).where(Rating.study_id == study.id, Rating.participant == code))
    session.execute(delete(StudyParticipant).where(StudyParticipant.study_id == study.id,
                                                   StudyParticipant.participant == code))
    session.commit()
    return ParticipantWithdrawn(study=study.name, participant=code, responses=responses or 0,
                                trials=trials or 0)
