"""Per-bin calibration sums: summing many groups in one pass gives each group's own sums."""

from __future__ import annotations

import numpy as np

from xrl_core.calibration import BINS, BinSums, prequential_memory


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


def test_prequential_memory_equals_a_step_by_step_replay():
    """Each step's estimate stands on the stored counts and the earlier episodes only."""
    rng = np.random.default_rng(1)
    size, lengths = 6, rng.integers(1, 8, 12)
    episode = np.repeat(np.arange(len(lengths)), lengths)
    flat = rng.integers(0, size, len(episode))
    won = rng.random(len(lengths)) < 0.5
    success = won[episode]
    t_total = rng.integers(0, 4, size)
    t_success = np.minimum(t_total, rng.integers(0, 3, size))
    p, tries = prequential_memory(flat, episode, success, t_total, t_success)
    total, wins = t_total.copy(), t_success.copy()
    for e in range(len(lengths)):
        steps = np.flatnonzero(episode == e)
        for i in steps:
            f = flat[i]
            assert tries[i] == total[f]
            assert p[i] == (wins[f] / total[f] if total[f] else 0.0)
        for i in steps:  # the episode's own counts go in after all its steps were scored
            total[flat[i]] += 1
            wins[flat[i]] += int(won[e])
    assert len(prequential_memory(flat[:0], episode[:0], success[:0], t_total, t_success)[0]) == 0
