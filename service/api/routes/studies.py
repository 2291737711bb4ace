from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request, Response, status
from sqlalchemy.orm import Session

from service import ratings
from service.api.deps import (
    CacheDep,
    DbDep,
    KeyFirstRoute,
    KeyOrTokenAuth,
    ManageHandlerAuth,
    ReadAnyAuth,
    StudyPath,
    allow,
)
from service.models import Study
from service.schemas import (
    MAX_INT,
    ParticipantCreate,
    ParticipantPublic,
    RatingsPublic,
    StudyCreate,
    StudyPublic,
    StudySummary,
    TrialCreate,
    TrialPublic,
    TrialRating,
    error_responses,
)

TrialId = Annotated[int, Path(ge=1, le=MAX_INT, description="The trial's id, as /trials gave it.")]
Format = Annotated[Literal["json", "csv"], Query(description="`csv` for a spreadsheet.")]

router = APIRouter(prefix="/v1/studies/{study}", tags=["studies"], route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 404, 408, 409, 413, 503))


def owned(request: Request, s: Session, name: str) -> Study:
    """The study, when the request's key may manage its agent (local mode: always)."""
    st = ratings.get_study(s, name)
    allow(request, "manage", st.agent, f"study {st.name!r}")
    return st


def participant(request: Request, s: Session, st: Study, name: str | None,
                token: str | None) -> str:
    """Who asks: the participant the token names, or the one named with the owner's key."""
    if request.app.state.settings.read_requires_key:  # every request brings a key then
        allow(request, "read", st.agent, f"study {st.name!r}")
    if token is not None:
        return ratings.participant_of(s, st, token)
    allow(request, "manage", st.agent, "naming a participant without their token")
    assert name is not None  # the schema's rule: one of the two
    return name


@router.put("", status_code=status.HTTP_201_CREATED, dependencies=[ManageHandlerAuth])
async def create_study(study: StudyPath, body: StudyCreate, db: DbDep,
                       cache: CacheDep, request: Request) -> StudyPublic:
    """Create a usefulness study: an agent's states, shown in styles chosen by its design."""
    allow(request, "manage", body.agent)

    def work(s: Session) -> StudyPublic:
        return ratings.study_public(ratings.create_study(s, cache, study, body))
    return await db.run(work)


@router.get("", dependencies=[ReadAnyAuth])
async def get_study(study: StudyPath, db: DbDep) -> StudyPublic:
    """Get a study's agent, states and design."""
    def work(s: Session) -> StudyPublic:
        return ratings.study_public(ratings.get_study(s, study))
    return await db.run(work)


@router.post("/participants", status_code=status.HTTP_201_CREATED,
             dependencies=[ManageHandlerAuth])
async def invite_participant(study: StudyPath, body: ParticipantCreate, db: DbDep,
                             request: Request) -> ParticipantPublic:
    """Invite a participant: their token (shown once), which lets them rate their trials."""
    def work(s: Session) -> ParticipantPublic:
        st = owned(request, s, study)
        token = ratings.invite(s, st, body.participant)
        return ParticipantPublic(study=st.name, participant=body.participant, token=token,
                                 url=f"/study/{st.name}?token={token}")
    return await db.run(work)


@router.post("/trials", dependencies=[KeyOrTokenAuth], response_model=TrialPublic,
             responses={204: {"description": "The participant has rated every state."}})
async def next_trial(study: StudyPath, body: TrialCreate, db: DbDep, cache: CacheDep,
                     request: Request) -> Response:
    """The next explanation for a participant to rate; it never says which style it is in."""
    def work(s: Session) -> TrialPublic | None:
        st = ratings.get_study(s, study)
        who = participant(request, s, st, body.participant, body.token)
        return ratings.next_trial(s, cache, st, who)
    trial = await db.run(work)
    if trial is None:
        return Response(status_code=status.HTTP_204_NO_CONTENT)
    return Response(trial.model_dump_json(), media_type="application/json")


@router.post("/trials/{trial}/rating", status_code=status.HTTP_204_NO_CONTENT,
             dependencies=[KeyOrTokenAuth])
async def rate_trial(study: StudyPath, trial: TrialId, body: TrialRating, db: DbDep,
                     request: Request) -> None:
    """A participant's rating of an explanation shown to them, once: 1 (not useful) to 5."""
    def work(s: Session) -> None:
        st = ratings.get_study(s, study)
        who = participant(request, s, st, body.participant, body.token)
        ratings.rate_trial(s, st, trial, who, body.rating)
    await db.run(work)


@router.get("/ratings", dependencies=[ManageHandlerAuth], response_model=RatingsPublic,
            responses={200: {"content": {"text/csv": {}}}})
async def export_study_ratings(study: StudyPath, db: DbDep, request: Request,
                               format: Format = "json") -> Response:
    """Export a study's ratings (JSON or CSV): participant, style, agent, state, rating, time."""
    def work(s: Session) -> Response:
        st = owned(request, s, study)
        rows = [ratings.rating_public(r, st.name) for r in ratings.ratings_of(s, st)]
        if format == "csv":
            return Response(ratings.to_csv(rows), media_type="text/csv", headers={
                "Content-Disposition": f'attachment; filename="{st.name}-ratings.csv"'})
        return Response(RatingsPublic(data=rows, count=len(rows)).model_dump_json(),
                        media_type="application/json")
    return await db.run(work)


@router.get("/summary", dependencies=[ManageHandlerAuth])
async def study_summary(study: StudyPath, db: DbDep, request: Request) -> StudySummary:
    """For the study's owner: the mean rating per style, its 95% interval, and the count."""
    def work(s: Session) -> StudySummary:
        return ratings.summary(s, owned(request, s, study))
    return await db.run(work)
