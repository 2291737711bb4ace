"""Agents and versions as /explain uses them: read from the registry once, then kept.

A version's kind of model plugs in here, behind `LoadedVersion`: it turns a batch of states
into Q-values (and the learning-based estimates, where it has them). A Q-table and a
Q-network are the two implementations; everything after the Q-values (the estimators, the
sentences) is the same for every kind.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from sqlalchemy import select
from sqlalchemy.orm import Session

from service import errors
from service.models import Agent, Artifact
from service.registry.artifacts import MEMORY_KINDS, npy_to_array
from service.registry.networks import to_input
from service.registry.rules import methods_of
from xrl_core.explain import Templates
from xrl_core.success import IntrospectionEstimator, MemoryEstimator


def terminal_kinds(observation: dict[str, Any],
                   label_index: dict[str, int]) -> NDArray[np.int64] | None:
    """The `ends` of `xrl_core.explain.explain_rows` for every state, from the
    observation's goal and failure states; None where it declares none."""
    if observation.get("type") != "discrete":
        return None
    declared = [(1, observation.get("goal_states") or []),
                (2, observation.get("failure_states") or [])]
    if not any(states for _, states in declared):
        return None
    ends = np.zeros(int(observation["n"]), dtype=np.int64)
    for kind, states in declared:
        for s in states:
            ends[label_index[s] if isinstance(s, str) else int(s)] = kind
    return ends


@dataclass
class AgentDef:
    """What an agent's explanations need from its definition, read once per stamp."""

    id: int
    name: str
    action_ids: list[str]
    phrases: list[str]
    templates: Templates
    observation: dict[str, Any]
    labels: list[str] | None
    label_index: dict[str, int]
    r_t: float
    sigma: float
    gamma: float
    temperature: float | None
    r_min: float | None
    default_method: str
    min_evidence: int
    hedge_ece: float | None = None
    calibration_min_n: int = 30

    def __post_init__(self) -> None:
        self.introspection = IntrospectionEstimator(lambda q: q, self.r_t, self.sigma,
                                                    self.r_min)
        """Introspection from Q-values (`from_q`), with the agent's R_T, sigma and r_min."""
        self.ends = terminal_kinds(self.observation, self.label_index)
        """Per state: 0, or 1 (goal) / 2 (failure) for the terminal states it declares."""

    @classmethod
    def of(cls, a: Agent) -> AgentDef:
        labels = a.observation.get("labels")
        return cls(
            id=a.id, name=a.name, action_ids=[x["id"] for x in a.actions],
            phrases=[x["phrase"] for x in a.actions],
            templates=Templates.from_phrases(a.goal, [x["phrase"] for x in a.actions],
                                             [x.get("gerund") for x in a.actions]),
            observation=a.observation, labels=labels,
            label_index={lab: i for i, lab in enumerate(labels or [])}, r_t=a.r_t,
            sigma=a.sigma, gamma=a.gamma, temperature=a.temperature, r_min=a.r_min,
            default_method=a.default_method, min_evidence=a.min_evidence,
            hedge_ece=a.hedge_ece, calibration_min_n=a.calibration_min_n,
        )

    @property
    def discrete(self) -> bool:
        return bool(self.observation["type"] == "discrete")

    @property
    def n_states(self) -> int:
        return int(self.observation.get("n", 0))


class ModelKind(Protocol):
    """What the read path needs of a version's model, whatever its kind (a Q-table, an ONNX
    network; service.explain.kinds loads each): values for a batch of observations, the
    methods it can answer, and whether questions asked together share one call of it."""

    shares_passes: bool

    def values(self, x: NDArray[Any]) -> tuple[NDArray[np.float64],
                                               NDArray[np.float64] | None]: ...

    @property
    def methods(self) -> list[str]: ...


_LOADS = itertools.count()
NETWORK_CHUNK = 256
"""Observations a Q-network takes in one forward pass; a larger batch goes in chunks."""


@dataclass(kw_only=True)
class LoadedVersion:
    """A version's artifacts, deserialised and checked against their sha256 once: the
    `ModelKind` of every kind, which implementations complete.

    Implementations give `values`; the memory counts (discrete agents) are kept beside them
    and reloaded alone when episodes change them.
    """

    id: int
    number: int
    has_success_estimate: bool = False
    """Whether `values` gives learning-based estimates (a P-table or a success head)."""
    memory: MemoryEstimator | None = None
    memory_stamp: int = -1
    token: int = field(default_factory=lambda: next(_LOADS))
    """Unique to this load in this process: answers made from it are keyed by it."""

    shares_passes = True
    """Whether questions asked together gain from one call of `values` (a network's forward
    pass; service.explain.batching) rather than one each (a table's lookups)."""

    def values(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        """Q-values (N, n_actions) of the states `x`, and the learning-based estimates (not yet
        clipped to [0, 1]) where the version has them."""
        raise NotImplementedError

    @property
    def methods(self) -> list[str]:
        return methods_of(self.has_success_estimate, self.memory is not None)


def reissued(lv: LoadedVersion) -> LoadedVersion:
    """The same loaded version under a new token: its models kept, the answers made from it
    not (they are keyed by the token)."""
    return dataclasses.replace(lv, token=next(_LOADS))


@dataclass(kw_only=True)
class TabularVersion(LoadedVersion):
    """A Q-table (and optional P-table): states are row indices."""

    q_table: NDArray[np.float64]
    p_table: NDArray[np.float64] | None = None
    shares_passes = False

    def values(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        return self.q_table[x], None if self.p_table is None else self.p_table[x]


@dataclass(kw_only=True)
class NetworkVersion(LoadedVersion):
    """A Q-network of one of the known architectures on torch (XRL_NETWORK_RUNTIME=torch, the
    benchmark's baseline): states are observations."""

    net: Any
    architecture: str
    dtype: str
    """The observations' dtype (uint8 images are scaled to [0, 1])."""

    def values(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        import torch

        qs: list[NDArray[np.float64]] = []
        ps: list[NDArray[np.float64]] = []
        with torch.inference_mode():  # in chunks: a big batch's activations stay small
            for i in range(0, max(len(x), 1), NETWORK_CHUNK):
                qt, pt = self.net.forward_both(to_input(x[i:i + NETWORK_CHUNK],
                                                        self.architecture, self.dtype))
                qs.append(qt.double().numpy())
                if pt is not None:
                    ps.append(pt.double().numpy())
        q = np.concatenate(qs)
        if not np.isfinite(q).all():
            raise errors.InvalidInput("state", "the agent's Q-network gives non-finite "
                                               "Q-values for this input")
        return q, np.nan_to_num(np.concatenate(ps), nan=0.0) if ps else None


def load_memory(session: Session, d: AgentDef, lv: LoadedVersion, memory_stamp: int) -> None:
    """Read the version's memory counts again (episodes changed them)."""
    arts = {a.kind: a for a in session.scalars(select(Artifact).where(
        Artifact.version_id == lv.id, Artifact.kind.in_(MEMORY_KINDS)))}
    if len(arts) == 2:
        t = {k: npy_to_array(a.data, a.sha256, f"{k} of {d.name} v{lv.number}")
             for k, a in arts.items()}
        lv.memory = MemoryEstimator(t["t_total"], t["t_success"])
    lv.memory_stamp = memory_stamp


_IMPLEMENTS: type[ModelKind] = LoadedVersion  # checked by mypy: every version is a ModelKind
