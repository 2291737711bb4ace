from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, status
from sqlalchemy.orm import Session

from service.api.deps import AgentPath, DbDep, KeyFirstRoute, ManageAuth, ReadAuth
from service.registry import crud
from service.schemas import NAME_PATTERN, AliasesPublic, AliasPublic, AliasSet, error_responses

AliasName = Annotated[str, Path(pattern=NAME_PATTERN, description="URL-safe alias name.")]

router = APIRouter(prefix="/v1/agents/{name}/aliases", tags=["aliases"], route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 404, 408, 413, 503))


@router.get("", dependencies=[ReadAuth])
async def list_aliases(name: AgentPath, db: DbDep) -> AliasesPublic:
    """List an agent's aliases, `latest` included."""
    def work(s: Session) -> dict[str, int]:
        return crud.aliases_of(s, crud.get_agent(s, name).id)
    aliases = await db.run(work)
    return AliasesPublic(data=[AliasPublic(agent=name, alias=a, version=v)
                               for a, v in aliases.items()], count=len(aliases))


@router.put("/{alias}", dependencies=[ManageAuth])
async def set_alias(name: AgentPath, alias: AliasName, body: AliasSet, db: DbDep) -> AliasPublic:
    """Point an alias (e.g. `production`) at a version."""
    await db.run(crud.set_alias, name, alias, body.version)
    return AliasPublic(agent=name, alias=alias, version=body.version)


@router.get("/{alias}", dependencies=[ReadAuth])
async def resolve_alias(name: AgentPath, alias: AliasName, db: DbDep) -> AliasPublic:
    """Resolve an alias to its version number."""
    def work(s: Session) -> int:
        return crud.resolve(s, crud.get_agent(s, name), alias)
    return AliasPublic(agent=name, alias=alias, version=await db.run(work))


@router.delete("/{alias}", status_code=status.HTTP_204_NO_CONTENT, dependencies=[ManageAuth])
async def delete_alias(name: AgentPath, alias: AliasName, db: DbDep) -> None:
    """Remove an alias (the version stays)."""
    await db.run(crud.delete_alias, name, alias)
