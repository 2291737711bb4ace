import warnings

import numpy as np
import pytest

from xrl_core.success import (
    EpisodicMemory,
    IntrospectionEstimator,
    LearningEstimator,
    MemoryEstimator,
    estimated_distance,
    introspection_probability,
    normalised_introspection_probability,
    rescale_q,
    wilson_interval,
)


def test_memory_counts_follow_algorithm_1_with_repeats():
    mem = EpisodicMemory(n_states=3, n_actions=2)
    # Success: (0,1) taken twice, then (1,0).
    mem.add_episode([(0, 1), (0, 1), (1, 0)], success=True)
    # Failure: (0,1) once, (2,1) once.
    mem.add_episode([(0, 1), (2, 1)], success=False)
    assert mem.t_total[0, 1] == 3 and mem.t_success[0, 1] == 2
    assert mem.t_total[1, 0] == 1 and mem.t_success[1, 0] == 1
    assert mem.t_total[2, 1] == 1 and mem.t_success[2, 1] == 0
    p = mem.probability()
    assert p[0, 1] == pytest.approx(2 / 3)
    assert p[1, 0] == 1.0 and p[2, 1] == 0.0 and p[0, 0] == 0.0


def test_memory_does_not_grow_with_episodes():
    mem = EpisodicMemory(6, 3)
    before = mem.t_total.nbytes + mem.t_success.nbytes + mem._episode.nbytes
    for _ in range(1000):
        mem.add_episode([(0, 1), (2, 0), (4, 0)], success=True)
    after = mem.t_total.nbytes + mem.t_success.nbytes + mem._episode.nbytes
    assert after == before
    assert mem.t_success[0, 1] == 1000


def test_batched_memory_matches_single_agents():
    batch = EpisodicMemory(3, 2, n_agents=2)
    singles = [EpisodicMemory(3, 2), EpisodicMemory(3, 2)]
    steps = [([0, 1], [1, 0], [True, True]), ([1, 2], [0, 1], [True, False])]
    for s, a, active in steps:
        batch.record(np.array(s), np.array(a), np.array(active))
        for i in range(2):
            if active[i]:
                singles[i].record(s[i], a[i])
    batch.end_episode(np.array([True, False]))
    singles[0].end_episode(True)
    singles[1].end_episode(False)
    for i in range(2):
        np.testing.assert_array_equal(batch.t_total[i], singles[i].t_total)
        np.testing.assert_array_equal(batch.t_success[i], singles[i].t_success)


def test_memory_estimator_interval_and_evidence():
    t_total = np.array([[10, 0], [200, 1]])
    t_success = np.array([[9, 0], [180, 1]])
    est = MemoryEstimator(t_total, t_success).estimate(np.array([0, 1]))
    assert est.method == "memory"
    np.testing.assert_allclose(est.p, [[0.9, 0.0], [0.9, 1.0]])
    np.testing.assert_array_equal(est.evidence, t_total)
    # More evidence, narrower interval; no evidence, the whole [0, 1].
    assert (est.high[1, 0] - est.low[1, 0]) < (est.high[0, 0] - est.low[0, 0])
    assert (est.low[0, 1], est.high[0, 1]) == (0.0, 1.0)
    assert est.low[0, 0] < 0.9 < est.high[0, 0]


def test_wilson_interval_known_value():
    # 8 of 10, z = 1.96: (0.4902, 0.9433) (Wilson 1927; e.g. Newcombe 1998, Table I style).
    low, high = wilson_interval(8, 10)
    assert float(low) == pytest.approx(0.4902, abs=1e-4)
    assert float(high) == pytest.approx(0.9433, abs=1e-4)


def test_introspection_matches_the_paper_appendix():
    # Appendix A: Q = 0.8166 in room 1, sigma = 0.1: 0.9 * (0.5 log10 0.8166 + 1) = 0.8604. The
    # paper prints 85.93 %, an average over agents of the transform, not of the Q-values.
    assert float(introspection_probability(0.8166, 1.0, 0.1)) == pytest.approx(0.8604, abs=1e-4)
    # R_T itself gives 1 - sigma; one tenth of it gives 0.5 (1 - sigma).
    np.testing.assert_allclose(introspection_probability([1.0, 0.1], 1.0, 0.2), [0.8, 0.4])
    # Clipped to [0, 1].
    assert float(introspection_probability(2.0, 1.0)) == 1.0
    assert float(introspection_probability(0.001, 1.0)) == 0.0


def test_non_positive_q_gives_zero_without_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p = introspection_probability(np.array([0.0, -0.5, 0.5]), 1.0)
        n = estimated_distance(np.array([0.0, -0.5, 0.81]), 1.0, 0.9)
    assert p[0] == 0.0 and p[1] == 0.0 and 0 < p[2] < 1
    assert np.isinf(n[0]) and np.isinf(n[1])
    assert n[2] == pytest.approx(2.0)  # 0.81 = 0.9 ** 2: two discounts away


def test_normalised_variant_maps_the_return_range():
    r_t, r_min = 1.0, -1.0
    np.testing.assert_allclose(rescale_q([-1.0, 0.0, 1.0, 5.0, -9.0], r_t, r_min),
                               [0.0, 0.5, 1.0, 1.0, 0.0])
    q = np.linspace(-1, 1, 41)
    p = normalised_introspection_probability(q, r_t, r_min, sigma=0.1)
    assert p[0] == 0.0 and p[-1] == pytest.approx(0.9)
    assert np.all(np.diff(p) >= 0)  # preserves the order of actions
    # Where the paper's formula says 0 for every negative Q, the variant still ranks them.
    assert np.all(introspection_probability(q[:20], r_t) == 0.0)
    assert len(np.unique(p[5:20])) == 15
    with pytest.raises(ValueError, match="r_min"):
        rescale_q([0.0], 1.0, 1.0)


def test_estimators_share_one_interface():
    q = np.array([[0.5, 1.0], [0.1, -0.2]])
    p_table = np.array([[0.3, 1.2], [0.0, 0.5]])
    states = np.array([1, 0])
    for est in (IntrospectionEstimator(q, r_t=1.0), LearningEstimator(p_table),
                MemoryEstimator(np.ones((2, 2), int), np.ones((2, 2), int))):
        out = est.estimate(states)
        assert out.method == est.method
        assert out.p.shape == (2, 2)
        assert np.all((out.p >= 0) & (out.p <= 1))
    learned = LearningEstimator(p_table).estimate(states).p
    np.testing.assert_allclose(learned, [[0.0, 0.5], [0.3, 1.0]])
    intro = IntrospectionEstimator(lambda s: q[s], r_t=1.0).estimate(states).p
    np.testing.assert_allclose(intro[1], [0.5 * np.log10(0.5) + 1, 1.0])
    with pytest.raises(ValueError, match="R_T"):
        IntrospectionEstimator(q, r_t=0.0)


def test_many_episodes_at_once_count_as_each_alone():
    rng = np.random.default_rng(0)
    episodes = [([(int(s), int(a)) for s, a in rng.integers(0, [4, 3], size=(n, 2))],
                 bool(rng.random() < 0.5)) for n in rng.integers(1, 9, size=20)]
    one_by_one, at_once = EpisodicMemory(4, 3), EpisodicMemory(4, 3)
    for pairs, success in episodes:
        one_by_one.add_episode(pairs, success)
    at_once.add_steps(np.array([s * 3 + a for pairs, _ in episodes for s, a in pairs]),
                      np.array([success for pairs, success in episodes for _ in pairs]))
    assert (at_once.t_total == one_by_one.t_total).all()
    assert (at_once.t_success == one_by_one.t_success).all()
    assert at_once.t_success.sum() > 0
