"""Policies from action values, shared by the tabular and the deep agents and the service."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def softmax_policy(q: NDArray[np.float64], tau: float) -> NDArray[np.float64]:
    """pi(a|s) = exp(Q(s,a)/tau) / sum_b exp(Q(s,b)/tau) over the last axis."""
    z = np.asarray(q, dtype=np.float64) / tau
    # Column by column: numpy reduces a short last axis row by row, which is slow for
    # the millions of rows an experiment's snapshots have.
    top = z[..., 0].copy()
    for j in range(1, z.shape[-1]):
        np.maximum(top, z[..., j], out=top)
    e = np.exp(z - top[..., None])
    total = e[..., 0].copy()
    for j in range(1, z.shape[-1]):
        total += e[..., j]
    return e / total[..., None]


def sample_rows(probs: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.int64]:
    """One categorical sample per row of `probs`."""
    u = rng.random((probs.shape[0], 1))
    idx = (probs.cumsum(axis=1) < u).sum(axis=1)
    return np.minimum(idx, probs.shape[1] - 1)
