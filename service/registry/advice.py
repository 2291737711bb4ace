"""Warnings at registration: Q-values that would make the explanations mislead, given the
agent's R_T and r_min (introspection, Eq. PsBound: P = (1 - sigma)(0.5 log10(Q / R_T) + 1),
clipped to [0, 1], so Q <= 0.01 R_T reads 0% and Q >= R_T reads 1 - sigma)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike


def q_warnings(q: ArrayLike, r_t: float, r_min: float | None, where: str) -> list[str]:
    """What a user should know about the Q-values `q` (a table's, or the probes')."""
    a = np.asarray(q, dtype=np.float64)
    if a.size == 0:
        return []
    lo, hi = float(a.min()), float(a.max())
    out = []
    if r_min is not None:
        if lo < r_min:
            out.append(f"{where}: Q-values go down to {lo:.6g}, below r_min ({r_min:.6g}): "
                       f"they are clipped to r_min and read 0%")
        a = r_t * (np.clip(a, r_min, r_t) - r_min) / (r_t - r_min)
        hi = float(a.max())
    elif hi <= 0:
        suggestion = math.floor(lo) if lo < 0 else -1
        out.append(f"{where}: every Q-value is at or below 0 (from {lo:.6g} to {hi:.6g}), so "
                   f"every action would read 0%; set r_min to the task's worst return (the "
                   f"observed range suggests r_min={suggestion}) with PATCH /v1/agents/{{name}}")
        return out
    above = int((np.asarray(q, dtype=np.float64) > r_t).sum())
    if above:
        out.append(f"{where}: {above} Q-values exceed r_t ({r_t:.6g}), up to "
                   f"{float(np.max(q)):.6g}: their probabilities are clipped to 1 - sigma; "
                   f"check r_t (the return on reaching the goal)")
    if 0 < hi < 0.01 * r_t:
        out.append(f"{where}: the largest Q-value, {hi:.6g}, never approaches r_t "
                   f"({r_t:.6g}): below 1% of it every probability reads 0%; check r_t")
    return out
