from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, status

from service import registry
from service.api.deps import ReadAuth, SessionDep, WriteAuth
from service.schemas import NAME_PATTERN, AliasesPublic, AliasPublic, AliasSet, error_responses

AliasName = Annotated[str, Path(pattern=NAME_PATTERN, description="URL-safe alias name.")]

router = APIRouter(prefix="/v1/agents/{name}/aliases", tags=["aliases"],
                   responses=error_responses(401, 404, 408, 413, 503))


@router.get("", dependencies=[ReadAuth])
def list_aliases(name: str, session: SessionDep) -> AliasesPublic:
    """List an agent's aliases, `latest` included."""
    agent = registry.get_agent(session, name)
    aliases = registry.aliases_of(session, agent.id)
    return AliasesPublic(data=[AliasPublic(agent=name, alias=a, version=v)
                               for a, v in aliases.items()], count=len(aliases))


@router.put("/{alias}", dependencies=[WriteAuth])
def set_alias(name: str, alias: AliasName, body: AliasSet,
              session: SessionDep) -> AliasPublic:
    """Point an alias (e.g. `production`) at a version."""
    registry.set_alias(session, name, alias, body.version)
    return AliasPublic(agent=name, alias=alias, version=body.version)


@router.get("/{alias}", dependencies=[ReadAuth])
def resolve_alias(name: str, alias: str, session: SessionDep) -> AliasPublic:
    """Resolve an alias to its version number."""
    agent = registry.get_agent(session, name)
    return AliasPublic(agent=name, alias=alias, version=registry.resolve(session, agent, alias))


@router.delete("/{alias}", status_code=status.HTTP_204_NO_CONTENT, dependencies=[WriteAuth])
def delete_alias(name: str, alias: str, session: SessionDep) -> None:
    """Remove an alias (the version stays)."""
    registry.delete_alias(session, name, alias)
