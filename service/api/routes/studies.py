from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Response, status
from sqlalchemy.orm import Session

from service import ratings
from service.api.deps import CacheDep, DbDep, KeyFirstRoute, ReadAuth, StudyPath, WriteAuth
from service.schemas import (
    MAX_INT,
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
                   responses=error_responses(401, 404, 408, 409, 413, 503))


@router.put("", status_code=status.HTTP_201_CREATED, dependencies=[WriteAuth])
async def create_study(study: StudyPath, body: StudyCreate, db: DbDep,
                       cache: CacheDep) -> StudyPublic:
    """Create a usefulness study: an agent's states, shown in styles chosen by its design."""
    def work(s: Session) -> StudyPublic:
        return ratings.study_public(ratings.create_study(s, cache, study, body))
    return await db.run(work)


@router.get("", dependencies=[ReadAuth])
async def get_study(study: StudyPath, db: DbDep) -> StudyPublic:
    """Get a study's agent, states and design."""
    def work(s: Session) -> StudyPublic:
        return ratings.study_public(ratings.get_study(s, study))
    return await db.run(work)


@router.post("/trials", dependencies=[ReadAuth], response_model=TrialPublic,
             responses={204: {"description": "The participant has rated every state."}})
async def next_trial(study: StudyPath, body: TrialCreate, db: DbDep, cache: CacheDep) -> Response:
    """The next explanation for a participant to rate; it never says which style it is in."""
    def work(s: Session) -> TrialPublic | None:
        return ratings.next_trial(s, cache, ratings.get_study(s, study), body.participant)
    trial = await db.run(work)
    if trial is None:
        return Response(status_code=status.HTTP_204_NO_CONTENT)
    return Response(trial.model_dump_json(), media_type="application/json")


@router.post("/trials/{trial}/rating", status_code=status.HTTP_204_NO_CONTENT,
             dependencies=[ReadAuth])
async def rate_trial(study: StudyPath, trial: TrialId, body: TrialRating, db: DbDep) -> None:
    """A participant's rating of an explanation shown to them: 1 (not useful) to 5."""
    def work(s: Session) -> None:
        ratings.rate_trial(s, ratings.get_study(s, study), trial, body.participant,
                           body.rating)
    await db.run(work)


@router.get("/ratings", dependencies=[WriteAuth], response_model=RatingsPublic,
            responses={200: {"content": {"text/csv": {}}}})
async def export_study_ratings(study: StudyPath, db: DbDep, format: Format = "json") -> Response:
    """Export a study's ratings (JSON or CSV): participant, style, agent, state, rating, time."""
    def work(s: Session) -> Response:
        st = ratings.get_study(s, study)
        rows = [ratings.rating_public(r, st.name) for r in ratings.ratings_of(s, st)]
        if format == "csv":
            return Response(ratings.to_csv(rows), media_type="text/csv", headers={
                "Content-Disposition": f'attachment; filename="{st.name}-ratings.csv"'})
        return Response(RatingsPublic(data=rows, count=len(rows)).model_dump_json(),
                        media_type="application/json")
    return await db.run(work)


@router.get("/summary", dependencies=[WriteAuth])
async def study_summary(study: StudyPath, db: DbDep) -> StudySummary:
    """For the study's owner: the mean rating per style, its 95% interval, and the count."""
    def work(s: Session) -> StudySummary:
        return ratings.summary(s, ratings.get_study(s, study))
    return await db.run(work)
