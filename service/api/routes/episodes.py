from __future__ import annotations

from fastapi import APIRouter, Query, Request
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from service import registry
from service.api.deps import ReadAuth, SessionDep, WriteAuth
from service.observability import EPISODES, child
from service.schemas import (
    MAX_INT,
    EpisodeIn,
    EpisodePublic,
    EpisodeResult,
    EpisodesBody,
    EpisodesIn,
    EpisodesPublic,
    EpisodesResult,
    error_responses,
)

router = APIRouter(prefix="/v1/agents/{name}/episodes", tags=["episodes"],
                   responses=error_responses(401, 404, 408, 409, 413, 503))


@router.post("", dependencies=[WriteAuth])
async def report_episodes(name: str, body: EpisodesBody, request: Request) -> EpisodesResult:
    """Report one or many finished episodes; they update memory counts (idempotent by id)."""
    episodes = body.episodes if isinstance(body, EpisodesIn) else [body]
    # The session's whole life in one trip to the thread pool: with the session dependency
    # (SessionDep) the work and the closing would take a trip each, and a trip costs about as
    # much as recording one episode.
    results = await run_in_threadpool(_record, request.app.state.sessions, name, episodes)
    recorded = sum(r["status"] == "recorded" for r in results)
    if recorded:
        child(EPISODES, "recorded").inc(recorded)
    if len(results) - recorded:
        child(EPISODES, "already recorded").inc(len(results) - recorded)
    return EpisodesResult(data=results, recorded=recorded,
                          already_recorded=len(results) - recorded)


def _record(sessions: sessionmaker[Session], name: str,
            episodes: list[EpisodeIn]) -> list[EpisodeResult]:
    with sessions() as session:
        return registry.record_episodes(session, name, episodes)


@router.get("", dependencies=[ReadAuth])
def list_episodes(name: str, session: SessionDep, skip: int = Query(0, ge=0, le=MAX_INT),
                  limit: int = Query(100, ge=1, le=1000)) -> EpisodesPublic:
    """List the episodes reported for an agent, oldest first."""
    agent = registry.get_agent(session, name)
    rows, count = registry.list_episodes(session, agent, skip, limit)
    return EpisodesPublic(data=[EpisodePublic(episode_id=e.episode_id, version=v,
                                              success=e.success, n_steps=e.n_steps,
                                              created_at=e.created_at) for e, v in rows],
                          count=count)
