"""Gymnasium environments of the paper's tasks, registered by string id."""

from gymnasium.envs.registration import register, registry

if "xrl/RoomNavigation-v0" not in registry:
    register(id="xrl/RoomNavigation-v0", entry_point="xrl_core.envs.navigation:RoomNavigationEnv")

if "xrl/ObjectSorting-v0" not in registry:
    register(id="xrl/ObjectSorting-v0", entry_point="xrl_core.envs.sorting:ObjectSortingEnv")
