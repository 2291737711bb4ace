"""Monte-Carlo ground truth on hand-checkable cases, calibration, and a tiny reproduction."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import json  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from xrl_core.agents.dqn import DQNConfig  # noqa: E402
from xrl_core.envs.sorting import (  # noqa: E402
    CENTRE,
    DROP,
    GRAB,
    LEFT,
    MOVE_LEFT,
    MOVE_RIGHT,
    RIGHT,
    TARGET_TABLE,
    ObjectSortingEnv,
    correct_action,
)
from xrl_core.experiments.config import SortingSettings  # noqa: E402
from xrl_core.experiments.progress import Reporter  # noqa: E402
from xrl_core.experiments.sorting import (  # noqa: E402
    calibration,
    reproduce,
    rollout_success,
    smooth,
)


@pytest.fixture(scope="module")
def env():
    e = ObjectSortingEnv()
    yield e
    e.close()


def expert(e):
    return lambda obs, rng: correct_action(e)


def five_sorted(e, seed):
    """The state after the expert's first 15 steps: one object left, arm free at the centre."""
    e.reset(seed=seed)
    for _ in range(15):
        e.step(correct_action(e))
    assert e.station == CENTRE and e.holding == -1
    return e.get_state()


def test_the_expert_succeeds_from_the_start_every_time(env):
    env.reset(seed=11)
    res = rollout_success(env, env.get_state(), GRAB, expert(env), 2, np.random.default_rng(0))
    assert (res.successes, res.trials, res.rate) == (2, 2, 1.0)
    assert res.high == 1.0 and 0.0 < res.low < 1.0


def test_a_wrong_first_drop_never_succeeds(env):
    env.reset(seed=11)
    env.step(GRAB)
    wrong = RIGHT if TARGET_TABLE[int(env.classes[env.holding])] == LEFT else LEFT
    env.step(MOVE_RIGHT if wrong == RIGHT else MOVE_LEFT)
    res = rollout_success(env, env.get_state(), DROP, expert(env), 3, np.random.default_rng(0))
    assert res.rate == 0.0 and res.low == 0.0 and res.high < 0.6


@pytest.mark.slow
def test_a_coin_flip_between_the_tables_succeeds_half_the_time(env):
    state = five_sorted(env, seed=12)

    def coin(obs, rng):  # carry the last object left or right at random, then drop it
        if env.holding >= 0 and env.station == CENTRE:
            return MOVE_LEFT if rng.random() < 0.5 else MOVE_RIGHT
        return DROP

    res = rollout_success(env, state, GRAB, coin, 40, np.random.default_rng(1))
    assert 0.25 <= res.rate <= 0.75
    assert res.low < 0.5 < res.high
    # From the same state, the action that goes nowhere leaves the outcome to the policy:
    # `drop` with the pad free changes nothing, then the expert finishes the task.
    assert rollout_success(env, state, DROP, expert(env), 1, np.random.default_rng(0)).rate == 1


@pytest.mark.slow
def test_calibration_scores_and_smoothing():
    perfect = calibration(np.array([0.0, 1.0, 0.5]), np.array([0.0, 1.0, 0.5]))
    assert perfect["mse"] == 0.0 and perfect["ece"] == 0.0
    off = calibration(np.array([0.9, 0.9]), np.array([0.0, 0.0]))
    assert off["mse"] == pytest.approx(0.81) and off["reliability"][0]["observed"] == 0.0
    assert calibration(np.array([np.nan]), np.array([1.0]))["mse"] is None
    x = np.linspace(0, 1, 40)[:, None] ** 3  # a cubic survives a cubic Savitzky-Golay filter
    assert np.allclose(smooth(x), x)
    noisy = x + np.random.default_rng(0).normal(0, 0.05, x.shape)
    assert np.abs(smooth(noisy) - x).mean() < np.abs(noisy - x).mean()
    assert smooth(x[:9]).shape == (9, 1) and np.array_equal(smooth(x[:3]), x[:3])


class Counting(Reporter):
    def __init__(self):
        self.episodes, self.skipped = 0, 0

    def episode(self, index, stats):
        self.episodes += 1

    def finish_agent(self, index, skipped=False):
        self.skipped += skipped


@pytest.mark.slow
def test_a_tiny_reproduction_runs_and_resumes(tmp_path):
    settings = SortingSettings(checkpoint_every=2, eval_states=1, rollouts=1,
                               dqn=DQNConfig(warmup_steps=40, batch_size=8, max_steps=20,
                                             threads=1))
    rep = Counting()
    summary = reproduce(agents=1, episodes=2, out=tmp_path, settings=settings, reporter=rep)
    assert rep.episodes == 2
    saved = json.loads((tmp_path / "sorting_results.json").read_text())
    assert saved["agents"] == 1 and len(saved["curves"]["introspection"]["raw"]) == 2
    assert [c["episode"] for c in saved["checkpoints"]] == [0, 2]
    assert saved["calibration"]["final"]["introspection"]["mse"] is not None
    for name in summary["figures"]:
        assert (tmp_path / name).stat().st_size > 1000
    assert (tmp_path / "agents" / "agent_00" / "weights.safetensors").exists()
    again = Counting()
    reproduce(agents=1, episodes=2, out=tmp_path, settings=settings, reporter=again, plots=False)
    assert again.episodes == 0 and again.skipped == 1  # resumed: nothing trained twice
