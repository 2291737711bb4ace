"""The kinds of model a version holds, and how each is loaded into its `LoadedVersion`.

A kind is one entry of `KINDS`: the artifacts it needs and a loader that turns them into a
`service.explain.loaded.LoadedVersion` (its `values` for a batch of observations, its
`methods`, whether questions asked together share a call). Everything after the values
(the estimators, the answer, the words, the bytes) is the same for every kind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy import select
from sqlalchemy.orm import Session

from service import errors
from service.explain.loaded import AgentDef, LoadedVersion, NetworkVersion, TabularVersion
from service.explain.onnx import exported_version, onnx_version
from service.explain.runner import DEADLINES
from service.models import Artifact, Version
from service.registry.artifacts import MEMORY_KINDS, ArtifactCorrupt, npy_to_array, sha256
from service.registry.networks import load_network
from service.settings import ModelLimits, RunLimits


def load_version(session: Session, d: AgentDef, version_id: int, number: int,
                 runtime: str = "onnx", limits: ModelLimits | None = None,
                 run_limits: RunLimits | None = None, deadlines: Any = None) -> LoadedVersion:
    """The version's artifacts (but the memory counts: `loaded.load_memory`), checked and
    loaded by its kind's loader (`KINDS`).

    `runtime` (XRL_NETWORK_RUNTIME): "onnx" serves every Q-network on ONNX Runtime; "torch"
    serves the known architectures with torch, kept for the benchmark's baseline. `limits`,
    `run_limits`: the settings' budgets of ONNX models and their forward passes; `deadlines`:
    the watchdog of the app's passes (service.explain.runner.Deadlines; None: the process's)."""
    kind = session.scalar(select(Version.kind).where(Version.id == version_id))
    arts = {a.kind: a for a in session.scalars(select(Artifact).where(
        Artifact.version_id == version_id, Artifact.kind.not_in(MEMORY_KINDS)))}
    if kind is None:  # deleted since the stamp was read: the next request reloads
        raise errors.UnknownAgent(d.name)
    loader = KINDS[kind]
    if not any(k in arts for k in loader.needs):
        # Each SELECT sees the database as it is then: the agent may have been deleted
        # between the two. Only an artifact missing from a version that is still there is
        # a corrupt registry.
        if session.scalar(select(Version.id).where(Version.id == version_id)) is None:
            raise errors.UnknownAgent(d.name)
        raise ArtifactCorrupt(f"{loader.needs[0]} of {d.name} v{number} (missing)")
    return loader.load(Loading(d, version_id, number, arts, runtime, limits or ModelLimits(),
                               run_limits or RunLimits(), deadlines or DEADLINES))


@dataclass(frozen=True)
class Loading:
    """What a kind's loader is given: the version and its artifacts (memory counts aside)."""

    d: AgentDef
    version_id: int
    number: int
    arts: dict[str, Artifact]
    runtime: str
    limits: ModelLimits
    run_limits: RunLimits
    deadlines: Any

    def table(self, k: str) -> NDArray[np.float64] | None:
        a = self.arts.get(k)
        if a is None:
            return None
        return npy_to_array(a.data, a.sha256,
                            f"{k} of {self.d.name} v{self.number}").astype(np.float64)


def _tabular(x: Loading) -> LoadedVersion:
    q, p = x.table("q_table"), x.table("p_table")
    if q is None:  # not reached: checked by load_version (for the type checker)
        raise ArtifactCorrupt(f"q_table of {x.d.name} v{x.number} (missing)")
    return TabularVersion(id=x.version_id, number=x.number, q_table=q, p_table=p,
                          has_success_estimate=p is not None)


def _network(x: Loading) -> LoadedVersion:
    for art in x.arts.values():
        if sha256(art.data) != art.sha256:
            raise ArtifactCorrupt(f"{art.kind} of {x.d.name} v{x.number}")
    d, n_actions = x.d, len(x.d.action_ids)
    if "onnx" in x.arts and x.runtime == "onnx":
        art = x.arts["onnx"]
        return onnx_version(x.version_id, x.number, art.data, art.meta, d.observation,
                            n_actions, x.limits, x.run_limits, x.deadlines)
    art = x.arts["q_network"]
    if x.runtime == "onnx":
        return exported_version(x.version_id, x.number, art.data, art.meta, d.observation,
                                n_actions, x.limits, x.run_limits, x.deadlines)
    return NetworkVersion(id=x.version_id, number=x.number,
                          net=load_network(art.meta, art.data),
                          architecture=art.meta["architecture"], dtype=d.observation["dtype"],
                          has_success_estimate=bool(art.meta.get("success_head")))


@dataclass(frozen=True)
class Kind:
    """How a kind of version is loaded: the artifacts it needs (one of them), its loader."""

    needs: tuple[str, ...]
    load: Callable[[Loading], LoadedVersion]


KINDS: dict[str, Kind] = {
    "tabular": Kind(("q_table",), _tabular),
    "network": Kind(("q_network", "onnx"), _network),
}
"""Every kind of model a version can hold (`Version.kind`), and how it is loaded."""
