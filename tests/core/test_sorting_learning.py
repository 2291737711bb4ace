"""The quick check of the sorting experiment: a seeded 1 x 15 run on the paper's settings."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from xrl_core.envs.sorting import DROP, GRAB  # noqa: E402
from xrl_core.experiments.sorting import SortingSettings, reproduce  # noqa: E402


@pytest.mark.slow  # about a minute of rendering and training on an idle core
def test_an_agent_on_the_papers_settings_moves_q_s0_grab_off_uniform(tmp_path):
    """Q(s0, .) starts at the softmax's uniform 0.25; 15 episodes (after the 1,000 steps of
    warm-up) are enough to move it. One agent: the bound is on its own seeded run, and
    learning that breaks leaves Q(s0, .) at 0.25 whatever the number of agents."""
    settings = SortingSettings(checkpoint_every=0)  # the paper's settings plus our defaults
    summary = reproduce(agents=1, episodes=15, seed=0, out=tmp_path, settings=settings,
                        plots=False)
    q = np.array(summary["curves"]["q_values"]["raw"])  # (episodes, actions)
    late = q[-5:].mean(axis=0)  # seed 0 gave grab 0.261, drop 0.219
    assert late[GRAB] > 0.253, late
    assert late[GRAB] > late[DROP] + 0.02, late  # a drop with nothing held changes nothing
