import numpy as np
import pytest

from xrl_core.agents.policy import softmax_policy
from xrl_core.agents.sarsa import SarsaConfig, TabularModel, VectorSarsa
from xrl_core.envs.navigation import GOAL, RoomNavigationEnv
from xrl_core.evaluation import exact_success


def make(n_agents, sigma=0.0, seed=0):
    m = TabularModel.from_gym(RoomNavigationEnv(sigma=sigma).P, goal=GOAL)
    return VectorSarsa(m, n_agents, SarsaConfig(), seed=seed)


def test_softmax_policy():
    pi = softmax_policy(np.array([[0.0, 0.25, 1000.0]]), 0.25)
    assert pi[0, 2] == pytest.approx(1.0)
    np.testing.assert_allclose(softmax_policy(np.array([0.0, 0.25]), 0.25),
                               [1 / (1 + np.e), np.e / (1 + np.e)])


def test_same_seed_same_run_different_seed_different_run():
    a, b, c = make(5, seed=1), make(5, seed=1), make(5, seed=2)
    for _ in range(30):
        a.run_episode(), b.run_episode(), c.run_episode()
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.memory.t_success, b.memory.t_success)
    assert not np.array_equal(a.q, c.q)


def test_first_update_is_hand_computable():
    # Terminal transitions have Q(s', a') = 0, so the first goal entry gives alpha * 1.
    ag = make(1)
    ag.q[0] = 0.0
    ag.q[0, 3, 1] = 0.0
    ag.rng = np.random.default_rng(0)
    # Force the path: make "right" overwhelmingly preferred in room 3, start there.
    ag.model = TabularModel(ag.model.transitions, ag.model.rewards, ag.model.terminal,
                            ag.model.goal, start=3)
    ag.q[0, 3] = [-100.0, 0.0, -100.0]
    res = ag.run_episode()
    assert res.success[0] and res.steps[0] == 1
    assert ag.q[0, 3, 1] == pytest.approx(0.3)
    assert ag.p[0, 3, 1] == pytest.approx(0.3)
    assert ag.memory.t_total[0, 3, 1] == 1 and ag.memory.t_success[0, 3, 1] == 1


def test_memory_counts_every_step_and_successes():
    ag = make(50, sigma=0.1, seed=4)
    total_steps, success_steps = 0, 0
    for _ in range(40):
        r = ag.run_episode()
        total_steps += r.steps.sum()
        success_steps += r.steps[r.success].sum()
    assert ag.memory.t_total.sum() == total_steps
    assert ag.memory.t_success.sum() == success_steps


@pytest.mark.slow
def test_agents_learn_the_task():
    ag = make(100, sigma=0.1, seed=5)
    results = [ag.run_episode() for _ in range(300)]
    early = np.mean([r.success.mean() for r in results[:10]])
    late = np.mean([r.success.mean() for r in results[-50:]])
    assert late > 0.8 > early
    # The learnt P-table approaches the true probability of success under the agents' policy.
    m = ag.model
    truth = exact_success(m.transitions, m.goal, m.terminal, softmax_policy(ag.q, 0.25))
    assert np.abs(ag.p[:, 0].mean(0) - truth[:, 0].mean(0)).max() < 0.1
