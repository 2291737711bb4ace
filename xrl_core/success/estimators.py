"""One small interface over the three probability-of-success estimators.

Every estimator answers `estimate(states) -> Estimate` with one row per state and one column
per action, so callers (the experiments, the service) need not know how it was computed.
`states` is whatever the agent's Q-function takes: integer ids for tabular agents, a batch
of observations for networks.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from xrl_core.success.formulas import (
    introspection_probability,
    normalised_introspection_probability,
    wilson_interval,
)

Method = Literal["memory", "learning", "introspection"]
METHODS: tuple[Method, ...] = ("memory", "learning", "introspection")

ValueFunction = Callable[[Any], NDArray[np.float64]]
"""Maps a batch of states to an (n_states, n_actions) array (Q-values or P-values)."""


@dataclass(frozen=True)
class Estimate:
    """Probabilities of success for a batch of states, one column per action."""

    method: Method
    p: NDArray[np.float64]
    low: NDArray[np.float64] | None = None
    """Lower end of the uncertainty interval, where the method has one."""
    high: NDArray[np.float64] | None = None
    evidence: NDArray[np.int64] | None = None
    """How many observations the estimate rests on, where the method counts them."""


class SuccessEstimator(Protocol):
    method: Method

    def estimate(self, states: Any) -> Estimate: ...


class TableFunction:
    """A tabular value function: `table[states]`."""

    def __init__(self, table: NDArray[np.float64]):
        self.table = np.asarray(table, dtype=np.float64)

    def __call__(self, states: Any) -> NDArray[np.float64]:
        return self.table[np.asarray(states, dtype=np.int64)]


class MemoryEstimator:
    """Memory-based P_s = T_s / T_t (Algorithm 1), with a Wilson interval and T_t as evidence.

    The interval treats each counted step as an independent trial; steps of one episode are
    correlated, so it is a guide to how much evidence there is, not an exact confidence level.
    """

    method: Method = "memory"

    def __init__(self, t_total: NDArray[Any], t_success: NDArray[Any], z: float = 1.96):
        self.t_total = np.asarray(t_total, dtype=np.int64)
        self.t_success = np.asarray(t_success, dtype=np.int64)
        if self.t_total.shape != self.t_success.shape:
            raise ValueError("t_total and t_success must have the same shape")
        self.z = z

    def estimate(self, states: Any) -> Estimate:
        idx = np.asarray(states, dtype=np.int64)
        n = self.t_total[idx]
        s = self.t_success[idx]
        p = np.divide(s, n, out=np.zeros(n.shape), where=n > 0)
        low, high = wilson_interval(s, n, self.z)
        return Estimate("memory", p, low, high, n)


class LearningEstimator:
    """Learning-based P-values (Eq. learning), from a P-table or a network's success head."""

    method: Method = "learning"

    def __init__(self, p: ValueFunction | NDArray[np.float64]):
        self.p = p if callable(p) else TableFunction(p)

    def estimate(self, states: Any) -> Estimate:
        return Estimate("learning", np.clip(self.p(states), 0.0, 1.0))


class IntrospectionEstimator:
    """Introspection-based P_s from Q-values, Eq. (PsBound).

    With `r_min` set, Q is first rescaled from the task's return range [r_min, R_T] onto
    [0, R_T] (see `rescale_q`): the normalised variant for negative or small Q-values.
    """

    method: Method = "introspection"

    def __init__(
        self,
        q: ValueFunction | NDArray[np.float64],
        r_t: float,
        sigma: float = 0.0,
        r_min: float | None = None,
    ):
        if r_t <= 0:
            raise ValueError(f"R_T must be positive, got {r_t}")
        self.q = q if callable(q) else TableFunction(q)
        self.r_t, self.sigma, self.r_min = r_t, sigma, r_min

    def from_q(self, q: NDArray[np.float64]) -> Estimate:
        if self.r_min is None:
            return Estimate("introspection", introspection_probability(q, self.r_t, self.sigma))
        p = normalised_introspection_probability(q, self.r_t, self.r_min, self.sigma)
        return Estimate("introspection", p)

    def estimate(self, states: Any) -> Estimate:
        return self.from_q(self.q(states))
