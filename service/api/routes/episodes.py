from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Query
from sqlalchemy.orm import Session

from service.api.bodies import OffLoopBodyRoute
from service.api.deps import AgentPath, DbDep, ReadAuth, RobotAuth
from service.registry import crud, episodes
from service.runtime.observability import EPISODES, child
from service.schemas import (
    MAX_INT,
    EpisodeDetail,
    EpisodePublic,
    EpisodesBody,
    EpisodesIn,
    EpisodesPublic,
    EpisodesResult,
    StepPublic,
    error_responses,
)

router = APIRouter(prefix="/v1/agents/{name}/episodes", tags=["episodes"],
                   route_class=OffLoopBodyRoute,
                   responses=error_responses(401, 403, 404, 408, 409, 413, 503))


@router.post("", dependencies=[RobotAuth])
async def report_episodes(name: AgentPath, body: EpisodesBody, db: DbDep) -> EpisodesResult:
    """Report one or many finished episodes; they update memory counts (idempotent by id).
    A key with the robot role on the agent."""
    reported = body.episodes if isinstance(body, EpisodesIn) else [body]
    results = await db.run(episodes.record_episodes, name, reported)
    recorded = sum(r["status"] == "recorded" for r in results)
    if recorded:
        child(EPISODES, "recorded").inc(recorded)
    if len(results) - recorded:
        child(EPISODES, "already recorded").inc(len(results) - recorded)
    return EpisodesResult(data=results, recorded=recorded,
                          already_recorded=len(results) - recorded)


@router.get("", dependencies=[ReadAuth])
async def list_episodes(name: AgentPath, db: DbDep, skip: int = Query(0, ge=0, le=MAX_INT),
                        limit: int = Query(100, ge=1, le=1000)) -> EpisodesPublic:
    """List the episodes reported for an agent, oldest first."""
    def work(s: Session) -> tuple[list[tuple[Any, int]], int]:
        return episodes.list_episodes(s, crud.get_agent(s, name), skip, limit)
    rows, count = await db.run(work)
    return EpisodesPublic(data=[EpisodePublic(episode_id=e.episode_id, version=v,
                                              success=e.success, n_steps=e.n_steps,
                                              created_at=e.created_at) for e, v in rows],
                          count=count)


@router.get("/{episode_id}", dependencies=[ReadAuth])
async def get_episode(name: AgentPath, episode_id: str, db: DbDep) -> EpisodeDetail:
    """Get one reported episode with its steps (states with their labels, action ids)."""
    def work(s: Session) -> EpisodeDetail:
        agent = crud.get_agent(s, name)
        ep, number = episodes.get_episode(s, agent, episode_id)
        ids = [a["id"] for a in agent.actions]
        labels = agent.observation.get("labels")
        return EpisodeDetail(
            episode_id=ep.episode_id, version=number, success=ep.success, n_steps=ep.n_steps,
            created_at=ep.created_at,
            steps=[StepPublic(state=st, state_label=labels[st] if labels else None,
                              action=ids[a]) for st, a in ep.pairs])
    return await db.run(work)
