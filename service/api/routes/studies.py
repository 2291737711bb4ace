"""A study's endpoints: the researcher's (a key with the manage role on its agent: create,
lock, invite, withdraw, export, summary) and the participant's (their token in the body:
session, consent, trials, responses, questionnaire; nothing else of the study)."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request, Response, status
from fastapi.responses import JSONResponse
from sqlalchemy.orm import Session

from service import errors, ratings
from service.api.deps import (
    CacheDep,
    DbDep,
    KeyFirstRoute,
    KeyOrTokenAuth,
    ManageHandlerAuth,
    StudyPath,
    allow,
)
from service.models import Study, StudyParticipant
from service.schemas import MAX_INT, RatingsPublic, error_responses
from service.schemas.studies import (
    Codebook,
    Consent,
    ExportPublic,
    ParticipantCreate,
    ParticipantPublic,
    ParticipantWithdrawn,
    Responses,
    SessionAsk,
    SessionPublic,
    StudyCreate,
    StudyPublic,
    StudySummary,
    TrialCreate,
    TrialPublic,
    TrialRating,
    _ParticipantRef,
)
from service.studies import analysis, export, flow

TrialId = Annotated[int, Path(ge=1, le=MAX_INT, description="The trial's id, as /trials gave it.")]
Code = Annotated[str, Path(max_length=128, description="The participant's code.")]
Format = Annotated[Literal["json", "csv"], Query(description="`csv` for a spreadsheet.")]

router = APIRouter(prefix="/v1/studies/{study}", tags=["studies"], route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 404, 408, 409, 413, 503))


def owned(request: Request, s: Session, name: str) -> Study:
    """The study, when the request's key may manage its agent (local mode: always)."""
    st = flow.get_study(s, name)
    allow(request, "manage", st.agent, f"study {st.name!r}")
    return st


def participant(request: Request, s: Session, name: str,
                body: _ParticipantRef) -> tuple[Study, StudyParticipant]:
    """The study, and who asks: the participant the token names, or the one named with the
    owner's key."""
    st = flow.get_study(s, name)
    if request.app.state.settings.read_requires_key:  # every request brings a key then
        allow(request, "read", st.agent, f"study {st.name!r}")
    if body.token is not None:
        return st, flow.by_token(s, st, body.token)
    allow(request, "manage", st.agent, "naming a participant without their token")
    assert body.participant is not None  # the schema's rule: one of the two
    return st, flow.by_code(s, st, body.participant)


@router.put("", status_code=status.HTTP_201_CREATED, dependencies=[ManageHandlerAuth],
            response_model=StudyPublic, responses={200: {
                "model": StudyPublic,
                "description": "An unlocked study changed to this definition: one version on."}})
async def create_study(study: StudyPath, body: StudyCreate, db: DbDep,
                       cache: CacheDep, request: Request) -> Response:
    """Create a study from its definition (design, conditions, items, questionnaire, consent
    and debrief), or change one no participant has started yet (409 once locked)."""
    allow(request, "manage", body.agent)

    def work(s: Session) -> Response:
        st, created = flow.create_study(s, cache, study, body)
        return JSONResponse(flow.study_public(st).model_dump(mode="json"),
                            status_code=201 if created else 200)
    return await db.run(work)


@router.get("", dependencies=[ManageHandlerAuth])
async def get_study(study: StudyPath, db: DbDep, request: Request) -> StudyPublic:
    """Get a study's definition, version and lock (its conditions: not for participants)."""
    def work(s: Session) -> StudyPublic:
        return flow.study_public(owned(request, s, study))
    return await db.run(work)


@router.post("/lock", dependencies=[ManageHandlerAuth])
async def lock_study(study: StudyPath, db: DbDep, request: Request) -> StudyPublic:
    """Lock a study's definition now (its first participant's start does it too)."""
    def work(s: Session) -> StudyPublic:
        return flow.study_public(flow.lock(s, owned(request, s, study)))
    return await db.run(work)


@router.post("/participants", status_code=status.HTTP_201_CREATED,
             dependencies=[ManageHandlerAuth])
async def invite_participant(study: StudyPath, body: ParticipantCreate, db: DbDep,
                             request: Request) -> ParticipantPublic:
    """Invite a participant (a pseudonymous code, made up if none is given): their token,
    shown once, and the link that opens the study for them."""
    def work(s: Session) -> ParticipantPublic:
        st = owned(request, s, study)
        code, token = flow.invite(s, st, body.participant)
        return ParticipantPublic(study=st.name, participant=code, token=token,
                                 url=f"/study/{st.name}?token={token}")
    return await db.run(work)


@router.delete("/participants/{participant}", dependencies=[ManageHandlerAuth])
async def withdraw_participant(study: StudyPath, participant: Code, db: DbDep,
                               request: Request) -> ParticipantWithdrawn:
    """Withdraw a participant: every response and trial of theirs is deleted, and them."""
    def work(s: Session) -> ParticipantWithdrawn:
        return flow.withdraw(s, owned(request, s, study), participant)
    return await db.run(work)


@router.post("/session", dependencies=[KeyOrTokenAuth])
async def participant_session(study: StudyPath, body: SessionAsk, db: DbDep, cache: CacheDep,
                              request: Request) -> SessionPublic:
    """Where the participant stands (consent, trial, questionnaire, debrief) and what to
    show there: a reload resumes from it."""
    def work(s: Session) -> SessionPublic:
        st, p = participant(request, s, study, body)
        return flow.state_of(s, cache, st, p)
    return await db.run(work)


@router.post("/consent", dependencies=[KeyOrTokenAuth])
async def give_consent(study: StudyPath, body: Consent, db: DbDep, cache: CacheDep,
                       request: Request) -> SessionPublic:
    """The participant agrees to the consent text: they are assigned their conditions."""
    def work(s: Session) -> SessionPublic:
        st, p = participant(request, s, study, body)
        flow.consent(s, st, p)
        return flow.state_of(s, cache, st, p)
    return await db.run(work)


@router.post("/trials", dependencies=[KeyOrTokenAuth], response_model=TrialPublic,
             responses={204: {"description": "The participant has answered every trial."}})
async def next_trial(study: StudyPath, body: TrialCreate, db: DbDep, cache: CacheDep,
                     request: Request) -> Response:
    """The participant's next trial; it never says which style or condition it is in."""
    def work(s: Session) -> TrialPublic | None:
        st, p = participant(request, s, study, body)
        if p.sequence is None and flow.definition(st).consent:
            raise errors.Conflict("the participant has not consented yet: POST "
                                       f"/v1/studies/{st.name}/consent first")
        return flow.current_trial(s, cache, st, flow.start(s, st, p))
    trial = await db.run(work)
    if trial is None:
        return Response(status_code=status.HTTP_204_NO_CONTENT)
    return Response(trial.model_dump_json(), media_type="application/json")


@router.post("/trials/{trial}/responses", status_code=status.HTTP_204_NO_CONTENT,
             dependencies=[KeyOrTokenAuth])
async def answer_trial(study: StudyPath, trial: TrialId, body: Responses, db: DbDep,
                       request: Request) -> None:
    """The participant's answers to every per-trial item of a trial shown to them, once."""
    def work(s: Session) -> None:
        st, p = participant(request, s, study, body)
        flow.respond_trial(s, st, trial, p, body.responses)
    await db.run(work)


@router.post("/trials/{trial}/rating", status_code=status.HTTP_204_NO_CONTENT,
             dependencies=[KeyOrTokenAuth])
async def rate_trial(study: StudyPath, trial: TrialId, body: TrialRating, db: DbDep,
                     request: Request) -> None:
    """A 1-5 usefulness rating of a trial, once: for a study whose one item is that."""
    def work(s: Session) -> None:
        st, p = participant(request, s, study, body)
        flow.rate_trial(s, st, trial, p, body.rating)
    await db.run(work)


@router.post("/questionnaire", status_code=status.HTTP_204_NO_CONTENT,
             dependencies=[KeyOrTokenAuth])
async def answer_questionnaire(study: StudyPath, body: Responses, db: DbDep, cache: CacheDep,
                               request: Request) -> None:
    """The participant's answers to the post-session questionnaire, once, after the trials."""
    def work(s: Session) -> None:
        st, p = participant(request, s, study, body)
        flow.respond_questionnaire(s, cache, st, p, body.responses)
    await db.run(work)


@router.get("/export", dependencies=[ManageHandlerAuth], response_model=ExportPublic,
            responses={200: {"content": {"text/csv": {}}}})
async def export_study(study: StudyPath, db: DbDep, request: Request,
                       format: Format = "json") -> Response:
    """The tidy export: one row per response (participant, condition, trial, state, what was
    shown, item, response, score, times), JSON or CSV; /codebook says what each holds."""
    def work(s: Session) -> Response:
        st = owned(request, s, study)
        rows = export.rows(s, st)
        if format == "csv":
            return Response(export.to_csv(rows), media_type="text/csv", headers={
                "Content-Disposition": f'attachment; filename="{st.name}-responses.csv"'})
        return Response(ExportPublic(data=rows, count=len(rows)).model_dump_json(),
                        media_type="application/json")
    return await db.run(work)


@router.get("/codebook", dependencies=[ManageHandlerAuth])
async def study_codebook(study: StudyPath, db: DbDep, request: Request) -> Codebook:
    """The export's codebook: each column, each condition, each item with its anchors."""
    def work(s: Session) -> Codebook:
        return export.codebook(owned(request, s, study))
    return await db.run(work)


@router.get("/ratings", dependencies=[ManageHandlerAuth], response_model=RatingsPublic,
            responses={200: {"content": {"text/csv": {}}}})
async def export_study_ratings(study: StudyPath, db: DbDep, request: Request,
                               format: Format = "json") -> Response:
    """The first per-trial item's responses as ratings of the trials (JSON or CSV)."""
    def work(s: Session) -> Response:
        st = owned(request, s, study)
        rows = export.ratings(s, st)
        if format == "csv":
            return Response(ratings.to_csv(rows), media_type="text/csv", headers={
                "Content-Disposition": f'attachment; filename="{st.name}-ratings.csv"'})
        return Response(RatingsPublic(data=rows, count=len(rows)).model_dump_json(),
                        media_type="application/json")
    return await db.run(work)


@router.get("/summary", dependencies=[ManageHandlerAuth])
async def study_summary(study: StudyPath, db: DbDep, request: Request) -> StudySummary:
    """Per item and condition: n, mean, median, 95% interval; the design's test, its effect
    size; who missed an attention check."""
    def work(s: Session) -> StudySummary:
        return analysis.summary(s, owned(request, s, study))
    return await db.run(work)
