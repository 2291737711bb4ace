"""Gymnasium conventions: `import xrl_core` registers the ids; `TimeLimit` cuts episodes."""

import subprocess
import sys

import gymnasium as gym
from gymnasium.wrappers import TimeLimit

from xrl_core.envs.navigation import STAY, RoomNavigationEnv


def test_importing_the_package_registers_the_environments():
    code = ("import gymnasium as gym, xrl_core; "
            "print([gym.spec(i).max_episode_steps "
            "for i in ('xrl/RoomNavigation-v0', 'xrl/ObjectSorting-v0')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[100, 100]"


def test_made_environments_are_cut_off_by_time_limit():
    env = gym.make("xrl/RoomNavigation-v0")
    env.reset(seed=0)
    for i in range(100):
        *_, terminated, truncated, _ = env.step(STAY)
        assert not terminated and truncated == (i == 99)
    wrapper = env
    while not isinstance(wrapper, TimeLimit):
        wrapper = wrapper.env
    assert wrapper._max_episode_steps == 100
    assert env.unwrapped.max_steps is None  # the wrapper cuts it, not the environment
    env = gym.make("xrl/RoomNavigation-v0", max_episode_steps=5)
    env.reset(seed=0)
    assert [env.step(STAY)[3] for _ in range(5)] == [False] * 4 + [True]


def test_a_bare_environment_runs_until_it_terminates():
    env = RoomNavigationEnv()
    env.reset(seed=0)
    assert not any(env.step(STAY)[3] for _ in range(1000))
