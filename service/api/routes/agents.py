from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Query, Request, Response, status
from sqlalchemy.orm import Session

from service.api.bodies import OffLoopBodyRoute
from service.api.deps import (
    AgentPath,
    DbDep,
    ManageAuth,
    ManageHandlerAuth,
    ReadAnyAuth,
    ReadAuth,
    SettingsDep,
    allow,
    caller,
)
from service.registry import crud, samples
from service.schemas import (
    MAX_INT,
    AgentCreate,
    AgentPublic,
    AgentsPublic,
    AgentUpdate,
    error_responses,
)

router = APIRouter(prefix="/v1/agents", tags=["agents"], route_class=OffLoopBodyRoute,
                   responses=error_responses(401, 403, 404, 408, 409, 413, 503))


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[ManageHandlerAuth])
async def create_agent(body: AgentCreate, db: DbDep, settings: SettingsDep,
                       request: Request) -> AgentPublic:
    """Register an agent: its name, the task's words for explanations, and its parameters."""
    allow(request, "manage", body.name)
    limits = settings.sample_limits

    def work(s: Session) -> AgentPublic:
        return crud.agent_public(s, crud.create_agent(s, body, limits))
    return await db.run(work)


@router.get("", dependencies=[ReadAnyAuth])
async def list_agents(db: DbDep, settings: SettingsDep, request: Request,
                      skip: int = Query(0, ge=0, le=MAX_INT),
                      limit: int = Query(100, ge=1, le=1000)) -> AgentsPublic:
    """List agents by name, a page at a time (where reads need a key, those it may read)."""
    key = caller(request)
    only = key.agents if settings.read_requires_key and key is not None else None

    def work(s: Session) -> AgentsPublic:
        agents, count = crud.list_agents(s, skip, limit, only)
        return AgentsPublic(data=crud.agents_public(s, agents), count=count)
    return await db.run(work)


@router.get("/{name}", dependencies=[ReadAuth])
async def get_agent(name: AgentPath, db: DbDep) -> AgentPublic:
    """Get one agent, with its version count and aliases."""
    def work(s: Session) -> AgentPublic:
        return crud.agent_public(s, crud.get_agent(s, name))
    return await db.run(work)


@router.patch("/{name}", dependencies=[ManageAuth])
async def update_agent(name: AgentPath, body: AgentUpdate, db: DbDep) -> AgentPublic:
    """Change an agent's words and parameters (only the fields sent); answers follow at once."""
    def work(s: Session) -> AgentPublic:
        return crud.agent_public(s, crud.update_agent(s, name, body))
    return await db.run(work)


@router.delete("/{name}", status_code=status.HTTP_204_NO_CONTENT, dependencies=[ManageAuth])
async def delete_agent(name: AgentPath, db: DbDep) -> None:
    """Delete an agent with all its versions, aliases and episodes."""
    await db.run(crud.delete_agent, name)


@router.get("/{name}/samples/{sample}", dependencies=[ReadAuth], response_class=Response,
            responses={200: {"content": {"image/png": {}},
                             "description": "The sample observation, as registered."}})
async def get_sample(name: AgentPath, sample: Annotated[str, Path(max_length=64)],
                     db: DbDep) -> Response:
    """One of an image agent's sample observations: a PNG to look at or send to /explain."""
    def work(s: Session) -> bytes:
        return samples.png_of(s, crud.get_agent(s, name), sample)
    return Response(await db.run(work), media_type="image/png")
