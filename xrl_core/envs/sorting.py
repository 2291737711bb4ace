"""The paper's visual object-sorting task in MuJoCo (Cruz et al., 2021, section 4.2).

`SortingPhysics` holds everything that asks the simulator something (inverse kinematics,
motions, suction, where an object lies, saving and restoring the state); `ObjectSortingEnv`
holds the task (reward, termination, observation) and talks to the physics only through it.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on the CPU (Mesa)

from dataclasses import dataclass, field  # noqa: E402
from typing import Any  # noqa: E402

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from gymnasium import spaces  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from xrl_core.envs.sorting_actions import ACTIONS, DROP, GRAB, MOVE_LEFT, MOVE_RIGHT  # noqa: E402
from xrl_core.envs.sorting_physics import (  # noqa: E402
    CUBE,
    CYLINDER,
    N_OBJECTS,
    SortingPhysics,
)

LEFT, CENTRE, RIGHT = 0, 1, 2
STATIONS = ("left", "centre", "right")
TARGET_TABLE = {CUBE: LEFT, CYLINDER: RIGHT}
"""Each class belongs on one lateral table: red cubes left, blue cylinders right."""

MIN_STEPS = 18
"""Three steps per object (grab, move, drop): the fewest that sort all six."""
R_SORTED, R_COMPLETE, R_WRONG, R_STEP = 0.4, 1.0, -1.0, -0.01
PERFECT_RETURN = (N_OBJECTS - 1) * R_SORTED + R_COMPLETE  # 3.0

ON_CENTRE, HELD, SORTED, MISPLACED = 0, 1, 2, 3
"""Where each object is, as the task sees it."""

HOVER_Z = 0.55
"""Height of the suction site when carrying or waiting over a table."""
CARRY_CENTRE = (0.0, 0.02, 0.8)
"""Where the suction site holds an object at the centre station: in front of the centre
table and raised towards the camera. Straight above the table the overhead camera sees an
object under the pad hidden by the pad and the arm, and a grab would look like a no-op."""
SLOT_OFFSETS = ((-0.06, -0.06), (0.06, -0.06), (-0.06, 0.06), (0.06, 0.06))
"""Where successive drops land on a lateral table, relative to its centre: four places,
enough for its three objects and one wrong one (which ends the episode)."""


@dataclass
class SortingState:
    """Everything needed to put the environment back exactly where it was."""

    physics: NDArray[np.float64]
    welds: NDArray[np.float64]
    status: NDArray[np.int64]
    station: int
    holding: int
    origin: NDArray[np.float64]
    slots: list[int]
    steps: int
    done: bool
    n_sorted: int = 0
    extra: dict[str, Any] = field(default_factory=dict)


class ObjectSortingEnv(gym.Env[NDArray[np.uint8], int]):
    """A robot arm with a suction pad sorts six objects from a central table onto two others.

    ## Description
    Three red cubes and three blue cylinders start at random positions on the central table;
    cubes belong on the left table, cylinders on the right (from the robot's side). The arm
    is an articulated MuJoCo body (base yaw, shoulder, elbow and wrist pitch) driven by
    position actuators; each action is a short motion planned by damped-least-squares IK on
    `mj_jacSite` and executed by the physics. Suction is a weld constraint between the pad
    and the object, switched on when the pad touches the object and off to release it.

    The arm waits over one of three stations: left table, centre table, right table. A step
    is one action:
    - `grab` at the centre with the pad free: the pad goes down on the remaining object
      nearest the table's centre, suction on, and back up, then holds the object in front
      of the table, raised towards the camera (`CARRY_CENTRE`), so the image shows it.
      Anywhere else, or while holding, nothing happens (a step still passes).
    - `move right` / `move left`: to the neighbouring station, carrying what is held;
      nothing happens at the right / left end.
    - `drop` while holding: over a lateral table the object is set down on that table's next
      free place, released, and the arm returns to the centre as part of the drop; over the
      centre the object is put back where it was picked up. With the pad free: nothing.
    So sorting one object takes three steps (grab, move, drop), and the whole task at least
    18 (`MIN_STEPS`).

    ## Action Space
    `Discrete(4)`: 0 `grab`, 1 `drop`, 2 `move right`, 3 `move left` (the paper's order).

    ## Observation Space
    `Box(0, 255, (64, 64, 3), uint8)`: an RGB image from the camera named `overhead`.

    ## Reward
    Eq. (reward2): +0.4 for each of the first five objects put on its own table, +1 for the
    sixth (so a perfect episode earns 3), -1 for an object put on the wrong table (or lost
    off the tables), and -0.01 on every step after the 18th. `info` holds the components
    `reward_sorted`, `reward_complete`, `reward_wrong`, `reward_step`, the counts `n_sorted`
    and `n_remaining` (objects not yet sorted), the flags `success` and `wrong_sort`,
    `holding` (object index, -1 for none), `station` (0 left, 1 centre, 2 right),
    `effective` (whether the action changed anything) and `steps`.

    ## Episode End
    Terminated when all six objects are sorted (success) or one is sorted wrongly (failure).
    `gym.make` truncates the episode after 100 steps (`TimeLimit`), which counts as a failure.
    A `max_steps` given to the constructor truncates it there without the wrapper: rollouts
    from a saved state need that, as `set_state` restores the step count and a wrapper's
    count would not follow.

    ## Version History
    v0: first version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, max_steps: int | None = None, render_mode: str | None = None,
                 image_size: int = 64):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        if max_steps is not None and max_steps < MIN_STEPS:
            raise ValueError(f"max_steps must be at least {MIN_STEPS}, got {max_steps}")
        self.max_steps = max_steps
        self.render_mode = render_mode
        self.image_size = image_size
        self.physics = SortingPhysics()
        self.observation_space = spaces.Box(0, 255, (image_size, image_size, 3), np.uint8)
        self.action_space = spaces.Discrete(len(ACTIONS))  # type: ignore[assignment]
        self.classes = self.physics.obj_class.copy()
        self._status = np.zeros(N_OBJECTS, dtype=np.int64)
        self._station = CENTRE
        self._holding = -1
        self._origin = np.zeros(2)
        self._slots = [0, 0, 0]
        self._steps = 0
        self._done = False
        self._obs: NDArray[np.uint8] | None = None

    # -- geometry of the task ------------------------------------------------------------
    def _hover(self, station: int) -> NDArray[np.float64]:
        """Where the arm waits at `station`: over its table, or, holding at the centre, at
        `CARRY_CENTRE`, where the camera sees what it holds."""
        if station == CENTRE and self._holding >= 0:
            return np.array(CARRY_CENTRE, dtype=np.float64)
        xy = self.physics.table_centre[station]
        return np.array([xy[0], xy[1], HOVER_Z])

    def _random_layout(self) -> NDArray[np.float64]:
        """Six object centres on the central table, at least 8.5 cm apart."""
        centre, half = self.physics.table_centre[CENTRE], 0.105
        while True:
            points: list[NDArray[np.float64]] = []
            for _ in range(200):
                p = centre + self.np_random.uniform(-half, half, size=2)
                if all(np.linalg.norm(p - q) >= 0.085 for q in points):
                    points.append(p)
                    if len(points) == N_OBJECTS:
                        return np.array(points)

    # -- Gymnasium API -------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[NDArray[np.uint8], dict[str, Any]]:
        super().reset(seed=seed)
        ph = self.physics
        mujoco.mj_resetData(ph.model, ph.data)
        ph.detach()
        layout = self._random_layout()
        order = self.np_random.permutation(N_OBJECTS)
        for i in range(N_OBJECTS):
            ph.place_object(i, layout[order[i]])
        ph.set_arm(self._hover(CENTRE))
        mujoco.mj_forward(ph.model, ph.data)
        ph.wait(20)  # let the objects settle on the table
        self._status[:] = ON_CENTRE
        self._station, self._holding = CENTRE, -1
        self._slots = [0, 0, 0]
        self._steps, self._done = 0, False
        self._obs = ph.render(self.image_size, self.image_size)
        return self._obs.copy(), self._info(effective=False)

    def step(self, action: int) -> tuple[NDArray[np.uint8], float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action must be one of 0-3 ({', '.join(ACTIONS)}), got {action}")
        if self._done:
            raise RuntimeError("step() called after the episode ended; call reset()")
        self._steps += 1
        effective, placed = self._act(int(action))
        r = {"reward_sorted": 0.0, "reward_complete": 0.0, "reward_wrong": 0.0,
             "reward_step": R_STEP if self._steps > MIN_STEPS else 0.0}
        wrong = False
        if placed is not None:
            obj, table = placed
            if table is not None and table == TARGET_TABLE[int(self.classes[obj])]:
                self._status[obj] = SORTED
                done_all = bool(np.all(self._status == SORTED))
                r["reward_complete" if done_all else "reward_sorted"] = (
                    R_COMPLETE if done_all else R_SORTED)
            else:
                self._status[obj] = MISPLACED
                r["reward_wrong"] = R_WRONG
                wrong = True
        success = bool(np.all(self._status == SORTED))
        terminated = success or wrong
        truncated = (not terminated and self.max_steps is not None
                     and self._steps >= self.max_steps)
        self._done = terminated or truncated
        self._obs = self.physics.render(self.image_size, self.image_size)
        info = self._info(effective)
        info.update(r, success=success, wrong_sort=wrong)
        return self._obs.copy(), float(sum(r.values())), terminated, truncated, info

    def _act(self, action: int) -> tuple[bool, tuple[int, int | None] | None]:
        """Run one action in the physics: (did anything change, (object, table) if placed)."""
        ph = self.physics
        if action == GRAB:
            if self._holding >= 0 or self._station != CENTRE:
                ph.wait(10)
                return False, None
            remaining = np.flatnonzero(self._status == ON_CENTRE)
            if len(remaining) == 0:
                ph.wait(10)
                return False, None
            centre = ph.table_centre[CENTRE]
            dist = [np.linalg.norm(ph.object_pos(int(i))[:2] - centre) for i in remaining]
            obj = int(remaining[int(np.argmin(dist))])
            p = ph.object_pos(obj)
            top = p[2] + ph.obj_half_height[obj]
            ph.move_to([p[0], p[1], HOVER_Z], 30)
            ph.move_to([p[0], p[1], top + 0.002], 25)
            ph.wait(5)
            grabbed = ph.can_attach(obj)
            if grabbed:
                ph.attach(obj)
                self._holding, self._status[obj] = obj, HELD
                self._origin = p[:2].copy()
            ph.move_to([p[0], p[1], HOVER_Z], 20)
            ph.move_to(self._hover(CENTRE), 20)
            return grabbed, None
        if action in (MOVE_RIGHT, MOVE_LEFT):
            nxt = self._station + (1 if action == MOVE_RIGHT else -1)
            if not LEFT <= nxt <= RIGHT:
                ph.wait(10)
                return False, None
            ph.move_to(self._hover(nxt), 40)
            self._station = nxt
            return True, None
        # DROP
        if self._holding < 0:
            ph.wait(10)
            return False, None
        obj = self._holding
        if self._station == CENTRE:
            xy = self._origin
        else:
            k = min(self._slots[self._station], len(SLOT_OFFSETS) - 1)
            self._slots[self._station] += 1
            xy = ph.table_centre[self._station] + np.array(SLOT_OFFSETS[k])
        set_down = ph.table_top + 2 * ph.obj_half_height[obj] + 0.01
        ph.move_to([xy[0], xy[1], HOVER_Z], 20)
        ph.move_to([xy[0], xy[1], set_down], 25)
        ph.wait(10)  # let the carried object stop swinging on its (stiff but not rigid) weld
        ph.detach()
        ph.wait(10)
        ph.move_to([xy[0], xy[1], HOVER_Z], 20)
        self._holding = -1  # before returning: the free arm waits over the centre table
        if self._station != CENTRE:
            ph.move_to(self._hover(CENTRE), 35)
        if self._station == CENTRE:
            self._status[obj] = ON_CENTRE
            return True, None
        self._station = CENTRE
        return True, (obj, ph.object_table(obj))

    def _info(self, effective: bool) -> dict[str, Any]:
        n_sorted = int(np.sum(self._status == SORTED))
        return {"reward_sorted": 0.0, "reward_complete": 0.0, "reward_wrong": 0.0,
                "reward_step": 0.0, "n_sorted": n_sorted, "n_remaining": N_OBJECTS - n_sorted,
                "success": False, "wrong_sort": False, "holding": self._holding,
                "station": self._station, "effective": effective, "steps": self._steps}

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode == "rgb_array":
            if self._obs is None:
                return self.physics.render(self.image_size, self.image_size)
            return self._obs.copy()
        return None

    def close(self) -> None:
        self.physics.close()

    # -- saving and restoring, for Monte-Carlo rollouts ----------------------------------
    def get_state(self) -> SortingState:
        """A snapshot of the physics and the task's bookkeeping."""
        physics, welds = self.physics.get_state()
        return SortingState(physics, welds, self._status.copy(), self._station, self._holding,
                            self._origin.copy(), list(self._slots), self._steps, self._done,
                            int(np.sum(self._status == SORTED)),
                            {"obs": None if self._obs is None else self._obs.copy()})

    def set_state(self, state: SortingState) -> NDArray[np.uint8]:
        """Put the environment back at `state`; returns the observation there."""
        self.physics.set_state(state.physics, state.welds)
        self._status = state.status.copy()
        self._station, self._holding = state.station, state.holding
        self._origin = state.origin.copy()
        self._slots = list(state.slots)
        self._steps, self._done = state.steps, state.done
        obs = state.extra.get("obs")
        self._obs = obs.copy() if obs is not None else self.physics.render(self.image_size,
                                                                             self.image_size)
        return self._obs.copy()

    @property
    def holding(self) -> int:
        return self._holding

    @property
    def station(self) -> int:
        return self._station

    @property
    def status(self) -> NDArray[np.int64]:
        return self._status.copy()


def correct_action(env: ObjectSortingEnv) -> int:
    """The scripted expert: grab, carry to the object's own table, drop (18 steps in all)."""
    if env.holding < 0:
        return GRAB if env.station == CENTRE else (MOVE_RIGHT if env.station == LEFT
                                                    else MOVE_LEFT)
    goal = TARGET_TABLE[int(env.classes[env.holding])]
    if env.station == goal:
        return DROP
    return MOVE_RIGHT if goal > env.station else MOVE_LEFT
