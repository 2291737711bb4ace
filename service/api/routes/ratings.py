from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query, Request, Response, status
from sqlalchemy.orm import Session

from service import ratings
from service.api.deps import (
    CacheDep,
    DbDep,
    KeyFirstRoute,
    ManageHandlerAuth,
    ReadWriteAuth,
    allow,
)
from service.schemas import NAME_PATTERN, RatingCreate, RatingPublic, RatingsPublic, error_responses

AgentQuery = Annotated[str | None, Query(max_length=64, pattern=NAME_PATTERN,
                                         description="Only this agent's ratings.")]

router = APIRouter(prefix="/v1/ratings", tags=["ratings"], route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 408, 413, 503))


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[ReadWriteAuth],
             responses=error_responses(404))
async def add_rating(body: RatingCreate, db: DbDep, cache: CacheDep,
                     request: Request) -> RatingPublic:
    """Rate how useful an explanation read on an agent's page or live view was (1-5); the
    agent and version must exist (404), the state and action too (422). Where keys exist, a
    key with the read role on the agent."""
    allow(request, "read", body.agent, "a rating")

    def work(s: Session) -> RatingPublic:
        return ratings.rating_public(ratings.add_rating(s, cache, body), None)
    return await db.run(work)


@router.get("", dependencies=[ManageHandlerAuth], response_model=RatingsPublic,
            responses={200: {"content": {"text/csv": {}}}})
async def export_ratings(db: DbDep, request: Request, agent: AgentQuery = None,
                         format: Annotated[Literal["json", "csv"], Query()] = "json") -> Response:
    """Export the ratings given outside studies (JSON or CSV), optionally of one agent: a key
    with the manage role on that agent (without `agent`, on every agent)."""
    allow(request, "manage", agent)

    def work(s: Session) -> Response:
        rows = [ratings.rating_public(r, None) for r in ratings.ratings_of(s, agent)]
        if format == "csv":
            return Response(ratings.to_csv(rows), media_type="text/csv")
        return Response(RatingsPublic(data=rows, count=len(rows)).model_dump_json(),
                        media_type="application/json")
    return await db.run(work)
