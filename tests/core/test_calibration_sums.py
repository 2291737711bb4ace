"""Per-bin calibration sums: summing many groups in one pass gives each group's own sums."""

from __future__ import annotations

import numpy as np

from xrl_core.calibration import BINS, BinSums


def test_grouped_sums_equal_each_groups_own():
    rng = np.random.default_rng(0)
    group = rng.integers(0, 4, 500)
    group[group == 2] = 3  # group 2 stays empty
    p = rng.random(500)
    p[:5] = [0.0, 1.0, 0.1, 0.9999, 0.5]  # the edges of the bins
    y = rng.random(500) < p
    sums = BinSums.of_groups(group, p, y, 4)
    for g, s in enumerate(sums):
        own = BinSums.of(p[group == g], y[group == g])
        for name in ("count", "sum_p", "sum_y", "sum_sq"):
            np.testing.assert_allclose(getattr(s, name), getattr(own, name))
    assert sums[2].n == 0 and sum(s.n for s in sums) == 500
    assert sums[0].count.shape == (BINS,)
    one = BinSums.of([0.05, 0.95, 0.95], [False, True, False])
    assert list(one.count[[0, 9]]) == [1, 2] and one.sum_y[9] == 1.0
    assert np.isclose(one.brier, (0.05**2 + 0.05**2 + 0.95**2) / 3)
