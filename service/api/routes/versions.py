from __future__ import annotations

import json
import re
from typing import Annotated, Any

from fastapi import APIRouter, File, Form, Path, Query, UploadFile, status

from service import errors, registry
from service.api.deps import ReadAuth, SessionDep, SettingsDep, WriteAuth
from service.schemas import (
    MAX_INT,
    NAME_PATTERN,
    StoredText,
    VersionCreate,
    VersionPublic,
    VersionsPublic,
    error_responses,
)

router = APIRouter(prefix="/v1/agents/{name}/versions", tags=["versions"],
                   responses=error_responses(401, 404, 408, 413, 503))


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[WriteAuth])
def add_version(name: str, body: VersionCreate, session: SessionDep) -> VersionPublic:
    """Add a tabular version: Q-table, optional P-table and memory counts, as JSON arrays."""
    agent = registry.get_agent(session, name)
    version = registry.add_tabular_version(session, name, body)
    return registry.version_public(session, agent, version)


@router.post("/network", status_code=status.HTTP_201_CREATED, dependencies=[WriteAuth])
def add_network_version(
    name: str,
    session: SessionDep,
    settings: SettingsDep,
    architecture: Annotated[str, Form(min_length=1, description="`paper-cnn` or `mlp`.")],
    weights: Annotated[UploadFile, File(description="The weights, as a safetensors file.")],
    spec: Annotated[str, Form(description="The architecture's arguments, a JSON object.")] = "{}",
    description: Annotated[StoredText, Form(max_length=10_000)] = "",
    aliases: Annotated[str, Form(description="Comma-separated aliases to point here.")] = "",
) -> VersionPublic:
    """Add a Q-network version: a known architecture and its weights (multipart)."""
    try:
        spec_obj: Any = json.loads(spec)
    except json.JSONDecodeError as e:
        raise errors.InvalidInput("spec", f"expected a JSON object: {e}") from e
    if not isinstance(spec_obj, dict):
        raise errors.InvalidInput("spec", "expected a JSON object of the architecture's "
                                          "arguments, e.g. {\"n_actions\": 3}")
    names = [a.strip() for a in aliases.split(",") if a.strip()]
    for i, a in enumerate(names):
        if not re.match(NAME_PATTERN, a):
            raise errors.InvalidInput(["aliases", i], f"alias {a!r} is not URL-safe")
    agent = registry.get_agent(session, name)
    data = weights.file.read()
    version = registry.add_network_version(session, name, architecture, spec_obj, data,
                                           description, names, settings.max_network_parameters)
    return registry.version_public(session, agent, version)


@router.get("", dependencies=[ReadAuth])
def list_versions(name: str, session: SessionDep, skip: int = Query(0, ge=0, le=MAX_INT),
                  limit: int = Query(100, ge=1, le=1000)) -> VersionsPublic:
    """List an agent's versions, oldest first."""
    agent = registry.get_agent(session, name)
    versions, count = registry.list_versions(session, agent, skip, limit)
    aliases = registry.aliases_of(session, agent.id)
    return VersionsPublic(data=[registry.version_public(session, agent, v, aliases)
                                for v in versions], count=count)


@router.get("/{number:int}", dependencies=[ReadAuth])
def get_version(name: str, number: Annotated[int, Path(ge=1, le=MAX_INT)],
                session: SessionDep) -> VersionPublic:
    """Get one version: its artifacts (with sha256), aliases and available methods."""
    agent = registry.get_agent(session, name)
    return registry.version_public(session, agent, registry.get_version(session, agent, number))
