"""Agents, versions and aliases: rows in, rows out.

Every write runs in one transaction and validates everything before it commits, so a bad
request never leaves a half-written agent or version behind. Writes that change what
/explain answers bump the agent's `stamp` (versions, aliases) or `memory_stamp` (episodes,
service.registry.episodes); the first statement of such a transaction is that UPDATE, which
also serialises concurrent writers of one agent on SQLite and PostgreSQL alike.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy import delete, func, select, update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service import errors
from service.models import Agent, Alias, Artifact, Episode, Sample, Version
from service.registry import samples
from service.registry.artifacts import MAX_COUNT, array_to_npy, sha256
from service.registry.rules import LATEST, check_settable, methods_of, version_number
from service.schemas import (
    AgentCreate,
    AgentPublic,
    AgentUpdate,
    ArtifactPublic,
    VersionCreate,
    VersionPublic,
)
from service.settings import ModelLimits, SampleLimits


def get_agent(session: Session, name: str) -> Agent:
    agent = session.scalar(select(Agent).where(Agent.name == name))
    if agent is None:
        raise errors.UnknownAgent(name)
    return agent


def _bump(session: Session, agent: Agent, memory: bool = False) -> None:
    """Bump the agent's stamp, which takes its row's write lock: every writer of an agent,
    and its delete, takes that lock before anything else it writes, so that they queue in
    one order and never deadlock. An agent deleted meanwhile is a 404, not a half-write."""
    col = Agent.memory_stamp if memory else Agent.stamp
    name = agent.name  # read now: a rollback expires the row's attributes
    result = session.execute(update(Agent).where(Agent.id == agent.id).values({col: col + 1}))
    if getattr(result, "rowcount", 1) == 0:
        session.rollback()
        raise errors.UnknownAgent(name)


def aliases_of(session: Session, agent_id: int) -> dict[str, int]:
    """Alias -> version number, `latest` included (the newest version)."""
    return aliases_of_agents(session, [agent_id])[agent_id]


def aliases_of_agents(session: Session, agent_ids: Sequence[int]) -> dict[int, dict[str, int]]:
    """`aliases_of` of each agent id, in two queries however many ids there are."""
    out: dict[int, dict[str, int]] = {i: {} for i in agent_ids}
    rows = session.execute(
        select(Alias.agent_id, Alias.name, Version.number)
        .join(Version, Alias.version_id == Version.id).where(Alias.agent_id.in_(agent_ids))
    ).all()
    for agent_id, name, number in rows:
        out[agent_id][name] = number
    latest = session.execute(select(Version.agent_id, func.max(Version.number))
                             .where(Version.agent_id.in_(agent_ids))
                             .group_by(Version.agent_id)).all()
    for agent_id, number in latest:
        out[agent_id][LATEST] = number
    return {i: dict(sorted(a.items())) for i, a in out.items()}


def agent_public(session: Session, agent: Agent) -> AgentPublic:
    return agents_public(session, [agent])[0]


def agents_public(session: Session, agents: Sequence[Agent]) -> list[AgentPublic]:
    """The public form of each agent, in the same few queries however many agents there are:
    their version counts, aliases and samples are read for all of them at once."""
    if not agents:
        return []
    ids = [a.id for a in agents]
    counts = {agent_id: n for agent_id, n in session.execute(
        select(Version.agent_id, func.count()).where(Version.agent_id.in_(ids))
        .group_by(Version.agent_id))}
    aliases = aliases_of_agents(session, ids)
    listed = samples.of_agents(session, agents)
    return [AgentPublic.model_validate({
        "name": a.name, "description": a.description, "goal": a.goal,
        "actions": a.actions, "observation": a.observation, "r_t": a.r_t,
        "sigma": a.sigma, "gamma": a.gamma, "temperature": a.temperature,
        "r_min": a.r_min, "default_method": a.default_method,
        "min_evidence": a.min_evidence, "hedge_ece": a.hedge_ece,
        "calibration_min_n": a.calibration_min_n, "created_at": a.created_at,
        "updated_at": a.updated_at, "versions": counts.get(a.id, 0), "aliases": aliases[a.id],
        "samples": listed[a.id],
    }) for a in agents]


def create_agent(session: Session, body: AgentCreate,
                 sample_limits: SampleLimits | None = None) -> Agent:
    if session.scalar(select(Agent.id).where(Agent.name == body.name)) is not None:
        raise errors.AgentExists(body.name)
    pngs = samples.checked(body.observation.model_dump(), body.samples,
                           sample_limits or SampleLimits())
    agent = Agent(
        name=body.name, description=body.description, goal=body.goal,
        actions=[a.model_dump() for a in body.actions], observation=body.observation.model_dump(),
        r_t=body.r_t, sigma=body.sigma, gamma=body.gamma, temperature=body.temperature,
        r_min=body.r_min, default_method=body.default_method, min_evidence=body.min_evidence,
        hedge_ece=body.hedge_ece, calibration_min_n=body.calibration_min_n,
        stamp=1, memory_stamp=1,
    )
    session.add(agent)
    try:
        session.flush()
        samples.add(session, agent, pngs)
        session.commit()
    except IntegrityError as e:  # a concurrent create of the same name
        session.rollback()
        raise errors.AgentExists(body.name) from e
    return agent


def update_agent(session: Session, name: str, body: AgentUpdate) -> Agent:
    """Change the agent's words and parameters; the stamp moves, so every worker reloads it
    and no cached answer made with the old ones is served again."""
    agent = get_agent(session, name)
    sent = body.model_fields_set
    values: dict[str, Any] = {k: getattr(body, k) for k in sent if k != "actions"}
    for k in ("description", "goal", "r_t", "sigma", "default_method", "min_evidence"):
        if k in values and values[k] is None:
            raise errors.InvalidInput(k, "cannot be null")
    if body.actions is not None:
        ids = [a["id"] for a in agent.actions]
        if [a.id for a in body.actions] != ids:
            raise errors.InvalidInput("actions", f"give every action, in the registered order, "
                                                 f"with the same ids {ids}; ids cannot change")
        values["actions"] = [{**old, "phrase": a.phrase, "gerund": a.gerund}
                             for old, a in zip(agent.actions, body.actions, strict=True)]
    r_t = values.get("r_t", agent.r_t)
    r_min = values.get("r_min", agent.r_min)
    if r_min is not None and not r_min < r_t:
        raise errors.InvalidInput("r_min", "must be below r_t")
    _bump(session, agent)
    for k, v in values.items():
        setattr(agent, k, v)
    session.commit()
    return agent


def read_table(session: Session, agent: Agent, number: int, kind: str) -> NDArray[Any]:
    """A version's stored table (q_table, p_table, t_total, t_success), checked."""
    from service.registry.artifacts import npy_to_array

    version = get_version(session, agent, number)
    art = session.scalar(select(Artifact).where(Artifact.version_id == version.id,
                                                Artifact.kind == kind))
    if art is None or art.format != "npy":
        raise errors.NotFound(f"version {number} of agent {agent.name!r} has no table {kind!r}")
    return npy_to_array(art.data, art.sha256, f"{kind} of {agent.name} v{number}")


def list_agents(session: Session, skip: int, limit: int,
                only: Collection[str] | None = None) -> tuple[list[Agent], int]:
    """A page of the agents by name, of those named in `only` (None: all), and their count."""
    where = [] if only is None else [Agent.name.in_(sorted(only))]
    count = session.scalar(select(func.count()).select_from(Agent).where(*where)) or 0
    agents = session.scalars(select(Agent).where(*where).order_by(Agent.name)
                             .offset(skip).limit(limit)).all()
    return list(agents), count


def delete_agent(session: Session, name: str) -> None:
    # The agent's row lock first, as every writer takes it (_bump): a delete waits for the
    # writers before it and the writers after it find the agent gone, in either database.
    agent_id = session.scalar(update(Agent).where(Agent.name == name)
                              .values(stamp=Agent.stamp + 1).returning(Agent.id))
    if agent_id is None:
        session.rollback()
        raise errors.UnknownAgent(name)
    # Children first, so the delete needs no ON DELETE support from the database.
    session.execute(delete(Episode).where(Episode.agent_id == agent_id))
    session.execute(delete(Alias).where(Alias.agent_id == agent_id))
    session.execute(delete(Sample).where(Sample.agent_id == agent_id))
    version_ids = select(Version.id).where(Version.agent_id == agent_id)
    session.execute(delete(Artifact).where(Artifact.version_id.in_(version_ids)))
    session.execute(delete(Version).where(Version.agent_id == agent_id))
    session.execute(delete(Agent).where(Agent.id == agent_id))
    session.commit()


def _table(field: str, rows: Sequence[Sequence[float]] | None, n: int, k: int,
           integer: bool = False) -> NDArray[Any] | None:
    if rows is None:
        return None
    try:
        a = np.asarray(rows, dtype=np.int64 if integer else np.float64)
    except (ValueError, OverflowError) as e:
        raise errors.BadShape(field, f"expected a rectangular array of shape ({n}, {k})") from e
    if a.shape != (n, k):
        raise errors.BadShape(field, f"has shape {list(a.shape)}; expected ({n}, {k}): one row "
                                     f"per state and one column per action")
    if not integer and not np.isfinite(a).all():
        raise errors.NonFinite(field)
    if integer and (a < 0).any():
        raise errors.BadShape(field, "counts must be non-negative integers")
    if integer and (a > MAX_COUNT).any():
        raise errors.BadShape(field, f"counts must be at most {MAX_COUNT} (2^53, what a "
                                     "float counts exactly)")
    return a


def _new_version(session: Session, agent: Agent, kind: str, description: str) -> Version:
    _bump(session, agent)  # takes the agent's write lock before reading the numbers
    number = (session.scalar(select(func.max(Version.number))
                             .where(Version.agent_id == agent.id)) or 0) + 1
    version = Version(agent_id=agent.id, number=number, kind=kind, description=description)
    session.add(version)
    session.flush()
    return version


def _add_artifact(session: Session, version: Version, kind: str, fmt: str, data: bytes,
                  meta: dict[str, Any] | None = None) -> None:
    session.add(Artifact(version_id=version.id, kind=kind, format=fmt, data=data,
                         sha256=sha256(data), meta=meta or {}))


def _check_alias_names(names: Sequence[str]) -> None:
    for i, a in enumerate(names):
        check_settable(a, ["aliases", i])


def add_tabular_version(session: Session, name: str, body: VersionCreate) -> Version:
    agent = get_agent(session, name)
    obs = agent.observation
    if obs["type"] != "discrete":
        raise errors.InvalidInput("q_table", "this agent has box observations: add a Q-network "
                                  "version (POST .../versions/network) instead of tables")
    n, k = obs["n"], len(agent.actions)
    _check_alias_names(body.aliases)
    tables = {
        "q_table": _table("q_table", body.q_table, n, k),
        "p_table": _table("p_table", body.p_table, n, k),
        "t_total": _table("t_total", body.t_total, n, k, integer=True),
        "t_success": _table("t_success", body.t_success, n, k, integer=True),
    }
    if (tables["t_total"] is None) != (tables["t_success"] is None):
        raise errors.InvalidInput("t_success", "give both memory counts t_total and t_success, "
                                  "or neither")
    if tables["t_total"] is not None and (tables["t_success"] > tables["t_total"]).any():
        raise errors.InvalidInput("t_success", "T_s cannot exceed T_t for any state-action pair")
    version = _new_version(session, agent, "tabular", body.description)
    for kind, table in tables.items():
        if table is not None:
            _add_artifact(session, version, kind, "npy", array_to_npy(table))
    _point_aliases(session, agent, version, body.aliases)
    session.commit()
    return version


def add_network_version(session: Session, name: str, architecture: str, spec: dict[str, Any],
                        weights: bytes, description: str, aliases: Sequence[str], *,
                        probes: list[dict[str, Any]] | None = None,
                        limits: ModelLimits | None = None) -> Version:
    """A network version: `weights` are safetensors for a known architecture, the model's
    bytes for `onnx`; either way the version is served from its checked ONNX model."""
    from service.registry.networks import validate_upload

    agent = get_agent(session, name)
    if agent.observation["type"] != "box":
        raise errors.InvalidInput("architecture", "this agent has discrete states: add a "
                                  "tabular version (JSON tables) instead of a Q-network")
    _check_alias_names(aliases)
    limits = limits or ModelLimits()
    arts = validate_upload(architecture, spec, weights, agent.observation,
                           [a["id"] for a in agent.actions], limits, probes)
    version = _new_version(session, agent, "network", description)
    for kind, fmt, data, meta in arts:
        _add_artifact(session, version, kind, fmt, data, meta)
    _point_aliases(session, agent, version, aliases)
    session.commit()
    return version


def _point_aliases(session: Session, agent: Agent, version: Version,
                   names: Sequence[str]) -> None:
    for alias in dict.fromkeys(names):
        row = session.scalar(select(Alias).where(Alias.agent_id == agent.id, Alias.name == alias))
        if row is None:
            session.add(Alias(agent_id=agent.id, name=alias, version_id=version.id))
        else:
            row.version_id = version.id


def get_version(session: Session, agent: Agent, number: int) -> Version:
    v = session.scalar(select(Version).where(Version.agent_id == agent.id,
                                             Version.number == number))
    if v is None:
        raise errors.UnknownVersion(agent.name, number)
    return v


def version_public(session: Session, agent: Agent, version: Version,
                   aliases: dict[str, int] | None = None) -> VersionPublic:
    aliases = aliases if aliases is not None else aliases_of(session, agent.id)
    arts = session.execute(
        select(Artifact.kind, Artifact.format, Artifact.sha256, func.length(Artifact.data),
               Artifact.meta).where(Artifact.version_id == version.id).order_by(Artifact.kind)
    ).all()
    kinds = {a[0] for a in arts}
    methods = methods_of(
        "p_table" in kinds or any(a[0] in ("q_network", "onnx") and a[4].get("success_head")
                                  for a in arts),
        "t_total" in kinds)
    return VersionPublic(
        agent=agent.name, number=version.number, kind=version.kind,  # type: ignore[arg-type]
        description=version.description, created_at=version.created_at,
        aliases=sorted(a for a, n in aliases.items() if n == version.number),
        artifacts=[ArtifactPublic(kind=k, format=f, sha256=s, size=int(size or 0), meta=m)
                   for k, f, s, size, m in arts],
        methods=methods,  # type: ignore[arg-type]
    )


def list_versions(session: Session, agent: Agent, skip: int,
                  limit: int) -> tuple[list[Version], int]:
    count = session.scalar(select(func.count()).select_from(Version)
                           .where(Version.agent_id == agent.id)) or 0
    rows = session.scalars(select(Version).where(Version.agent_id == agent.id)
                           .order_by(Version.number).offset(skip).limit(limit)).all()
    return list(rows), count


def set_alias(session: Session, name: str, alias: str, number: int) -> None:
    agent = get_agent(session, name)
    check_settable(alias, "alias")
    version = get_version(session, agent, number)
    _bump(session, agent)
    _point_aliases(session, agent, version, [alias])
    session.commit()


def delete_alias(session: Session, name: str, alias: str) -> None:
    agent = get_agent(session, name)
    row = session.scalar(select(Alias).where(Alias.agent_id == agent.id, Alias.name == alias))
    if row is None:
        raise errors.UnknownAlias(name, alias)
    _bump(session, agent)
    session.delete(row)
    session.commit()


def resolve(session: Session, agent: Agent, alias: str) -> int:
    """The version number `alias` points to."""
    aliases = aliases_of(session, agent.id)
    return version_number(aliases, set(aliases.values()), agent.name, alias=alias)
