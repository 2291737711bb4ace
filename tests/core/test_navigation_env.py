import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import xrl_core.envs  # noqa: F401  (registers the ids)
from xrl_core.envs.navigation import (
    GOAL,
    LEFT,
    OUTSIDE,
    RIGHT,
    STAY,
    RoomNavigationEnv,
    transition_matrix,
)


@pytest.mark.parametrize("sigma", [0.0, 0.1])
def test_passes_gymnasium_env_checker(sigma):
    check_env(RoomNavigationEnv(sigma=sigma), skip_render_check=False)


def test_registered_by_string_id():
    env = gym.make("xrl/RoomNavigation-v0", sigma=0.1)
    obs, _ = env.reset(seed=1)
    assert obs == 0
    assert env.unwrapped.sigma == 0.1


def test_deterministic_layout_matches_the_paper():
    env = RoomNavigationEnv(sigma=0.0)
    nxt = {(s, a): env.P[s][a][0][1] for s in range(5) for a in range(3)}
    assert nxt[0, LEFT] == 1 and nxt[0, RIGHT] == 2
    assert nxt[1, RIGHT] == 3 and nxt[2, LEFT] == 4
    assert nxt[3, RIGHT] == GOAL and nxt[4, LEFT] == GOAL
    for room, exit_action in [(1, LEFT), (2, RIGHT), (3, LEFT), (4, RIGHT)]:
        assert nxt[room, exit_action] == OUTSIDE
    assert all(nxt[s, STAY] == s for s in range(5))
    assert env.P[3][RIGHT][0][2:] == (1.0, True)
    assert env.P[1][LEFT][0][2:] == (-1.0, True)


def test_stochastic_transitions_follow_sigma():
    t = transition_matrix(RoomNavigationEnv(sigma=0.1).P)
    np.testing.assert_allclose(t.sum(axis=2), 1.0)
    # From room 0, left reaches room 1 with 0.9, else room 0 (stay) or room 2 (right).
    np.testing.assert_allclose(t[0, LEFT, [1, 0, 2]], [0.9, 0.05, 0.05])
    np.testing.assert_allclose(t[GOAL, :, GOAL], 1.0)


def test_exact_model_matches_sampled_transitions():
    env = RoomNavigationEnv(sigma=0.3)
    t = transition_matrix(env.P)
    env.reset(seed=7)
    n = 4000
    for room, action in [(0, LEFT), (1, RIGHT), (4, STAY)]:
        counts = np.zeros(t.shape[2])
        for _ in range(n):
            env.state = room
            s2, r, term, _, info = env.step(action)
            counts[s2] += 1
            assert r == (1.0 if s2 == GOAL else -1.0 if s2 == OUTSIDE else 0.0)
            assert term == (s2 in (GOAL, OUTSIDE))
            assert info["prob"] == pytest.approx(t[room, action, s2])
        # 5 standard errors of a binomial proportion: fails on a wrong model, not on noise.
        se = np.sqrt(t[room, action] * (1 - t[room, action]) / n)
        assert np.all(np.abs(counts / n - t[room, action]) <= 5 * se + 1e-9)


def test_truncates_after_max_steps_and_reports_info():
    env = RoomNavigationEnv(sigma=0.0, max_steps=100)
    env.reset(seed=0)
    for i in range(100):
        s, r, term, trunc, info = env.step(STAY)
        assert s == 0 and r == 0.0 and not term
        assert trunc == (i == 99)
        assert set(info) == {"prob", "reached_goal", "left_level"}


def test_invalid_action_and_sigma_are_refused():
    with pytest.raises(ValueError, match="sigma"):
        RoomNavigationEnv(sigma=1.5)
    env = RoomNavigationEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="left, right, stay"):
        env.step(3)


def test_render_ansi():
    env = RoomNavigationEnv(render_mode="ansi")
    env.reset(seed=0)
    assert env.render() == "room 0 after 0 steps\n"
