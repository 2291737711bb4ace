from __future__ import annotations

from fastapi import APIRouter, Query, status

from service import registry
from service.api.deps import ReadAuth, SessionDep, WriteAuth
from service.schemas import MAX_INT, AgentCreate, AgentPublic, AgentsPublic, error_responses

router = APIRouter(prefix="/v1/agents", tags=["agents"],
                   responses=error_responses(401, 404, 408, 409, 413, 503))


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[WriteAuth])
def create_agent(body: AgentCreate, session: SessionDep) -> AgentPublic:
    """Register an agent: its name, the task's words for explanations, and its parameters."""
    agent = registry.create_agent(session, body)
    return registry.agent_public(session, agent)


@router.get("", dependencies=[ReadAuth])
def list_agents(session: SessionDep, skip: int = Query(0, ge=0, le=MAX_INT),
                limit: int = Query(100, ge=1, le=1000)) -> AgentsPublic:
    """List agents by name, a page at a time."""
    agents, count = registry.list_agents(session, skip, limit)
    return AgentsPublic(data=[registry.agent_public(session, a) for a in agents], count=count)


@router.get("/{name}", dependencies=[ReadAuth])
def get_agent(name: str, session: SessionDep) -> AgentPublic:
    """Get one agent, with its version count and aliases."""
    return registry.agent_public(session, registry.get_agent(session, name))


@router.delete("/{name}", status_code=status.HTTP_204_NO_CONTENT, dependencies=[WriteAuth])
def delete_agent(name: str, session: SessionDep) -> None:
    """Delete an agent with all its versions, aliases and episodes."""
    registry.delete_agent(session, name)
