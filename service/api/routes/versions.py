from __future__ import annotations

import json
import re
from typing import Annotated, Any

from fastapi import APIRouter, File, Form, Path, Query, Request, UploadFile, status
from sqlalchemy.orm import Session

from service import errors
from service.api.bodies import OffLoopBodyRoute
from service.api.deps import AgentPath, DbDep, ManageAuth, ReadAuth, SettingsDep
from service.registry import crud
from service.registry.advice import q_warnings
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
                   route_class=OffLoopBodyRoute,
                   responses=error_responses(401, 403, 404, 408, 413, 503))


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[ManageAuth])
async def add_version(name: AgentPath, body: VersionCreate, db: DbDep) -> VersionPublic:
    """Add a tabular version: Q-table, optional P-table and memory counts, as JSON arrays."""
    def work(s: Session) -> VersionPublic:
        agent = crud.get_agent(s, name)
        public = crud.version_public(s, agent, crud.add_tabular_version(s, name, body))
        public.warnings = q_warnings(body.q_table, agent.r_t, agent.r_min, "q_table")
        return public
    return await db.run(work)


NETWORK_FORM_FIELDS = frozenset(
    {"architecture", "model", "weights", "spec", "probes", "description", "aliases"})
"""The fields of add_network_version's form, as its parameters name them."""


@router.post("/network", status_code=status.HTTP_201_CREATED, dependencies=[ManageAuth])
async def add_network_version(
    name: AgentPath,
    db: DbDep,
    settings: SettingsDep,
    request: Request,
    architecture: Annotated[str, Form(min_length=1, max_length=64, description=(
        "`onnx` (any Q-network, the file in `model`), or `paper-cnn` or `mlp` (the weights "
        "in `weights`)."))],
    model: Annotated[UploadFile | None, File(description=(
        "The ONNX model (architecture `onnx`): one float32 input (N, *observation shape), "
        "the Q-values (N, n_actions) and optionally the success head as outputs."))] = None,
    weights: Annotated[UploadFile | None, File(description=(
        "The weights, as a safetensors file (architectures `paper-cnn`, `mlp`)."))] = None,
    spec: Annotated[str, Form(max_length=10_000, description=(
        "A JSON object: the architecture's arguments, or for `onnx` optionally `input`, "
        "`q_output`, `success_output`, `channels_first`, `divide_by`."))] = "{}",
    probes: Annotated[str, Form(max_length=10_000_000, description=(
        "Optional JSON list of `{observation, q_values, success?}` computed by the uploader's "
        "framework; the version is refused when the served model differs."))] = "",
    description: Annotated[StoredText, Form(max_length=10_000)] = "",
    aliases: Annotated[str, Form(max_length=10_000,
                                 description="Comma-separated aliases to point here.")] = "",
) -> VersionPublic:
    """Add a Q-network version: an ONNX model, or a known architecture and its weights."""
    from service.registry.networks import ONNX
    from service.registry.onnx_probes import parse_probes

    # A form ignores fields it does not declare, as a model without extra="forbid" does: a
    # misspelt `alias` would register the version without its alias. (FastAPI has parsed the
    # form already; this reads its cached copy.)
    unknown = sorted(set((await request.form()).keys()) - NETWORK_FORM_FIELDS)
    if unknown:
        raise errors.InvalidInput(unknown[0], errors.UNKNOWN_FIELD)

    if architecture != ONNX:  # before the files are looked at for it; an ONNX upload never
        from xrl_core.extras import MissingExtra, require

        try:
            require(f"architecture {architecture!r}", "torch", "safetensors")
        except MissingExtra as e:
            raise errors.InvalidInput("architecture", f"{e} on the server, or upload the "
                                      "network as ONNX (architecture 'onnx', `xrl convert`)"
                                      ) from e
        from xrl_core.agents.networks import ARCHITECTURES  # loads torch into the worker

        known = [ONNX, *ARCHITECTURES]
        if architecture not in known:
            raise errors.InvalidInput("architecture", f"unknown architecture {architecture!r};"
                                                      f" expected one of {known}")
    try:
        spec_obj: Any = json.loads(spec)
    except json.JSONDecodeError as e:
        raise errors.InvalidInput("spec", f"expected a JSON object: {e}") from e
    except RecursionError as e:
        raise errors.InvalidInput("spec", "expected a JSON object of the architecture's "
                                          "arguments; this one is nested too deeply") from e
    if not isinstance(spec_obj, dict):
        raise errors.InvalidInput("spec", "expected a JSON object of the architecture's "
                                          "arguments, e.g. {\"n_actions\": 3}")
    names = [a.strip() for a in aliases.split(",") if a.strip()]
    for i, a in enumerate(names):
        if not re.match(NAME_PATTERN, a):
            raise errors.InvalidInput(["aliases", i], f"alias {a!r} is not URL-safe")
    field, upload, other = (("model", model, weights) if architecture == ONNX
                            else ("weights", weights, model))
    if upload is None:
        raise errors.InvalidInput(field, f"architecture {architecture!r} needs its file in the "
                                         f"field {field!r}")
    if other is not None:
        raise errors.InvalidInput("model" if field == "weights" else "weights",
                                  f"architecture {architecture!r} takes its file in {field!r} "
                                  f"only")
    probe_list = parse_probes(probes)
    limits = settings.model_limits
    data = upload.file.read(limits.max_bytes + 1)

    def work(s: Session) -> VersionPublic:
        agent = crud.get_agent(s, name)
        version = crud.add_network_version(s, name, architecture, spec_obj, data,
                                           description, names, probes=probe_list,
                                           limits=limits)
        public = crud.version_public(s, agent, version)
        public.warnings = q_warnings([p["q_values"] for p in probe_list], agent.r_t,
                                     agent.r_min, "probes")
        return public
    return await db.run(work)


@router.get("", dependencies=[ReadAuth])
async def list_versions(name: AgentPath, db: DbDep, skip: int = Query(0, ge=0, le=MAX_INT),
                        limit: int = Query(100, ge=1, le=1000)) -> VersionsPublic:
    """List an agent's versions, oldest first."""
    def work(s: Session) -> VersionsPublic:
        agent = crud.get_agent(s, name)
        versions, count = crud.list_versions(s, agent, skip, limit)
        aliases = crud.aliases_of(s, agent.id)
        return VersionsPublic(data=[crud.version_public(s, agent, v, aliases)
                                    for v in versions], count=count)
    return await db.run(work)


@router.get("/{number:int}", dependencies=[ReadAuth])
async def get_version(name: AgentPath, number: Annotated[int, Path(ge=1, le=MAX_INT)],
                      db: DbDep) -> VersionPublic:
    """Get one version: its artifacts (with sha256), aliases and available methods."""
    def work(s: Session) -> VersionPublic:
        agent = crud.get_agent(s, name)
        return crud.version_public(s, agent, crud.get_version(s, agent, number))
    return await db.run(work)
