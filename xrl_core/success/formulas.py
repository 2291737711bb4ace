"""The paper's closed-form transformations from Q-values (Cruz et al., 2021, section 3.3)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def estimated_distance(q: ArrayLike, r_t: float, gamma: float) -> Array:
    """Estimated number of actions to the reward, n = log_gamma(Q / R_T), Eq. (n).

    Q <= 0 carries no distance information and gives +inf (never NaN).
    """
    q = np.asarray(q, dtype=np.float64)
    ratio = q / r_t
    out = np.full(q.shape, np.inf)
    positive = ratio > 0
    out[positive] = np.log(ratio[positive]) / np.log(gamma)
    return out


def introspection_probability(q: ArrayLike, r_t: float, sigma: float = 0.0) -> Array:
    """P_s = clip((1 - sigma)(0.5 log10(Q / R_T) + 1), 0, 1), Eq. (PsBound).

    Q <= 0 gives 0: the log is only taken of positive ratios, so no NaN and no warning.
    """
    q = np.asarray(q, dtype=np.float64)
    ratio = q / r_t
    # log10 is taken of the positive ratios only; the others get -2, which the formula maps
    # to exactly 0. Ufuncs with out/where rather than masks: an /explain asks about one row.
    log = np.log10(ratio, out=np.full(q.shape, -2.0), where=ratio > 0)
    return _unit((1.0 - sigma) * (0.5 * log + 1.0))


def _unit(x: Array) -> Array:
    """x clipped to [0, 1]: two ufuncs, without np.clip's Python wrapper (small arrays)."""
    return np.minimum(np.maximum(x, 0.0), 1.0)


def rescale_q(q: ArrayLike, r_t: float, r_min: float) -> Array:
    """Map Q from the task's return range [r_min, R_T] affinely onto [0, R_T].

    This is the normalised variant's first step: tasks whose Q-values are negative or small
    (step penalties, aversive terminals) otherwise fall below zero and get P_s = 0 everywhere.
    The worst return maps to 0 (P_s = 0), R_T stays R_T (P_s = 1 - sigma), and the order of
    actions is preserved because the map is increasing.
    """
    if not r_min < r_t:
        raise ValueError(f"r_min must be below r_t, got r_min={r_min}, r_t={r_t}")
    q = np.asarray(q, dtype=np.float64)
    return r_t * (np.clip(q, r_min, r_t) - r_min) / (r_t - r_min)


def normalised_introspection_probability(
    q: ArrayLike, r_t: float, r_min: float, sigma: float = 0.0
) -> Array:
    """Introspection on Q rescaled from [r_min, R_T] onto [0, R_T], then Eq. (PsBound)."""
    return introspection_probability(rescale_q(q, r_t, r_min), r_t, sigma)


def wilson_interval(
    successes: ArrayLike, trials: ArrayLike, z: float = 1.96
) -> tuple[Array, Array]:
    """Wilson score interval for a success rate; (0, 1) where there are no trials."""
    s = np.asarray(successes, dtype=np.float64)
    n = np.asarray(trials, dtype=np.float64)
    z2 = z * z
    # The usual form, (p + z²/2n) / (1 + z²/n) +- z sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n), times
    # n/n: defined at n = 0 too, where it gives the centre 1/2 and the half-width 1/2.
    p = _unit(np.divide(s, n, out=np.zeros(n.shape), where=n > 0))
    width = n + z2
    centre = (n * p + z2 / 2) / width
    half = z * np.sqrt(n * p * (1.0 - p) + z2 / 4) / width
    return _unit(centre - half), _unit(centre + half)
