"""Sample observations of image agents: a few named PNGs that a registration carries and the
agent's page offers people to try, each checked as /explain would read it."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any
from urllib.parse import quote

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from service import errors
from service.explain.images import base64_text, png_array, png_bytes
from service.models import Agent, Sample
from service.registry.artifacts import sha256
from service.schemas import SampleCreate, SamplePublic
from service.settings import SampleLimits


def checked(observation: dict[str, Any], samples: Sequence[SampleCreate],
            limits: SampleLimits) -> list[tuple[str, bytes]]:
    """(name, PNG bytes) of each sample, or a 422 naming the first one that is wrong: too
    many, too big, a name given twice, not a PNG, or not of the observation's shape."""
    if not samples:
        return []
    if observation["type"] != "box":
        raise errors.InvalidInput("samples", "sample observations are images, for agents "
                                  "with box observations; a discrete agent's page lists its "
                                  "states instead")
    if len(samples) > limits.max_samples:
        raise errors.InvalidInput("samples", f"has {len(samples)} samples; at most "
                                  f"{limits.max_samples} (setting XRL_MAX_SAMPLES)")
    out: list[tuple[str, bytes]] = []
    names: set[str] = set()
    for i, s in enumerate(samples):
        if s.name in names:
            raise errors.InvalidInput(["samples", i, "name"], f"sample name {s.name!r} is "
                                      "given twice; each sample needs its own name")
        names.add(s.name)
        field: list[str | int] = ["samples", i, "image"]
        if len(base64_text(s.image)) > (limits.max_sample_bytes + 2) // 3 * 4 + 4:
            raise _too_big(field, limits)  # before decoding it
        png = png_bytes(s.image, field)
        if len(png) > limits.max_sample_bytes:
            raise _too_big(field, limits)
        png_array(png, list(observation["shape"]), field)  # shape, channels, a real PNG
        out.append((s.name, png))
    return out


def _too_big(field: list[str | int], limits: SampleLimits) -> errors.InvalidInput:
    return errors.InvalidInput(field, f"the PNG is larger than {limits.max_sample_bytes} "
                               "bytes (setting XRL_MAX_SAMPLE_BYTES)")


def add(session: Session, agent: Agent, samples: list[tuple[str, bytes]]) -> None:
    """Stage checked samples of `agent`; the caller commits."""
    for name, png in samples:
        session.add(Sample(agent_id=agent.id, name=name, png=png, sha256=sha256(png)))


def of_agents(session: Session, agents: Sequence[Agent]) -> dict[int, list[SamplePublic]]:
    """The samples of each agent (by id), in registration order, in one query."""
    names = {a.id: a.name for a in agents}
    out: dict[int, list[SamplePublic]] = {i: [] for i in names}
    rows = session.execute(select(Sample.agent_id, Sample.name, Sample.sha256,
                                  func.length(Sample.png))
                           .where(Sample.agent_id.in_(names)).order_by(Sample.id)).all()
    for agent_id, name, digest, size in rows:
        out[agent_id].append(SamplePublic(
            name=name, size=int(size or 0), sha256=digest,
            href=f"/v1/agents/{names[agent_id]}/samples/{quote(name, safe='')}"))
    return out


def png_of(session: Session, agent: Agent, name: str) -> bytes:
    png = session.scalar(select(Sample.png).where(Sample.agent_id == agent.id,
                                                  Sample.name == name))
    if png is None:
        raise errors.NotFound(f"agent {agent.name!r} has no sample {name!r}")
    return png
