"""Comparing estimators: Pearson, MSE, the noisy control, exact ground truth, calibration."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def exact_success(
    transitions: Array, goal: NDArray[np.bool_], terminal: NDArray[np.bool_], policy: Array
) -> Array:
    """P(eventually reaching the goal | take a in s, then follow `policy`), for every (s, a).

    The policy turns the MDP into an absorbing Markov chain over the transient states:
    h = M h + b with M[s, s'] = sum_a pi(a|s) T[s, a, s'] over transient s' and b[s] the
    one-step probability of entering the goal; then G(s, a) = sum_s' T[s, a, s'] h(s'),
    with h = 1 on the goal and 0 on the other terminal states.
    `policy` is (S, A) or batched (n_agents, S, A); the result has the same shape.
    This is the infinite-horizon probability: an episode cut off after a step limit can only
    succeed less often, by the (tiny, for the navigation task) chance of outlasting it.
    """
    batched = policy.ndim == 3
    pi = policy if batched else policy[None]
    n_s, n_a = transitions.shape[:2]
    transient = np.flatnonzero(~terminal)
    pt = pi[:, transient]  # (N, St, A)
    # M[n, s, t] = sum_a pi[n, s, a] T[s, a, t] and b[n, s] = sum_a pi[n, s, a] T[s, a, goal],
    # one small matrix product per transient state.
    m = np.stack([pt[:, j] @ transitions[s][:, transient] for j, s in enumerate(transient)], 1)
    b = np.stack([pt[:, j] @ transitions[s][:, goal].sum(axis=1)
                  for j, s in enumerate(transient)], 1)
    eye = np.eye(len(transient))
    h_t = np.linalg.solve(eye[None] - m, b[..., None])[..., 0]  # (N, St)
    h = np.zeros((pi.shape[0], n_s))
    h[:, transient] = h_t
    h[:, goal] = 1.0
    # A contiguous right-hand side: BLAS is many times slower on the transposed view.
    t_flat = np.ascontiguousarray(transitions.reshape(n_s * n_a, n_s).T)
    g = (h @ t_flat).reshape(-1, n_s, n_a)
    g[:, terminal] = 0.0
    return g if batched else g[0]


def mse(a: Array, b: Array, axis: int | tuple[int, ...] | None = None) -> Array:
    """Mean squared error."""
    return np.asarray(np.mean((np.asarray(a) - np.asarray(b)) ** 2, axis=axis))


def pearson_matrix(curves: Array) -> Array:
    """Pearson correlation between rows; a constant row correlates 0 with the others."""
    x = np.asarray(curves, dtype=np.float64)
    x = x - x.mean(axis=1, keepdims=True)
    norm = np.sqrt((x**2).sum(axis=1))
    safe = np.where(norm > 0, norm, 1.0)
    r = (x @ x.T) / np.outer(safe, safe)
    r[norm == 0, :] = 0.0
    r[:, norm == 0] = 0.0
    np.fill_diagonal(r, 1.0)
    return np.clip(r, -1.0, 1.0)


def noisy_control(p: Array, rng: np.random.Generator, sd: float = 0.2) -> Array:
    """The paper's control: the memory-based curve times white noise N(1, sd), unclipped."""
    return np.asarray(p) * rng.normal(1.0, sd, size=np.shape(p))


@dataclass(frozen=True)
class ReliabilityBin:
    low: float
    high: float
    count: int
    mean_predicted: float
    observed: float


def reliability_table(
    predicted: Array, observed: Array, bins: int = 10
) -> list[ReliabilityBin]:
    """Calibration: bin predicted probabilities, compare each bin's mean with what happened.

    `observed` is the ground truth per prediction: a success rate or a 0/1 outcome.
    Empty bins are left out.
    """
    pred = np.asarray(predicted, dtype=np.float64).ravel()
    obs = np.asarray(observed, dtype=np.float64).ravel()
    edges = np.linspace(0.0, 1.0, bins + 1)
    which = np.clip(np.digitize(pred, edges[1:-1]), 0, bins - 1)
    table = []
    for k in range(bins):
        sel = which == k
        if sel.any():
            table.append(ReliabilityBin(float(edges[k]), float(edges[k + 1]), int(sel.sum()),
                                        float(pred[sel].mean()), float(obs[sel].mean())))
    return table


def expected_calibration_error(predicted: Array, observed: Array, bins: int = 10) -> float:
    """Count-weighted mean |mean predicted - observed| over the reliability bins."""
    table = reliability_table(predicted, observed, bins)
    total = sum(b.count for b in table)
    return sum(b.count * abs(b.mean_predicted - b.observed) for b in table) / max(total, 1)
