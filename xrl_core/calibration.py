"""Calibration from outcomes: stated probabilities against what happened, kept as sums.

A stated probability p and its 0/1 outcome y fall into one of `BINS` equal-width bins; per
bin the count, the sum of p, the sum of y and the sum of (p - y)^2 are all that the Brier
score, the expected calibration error and the reliability table need, so adding a statement
costs the same however many came before (`BinSums`). `prequential` scores a batch of
episodes by the memory counts as they stood before each episode was added (Algorithm 1's
definition of success for a state-action pair).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from xrl_core.success.formulas import wilson_interval

BINS = 10
"""Equal-width probability bins of the reliability table."""

Array = NDArray[np.float64]


def bin_of(p: Array) -> NDArray[np.int64]:
    """The bin of each probability: [0, 0.1) -> 0, ..., [0.9, 1] -> 9."""
    return np.clip((np.asarray(p, dtype=np.float64) * BINS).astype(np.int64), 0, BINS - 1)


@dataclass
class BinSums:
    """Per bin: count, sum of stated p, sum of outcomes, sum of squared errors."""

    count: NDArray[np.int64]
    sum_p: Array
    sum_y: Array
    sum_sq: Array

    @classmethod
    def empty(cls) -> BinSums:
        return cls(np.zeros(BINS, np.int64), np.zeros(BINS), np.zeros(BINS), np.zeros(BINS))

    @classmethod
    def of(cls, p: Array, y: NDArray[np.bool_] | Array) -> BinSums:
        """The sums of statements `p` with outcomes `y` (one each)."""
        p = np.asarray(p, dtype=np.float64).ravel()
        return cls.of_groups(np.zeros(len(p), np.int64), p, y, 1)[0]

    @classmethod
    def of_groups(cls, group: NDArray[np.int64], p: Array, y: NDArray[np.bool_] | Array,
                  n_groups: int) -> list[BinSums]:
        """The sums of each of `n_groups` groups of statements, statement i in `group[i]`:
        the same as `of` per group, in one pass over all of them."""
        p = np.asarray(p, dtype=np.float64).ravel()
        yf = np.asarray(y, dtype=np.float64).ravel()
        cell = np.asarray(group, dtype=np.int64) * BINS + bin_of(p)
        size = n_groups * BINS

        def summed(w: Array | None) -> Array:
            return np.bincount(cell, w, minlength=size).astype(np.float64).reshape(n_groups, BINS)

        count = summed(None).astype(np.int64)
        sum_p, sum_y, sum_sq = summed(p), summed(yf), summed((p - yf) ** 2)
        return [cls(count[g], sum_p[g], sum_y[g], sum_sq[g]) for g in range(n_groups)]

    def __add__(self, other: BinSums) -> BinSums:
        return BinSums(self.count + other.count, self.sum_p + other.sum_p,
                       self.sum_y + other.sum_y, self.sum_sq + other.sum_sq)

    @property
    def n(self) -> int:
        return int(self.count.sum())

    @property
    def brier(self) -> float | None:
        """Mean squared error of the stated probabilities against the 0/1 outcomes."""
        return float(self.sum_sq.sum() / self.n) if self.n else None

    @property
    def ece(self) -> float | None:
        """Count-weighted mean |mean stated - observed| over the bins (as
        `xrl_core.evaluation.expected_calibration_error`)."""
        return float(np.abs(self.sum_p - self.sum_y).sum() / self.n) if self.n else None

    @property
    def bias(self) -> float | None:
        """Mean stated minus observed: above 0 the statements were too optimistic."""
        return float((self.sum_p.sum() - self.sum_y.sum()) / self.n) if self.n else None

    def table(self, z: float = 1.96) -> list[dict[str, float | int]]:
        """The non-empty bins: low, high, count, mean_p, observed and the observed rate's
        Wilson interval (low_ci, high_ci)."""
        low_ci, high_ci = wilson_interval(self.sum_y, self.count, z)
        rows: list[dict[str, float | int]] = []
        for k in np.flatnonzero(self.count):
            c = int(self.count[k])
            rows.append({"low": k / BINS, "high": (k + 1) / BINS, "count": c,
                         "mean_p": float(self.sum_p[k] / c), "observed": float(self.sum_y[k] / c),
                         "low_ci": float(low_ci[k]), "high_ci": float(high_ci[k])})
        return rows


def prequential_memory(flat: NDArray[np.int64], episode: NDArray[np.int64],
                       success: NDArray[np.bool_], t_total: NDArray[np.int64],
                       t_success: NDArray[np.int64]) -> tuple[Array, NDArray[np.int64]]:
    """The memory-based P_s of each step (flat pair index `flat`, in episode `episode`) before
    its episode's counts are added: the stored counts (flattened `t_total`, `t_success`) plus
    those of the earlier episodes of the batch (0 where the pair was never tried); and the
    number of tries it stood on.

    Steps are given episode by episode, in order. Within one pair's steps sorted by episode,
    the earlier episodes' steps are the ones before the first step of its own episode.
    """
    n = len(flat)
    if n == 0:
        return np.zeros(0), np.zeros(0, np.int64)
    order = np.lexsort((episode, flat))
    f, e, y = flat[order], episode[order], success[order].astype(np.int64)
    idx = np.arange(n)
    new_pair = np.ones(n, bool)  # built in place: np.r_ is slow on an episode's few steps
    np.not_equal(f[1:], f[:-1], out=new_pair[1:])
    new_run = new_pair.copy()
    new_run[1:] |= e[1:] != e[:-1]
    pair_start = np.maximum.accumulate(np.where(new_pair, idx, 0))
    run_start = np.maximum.accumulate(np.where(new_run, idx, 0))
    cum_y = np.zeros(n + 1, np.int64)
    np.cumsum(y, out=cum_y[1:])
    total = t_total[f] + (run_start - pair_start)
    won = t_success[f] + (cum_y[run_start] - cum_y[pair_start])
    p_sorted = np.divide(won, total, out=np.zeros(n), where=total > 0)
    p, tries = np.empty(n), np.empty(n, np.int64)
    p[order], tries[order] = p_sorted, total
    return p, tries


def total(sums: Iterable[BinSums]) -> BinSums:
    out = BinSums.empty()
    for s in sums:
        out = out + s
    return out
