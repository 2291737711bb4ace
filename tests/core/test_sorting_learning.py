"""The quick check of the sorting experiment: a seeded 2 x 30 run on the paper's settings."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from xrl_core.envs.sorting import DROP, GRAB  # noqa: E402
from xrl_core.experiments.sorting import SortingSettings, reproduce  # noqa: E402


def test_two_agents_on_the_papers_settings_move_q_s0_grab_off_uniform(tmp_path):
    """Q(s0, .) starts at the softmax's uniform 0.25; 30 episodes are enough to move it."""
    settings = SortingSettings(checkpoint_every=0)  # the paper's settings plus our defaults
    summary = reproduce(agents=2, episodes=30, seed=0, out=tmp_path, settings=settings,
                        plots=False, workers=2)
    q = np.array(summary["curves"]["q_values"]["raw"])  # (episodes, actions), agents' mean
    late = q[-10:].mean(axis=0)  # seed 0 gave grab 0.259, drop 0.220, right 0.261, left 0.260
    assert late[GRAB] > 0.253, late
    assert late[GRAB] > late[DROP] + 0.02, late  # a drop with nothing held changes nothing
