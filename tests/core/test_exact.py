import numpy as np
import pytest

from xrl_core.agents.policy import sample_rows, softmax_policy
from xrl_core.agents.sarsa import TabularModel
from xrl_core.envs.navigation import GOAL, LEFT, RIGHT, STAY, RoomNavigationEnv
from xrl_core.evaluation import exact_success


def model(sigma):
    return TabularModel.from_gym(RoomNavigationEnv(sigma=sigma).P, goal=GOAL)


def one_hot_policy(actions):
    pi = np.zeros((7, 3))
    pi[np.arange(7), actions] = 1.0
    return pi


def test_hand_checkable_deterministic_cases():
    m = model(0.0)
    # Always right: room 0 -> 2 -> outside. Always left: 0 -> 1 -> outside.
    g = exact_success(m.transitions, m.goal, m.terminal, one_hot_policy([RIGHT] * 7))
    assert g[0, RIGHT] == 0.0 and g[3, RIGHT] == 1.0 and g[4, RIGHT] == 0.0
    # The right path, 0 -R-> 2 -L-> 4 -L-> 5: the policy right in 0, left in 2 and 4.
    g = exact_success(m.transitions, m.goal, m.terminal,
                      one_hot_policy([RIGHT, LEFT, LEFT, LEFT, LEFT, 0, 0]))
    assert g[0, RIGHT] == pytest.approx(1.0)
    assert g[0, STAY] == pytest.approx(1.0)  # stay once, then go right
    assert g[0, LEFT] == pytest.approx(0.0)  # room 1 under "left" leaves the level
    # Uniform in room 2 of the deterministic task: h(2) = 1/3 h(4) + 1/3 h(2) + 0 with h(4) = 1.
    pi = one_hot_policy([RIGHT, LEFT, LEFT, LEFT, LEFT, 0, 0])
    pi[2] = 1 / 3
    g = exact_success(m.transitions, m.goal, m.terminal, pi)
    assert g[0, RIGHT] == pytest.approx(0.5)


def test_batched_equals_single():
    m = model(0.1)
    rng = np.random.default_rng(0)
    pis = softmax_policy(rng.normal(size=(4, 7, 3)), 0.25)
    batched = exact_success(m.transitions, m.goal, m.terminal, pis)
    for i in range(4):
        np.testing.assert_allclose(batched[i], exact_success(m.transitions, m.goal, m.terminal,
                                                             pis[i]))


@pytest.mark.slow
def test_exact_matches_monte_carlo_rollouts_in_the_environment():
    m = model(0.1)
    rng = np.random.default_rng(3)
    pi = softmax_policy(rng.normal(0.3, 0.4, size=(7, 3)), 0.25)
    exact = exact_success(m.transitions, m.goal, m.terminal, pi)
    env = RoomNavigationEnv(sigma=0.1, max_steps=10_000)
    env.reset(seed=11)
    n = 3000
    for action in range(3):
        wins = 0
        for _ in range(n):
            env.reset()
            s, _, term, trunc, info = env.step(action)
            while not (term or trunc):
                a = int(sample_rows(pi[[s]], rng)[0])
                s, _, term, trunc, info = env.step(a)
            wins += info["reached_goal"]
        p = exact[0, action]
        assert abs(wins / n - p) < 5 * np.sqrt(p * (1 - p) / n) + 1e-3
