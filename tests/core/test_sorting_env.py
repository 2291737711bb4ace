"""The MuJoCo object-sorting environment: contract, scene, suction, rewards, state restore."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import xrl_core.envs  # noqa: E402, F401  (registers the ids)
from xrl_core.envs.sorting import (  # noqa: E402
    CENTRE,
    CUBE,
    CYLINDER,
    DROP,
    GRAB,
    LEFT,
    MIN_STEPS,
    MOVE_LEFT,
    MOVE_RIGHT,
    N_OBJECTS,
    PERFECT_RETURN,
    RIGHT,
    TARGET_TABLE,
    ObjectSortingEnv,
    correct_action,
)
from xrl_core.envs.sorting_physics import SCENE  # noqa: E402

INFO_KEYS = {"reward_sorted", "reward_complete", "reward_wrong", "reward_step", "n_sorted",
             "n_remaining", "success", "wrong_sort", "holding", "station", "effective", "steps"}


@pytest.fixture(scope="module")
def env():
    e = ObjectSortingEnv()
    yield e
    e.close()


def red_blue_pixels(img):
    o = img.astype(int)
    red = (o[..., 0] > 150) & (o[..., 1] < 80) & (o[..., 2] < 80)
    blue = (o[..., 2] > 150) & (o[..., 0] < 80)
    return int(red.sum()), int(blue.sum())


def changed_pixels(a, b, levels=30):
    """Pixels where some channel differs by more than `levels` (not just a shading change)."""
    return int((np.abs(a.astype(int) - b.astype(int)).max(-1) > levels).sum())


def carry_to_wrong_table(env):
    """Grab the first object and take it to the table of the other class."""
    env.step(GRAB)
    wrong = RIGHT if TARGET_TABLE[int(env.classes[env.holding])] == LEFT else LEFT
    env.step(MOVE_RIGHT if wrong == RIGHT else MOVE_LEFT)


def test_passes_the_gymnasium_checker():
    e = gym.make("xrl/ObjectSorting-v0", render_mode="rgb_array").unwrapped
    check_env(e, skip_render_check=False)
    e.close()


def test_registered_and_makeable():
    e = gym.make("xrl/ObjectSorting-v0", max_steps=30)
    obs, _ = e.reset(seed=1)
    assert obs.shape == (64, 64, 3) and obs.dtype == np.uint8
    e.close()


def test_scene_loads_with_named_parts_and_renders_the_objects(env):
    model = mujoco.MjModel.from_xml_path(str(SCENE))
    for kind, name in [("site", "suction"), ("camera", "overhead"), ("body", "pad"),
                       ("geom", "table_left"), ("geom", "table_right")]:
        getattr(model, kind)(name)  # raises KeyError when the name is missing
    obs, _ = env.reset(seed=3)
    assert obs.std() > 20  # not blank
    red, blue = red_blue_pixels(obs)
    assert red >= 6 and blue >= 6  # both classes are visible from the camera
    assert list(env.classes).count(CUBE) == 3 and list(env.classes).count(CYLINDER) == 3


def test_reset_is_random_from_the_seed_only(env):
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    c, _ = env.reset(seed=6)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_grab_attaches_and_drop_releases_in_the_physics(env):
    env.reset(seed=0)
    ph = env.physics
    _, _, _, _, info = env.step(GRAB)
    obj = info["holding"]
    assert obj >= 0 and info["effective"]
    assert ph.attached() == [obj]
    assert ph.data.eq_active[ph.weld[obj]] == 1
    assert ph.object_pos(obj)[2] > ph.table_top + 0.1  # really lifted off the table
    goal = TARGET_TABLE[int(env.classes[obj])]
    env.step(MOVE_LEFT if goal == LEFT else MOVE_RIGHT)
    assert ph.object_table(obj) is None  # carried over the gap, in the air
    assert abs(ph.object_pos(obj)[0] - ph.site_pos()[0]) < 0.02  # it follows the pad
    _, r, _, _, info = env.step(DROP)
    assert ph.attached() == [] and info["holding"] == -1
    ph.wait(50)
    assert ph.object_table(obj) == goal  # resting on the table it was set down on
    assert abs(ph.object_pos(obj)[2] - (ph.table_top + ph.obj_half_height[obj])) < 0.005
    assert ph.site_pos()[2] > ph.object_pos(obj)[2] + 0.1  # and the arm has gone
    assert info["station"] == CENTRE


def test_a_correct_sort_earns_0_4(env):
    env.reset(seed=2)
    rewards = [env.step(correct_action(env))[1] for _ in range(3)]
    *_, info = env.step(GRAB)
    assert rewards == [0.0, 0.0, pytest.approx(0.4)]
    assert info["n_sorted"] == 1 and info["n_remaining"] == N_OBJECTS - 1


def test_a_wrong_sort_ends_the_episode_with_minus_one(env):
    env.reset(seed=2)
    carry_to_wrong_table(env)
    _, r, terminated, truncated, info = env.step(DROP)
    assert r == pytest.approx(-1.0) and terminated and not truncated
    assert info["wrong_sort"] and info["reward_wrong"] == -1.0 and not info["success"]
    with pytest.raises(RuntimeError):
        env.step(GRAB)


def test_the_expert_sorts_everything_in_18_steps_for_3(env):
    env.reset(seed=4)
    total, steps, info = 0.0, 0, {}
    while True:
        _, r, terminated, truncated, info = env.step(correct_action(env))
        assert INFO_KEYS <= set(info)  # the docstring's keys are really there
        assert r == pytest.approx(info["reward_sorted"] + info["reward_complete"]
                                  + info["reward_wrong"] + info["reward_step"])
        total += r
        steps += 1
        if terminated or truncated:
            break
    assert steps == MIN_STEPS and terminated and info["success"]
    assert total == pytest.approx(PERFECT_RETURN) == pytest.approx(3.0)
    assert info["reward_complete"] == 1.0 and info["n_remaining"] == 0
    assert [env.physics.object_table(i) for i in range(N_OBJECTS)] == [
        TARGET_TABLE[int(c)] for c in env.classes]


def test_invalid_actions_pass_a_step_and_late_steps_cost_0_01():
    e = ObjectSortingEnv(max_steps=20)
    _, info0 = e.reset(seed=1)
    assert INFO_KEYS <= set(info0)
    _, r, _, _, info = e.step(DROP)  # nothing held
    assert r == 0.0 and not info["effective"] and info["holding"] == -1
    e.step(MOVE_LEFT)
    _, _, _, _, info = e.step(MOVE_LEFT)  # already at the left end
    assert not info["effective"] and info["station"] == LEFT
    _, _, _, _, info = e.step(GRAB)  # nothing to grab at a lateral table
    assert not info["effective"] and info["holding"] == -1
    rewards = [e.step(DROP)[1] for _ in range(MIN_STEPS - 4)]
    assert rewards == [0.0] * (MIN_STEPS - 4)
    _, r19, terminated, truncated, _ = e.step(DROP)
    assert r19 == pytest.approx(-0.01) and not terminated and not truncated
    *_, terminated, truncated, info = e.step(DROP)
    assert truncated and not terminated and info["steps"] == 20
    e.close()


def test_drop_at_the_centre_puts_the_object_back(env):
    env.reset(seed=7)
    _, _, _, _, info = env.step(GRAB)
    obj = info["holding"]
    _, r, terminated, _, info = env.step(DROP)
    assert r == 0.0 and not terminated and info["n_sorted"] == 0 and info["holding"] == -1
    env.physics.wait(40)
    assert env.physics.object_table(obj) == CENTRE


def test_state_restore_reproduces_the_future_exactly(env):
    env.reset(seed=8)
    env.step(GRAB)
    saved = env.get_state()
    obs_a, r_a, *_ = env.step(MOVE_RIGHT)
    obs_b, *_ = env.step(DROP)
    obs0 = env.set_state(saved)
    assert env.holding >= 0 and env.station == CENTRE
    obs_a2, r_a2, *_ = env.step(MOVE_RIGHT)
    obs_b2, *_ = env.step(DROP)
    assert np.array_equal(obs_a, obs_a2) and np.array_equal(obs_b, obs_b2) and r_a == r_a2
    assert not np.array_equal(obs0, obs_b2)


def test_a_grab_at_the_start_changes_the_image_clearly_and_shows_the_class(env):
    """From straight above, an object under the pad is hidden: the arm holds it in view."""
    for seed in range(8):
        obs, _ = env.reset(seed=seed)
        start = env.get_state()
        after_grab, *_ = env.step(GRAB)
        held = int(env.classes[env.holding])
        env.set_state(start)
        after_move, *_ = env.step(MOVE_LEFT)
        grab_px, move_px = changed_pixels(obs, after_grab), changed_pixels(obs, after_move)
        assert grab_px >= 120 and grab_px >= move_px / 3, (seed, grab_px, move_px)
        before, after = red_blue_pixels(obs), red_blue_pixels(after_grab)
        assert after[held] > before[held], (seed, held, before, after)
