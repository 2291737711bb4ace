"""Gymnasium environments of the paper's tasks, registered by string id.

`gym.make` wraps each in the standard `TimeLimit`: an episode not over after
`MAX_EPISODE_STEPS` steps is truncated, which the experiments count as a failure.
"""

from gymnasium.envs.registration import register, registry

MAX_EPISODE_STEPS = 100
"""The paper's episode cap of both tasks."""

if "xrl/RoomNavigation-v0" not in registry:
    register(id="xrl/RoomNavigation-v0", entry_point="xrl_core.envs.navigation:RoomNavigationEnv",
             max_episode_steps=MAX_EPISODE_STEPS)

if "xrl/ObjectSorting-v0" not in registry:
    register(id="xrl/ObjectSorting-v0", entry_point="xrl_core.envs.sorting:ObjectSortingEnv",
             max_episode_steps=MAX_EPISODE_STEPS)
