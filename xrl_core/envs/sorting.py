"""The paper's visual object-sorting task in MuJoCo (Cruz et al., 2021, section 4.2).

`SortingPhysics` holds everything that asks the simulator something (inverse kinematics,
motions, suction, where an object lies, saving and restoring the state); `ObjectSortingEnv`
holds the task (reward, termination, observation) and talks to the physics only through it.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on the CPU (Mesa)

from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from gymnasium import spaces  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

SCENE = Path(__file__).parent / "assets" / "sorting.xml"

GRAB, DROP, MOVE_RIGHT, MOVE_LEFT = 0, 1, 2, 3
ACTIONS = ("grab", "drop", "move right", "move left")
LEFT, CENTRE, RIGHT = 0, 1, 2
STATIONS = ("left", "centre", "right")
CUBE, CYLINDER = 0, 1
CLASSES = ("cube", "cylinder")
TARGET_TABLE = {CUBE: LEFT, CYLINDER: RIGHT}
"""Each class belongs on one lateral table: red cubes left, blue cylinders right."""

N_OBJECTS = 6
MIN_STEPS = 18
"""Three steps per object (grab, move, drop): the fewest that sort all six."""
R_SORTED, R_COMPLETE, R_WRONG, R_STEP = 0.4, 1.0, -1.0, -0.01
PERFECT_RETURN = (N_OBJECTS - 1) * R_SORTED + R_COMPLETE  # 3.0

ON_CENTRE, HELD, SORTED, MISPLACED = 0, 1, 2, 3
"""Where each object is, as the task sees it."""

ARM_JOINTS = ("yaw", "shoulder", "elbow", "wrist")
TABLE_GEOMS = ("table_left", "table_centre", "table_right")
HOVER_Z = 0.55
"""Height of the suction site when carrying or waiting over a table."""
CARRY_CENTRE = (0.0, 0.02, 0.8)
"""Where the suction site holds an object at the centre station: in front of the centre
table and raised towards the camera. Straight above the table the overhead camera sees an
object under the pad hidden by the pad and the arm, and a grab would look like a no-op."""
SLOT_OFFSETS = ((-0.06, -0.06), (0.06, -0.06), (-0.06, 0.06), (0.06, 0.06))
"""Where successive drops land on a lateral table, relative to its centre: four places,
enough for its three objects and one wrong one (which ends the episode)."""


class SortingPhysics:
    """The MuJoCo side of the task: the arm, its motions by IK, suction by weld constraints."""

    substeps = 5
    """mj_steps between two updates of the actuator set-points along a motion."""

    def __init__(self, scene: Path | str = SCENE):
        self.model = mujoco.MjModel.from_xml_path(str(scene))
        self.data = mujoco.MjData(self.model)
        self._ik_data = mujoco.MjData(self.model)
        m = self.model
        self.site = m.site("suction").id
        self.pad_body = m.body("pad").id
        joints = [m.joint(n) for n in ARM_JOINTS]
        self.arm_qpos = np.array([j.qposadr[0] for j in joints])
        self.arm_dof = np.array([j.dofadr[0] for j in joints])
        self.arm_range = np.array([j.range for j in joints])
        self.actuators = np.array([m.actuator(n).id for n in ARM_JOINTS])
        self.obj_body = np.array([m.body(f"obj{i}").id for i in range(N_OBJECTS)])
        self.obj_qpos = np.array([m.joint(f"obj{i}").qposadr[0] for i in range(N_OBJECTS)])
        self.obj_dof = np.array([m.joint(f"obj{i}").dofadr[0] for i in range(N_OBJECTS)])
        geoms = [m.geom(f"obj{i}") for i in range(N_OBJECTS)]
        is_box = [int(g.type[0]) == mujoco.mjtGeom.mjGEOM_BOX for g in geoms]
        # A box's size is its half-extents (z third); a cylinder's is (radius, half-height).
        self.obj_half_height = np.array([g.size[2] if box else g.size[1]
                                         for g, box in zip(geoms, is_box, strict=True)])
        self.obj_class = np.array([CUBE if box else CYLINDER for box in is_box])
        self.weld = np.array([m.equality(f"suction_obj{i}").id for i in range(N_OBJECTS)])
        tables = [m.geom(n) for n in TABLE_GEOMS]
        self.table_centre = np.array([t.pos[:2] for t in tables])
        self.table_half = np.array([t.size[:2] for t in tables])
        self.table_top = float(tables[0].pos[2] + tables[0].size[2])
        self.camera = m.camera("overhead").id
        self._state_sig = mujoco.mjtState.mjSTATE_INTEGRATION
        self._ik_cache: dict[tuple[float, float, float], NDArray[np.float64]] = {}
        self._renderer: mujoco.Renderer | None = None

    # -- kinematics ----------------------------------------------------------------------
    def solve_ik(self, target: NDArray[np.float64], q0: NDArray[np.float64] | None = None,
                 iters: int = 60, damping: float = 1e-2, tol: float = 1e-4) -> NDArray[np.float64]:
        """Arm joint angles that put the suction site at `target` with the pad facing down.

        Damped least squares on the site Jacobian from `mj_jacSite` (position rows and the
        two rotation rows that tilt the pad), run on a scratch MjData so the simulation is
        untouched.
        """
        key = tuple(np.round(target, 4))
        if q0 is None and key in self._ik_cache:
            return self._ik_cache[key].copy()
        m, d = self.model, self._ik_data
        q = self._ik_guess(target) if q0 is None else np.array(q0, dtype=np.float64)
        jacp = np.zeros((3, m.nv))
        jacr = np.zeros((3, m.nv))
        down = np.array([0.0, 0.0, 1.0])  # the pad body's z axis points up when the pad faces down
        for _ in range(iters):
            d.qpos[self.arm_qpos] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            err_p = target - d.site_xpos[self.site]
            z_axis = d.site_xmat[self.site].reshape(3, 3)[:, 2]
            err_r = np.cross(z_axis, down)
            err = np.concatenate([err_p, err_r])
            if err @ err < tol**2:
                break
            mujoco.mj_jacSite(m, d, jacp, jacr, self.site)
            jac = np.vstack([jacp[:, self.arm_dof], jacr[:, self.arm_dof]])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(6), err)
            q = np.clip(q + dq, self.arm_range[:, 0], self.arm_range[:, 1])
        if q0 is None:
            self._ik_cache[key] = q.copy()
        return q

    def _ik_guess(self, target: NDArray[np.float64]) -> NDArray[np.float64]:
        """An elbow-up start for IK, turned towards the target."""
        base = self.model.body("base").pos
        yaw = np.arctan2(-(target[0] - base[0]), target[1] - base[1])
        return np.array([yaw, 0.8, -1.6, 0.8])

    def site_pos(self) -> NDArray[np.float64]:
        return self.data.site_xpos[self.site].copy()

    def object_pos(self, i: int) -> NDArray[np.float64]:
        return self.data.xpos[self.obj_body[i]].copy()

    def table_under(self, xy: NDArray[np.float64]) -> int | None:
        """Index of the table whose top covers the point `xy`, or None (the floor)."""
        inside = np.all(np.abs(self.table_centre - xy[:2]) <= self.table_half, axis=1)
        hits = np.flatnonzero(inside)
        return int(hits[0]) if len(hits) else None

    def object_table(self, i: int, tol: float = 0.02) -> int | None:
        """The table object `i` rests on (centre over the top, bottom at its height), or None."""
        p = self.object_pos(i)
        if abs(p[2] - self.obj_half_height[i] - self.table_top) > tol:
            return None  # in the air, or fallen to the floor
        return self.table_under(p)

    # -- motions -------------------------------------------------------------------------
    def move_to(self, target: NDArray[np.float64] | list[float], steps: int) -> None:
        """Carry the suction site to `target` along a smooth joint-space ramp of `steps` steps.

        The IK answer becomes position-actuator set-points, raised in small increments so the
        arm (and anything welded to it) moves, with its dynamics, rather than jumps.
        """
        q_goal = self.solve_ik(np.asarray(target, dtype=np.float64))
        q_start = self.data.ctrl[self.actuators].copy()
        n = max(1, steps // self.substeps)
        for k in range(1, n + 1):
            s = k / n
            s = s * s * (3 - 2 * s)  # smoothstep: zero velocity at both ends
            self.data.ctrl[self.actuators] = q_start + s * (q_goal - q_start)
            mujoco.mj_step(self.model, self.data, nstep=self.substeps)

    def wait(self, steps: int) -> None:
        mujoco.mj_step(self.model, self.data, nstep=steps)

    def set_arm(self, target: NDArray[np.float64]) -> None:
        """Put the arm, at rest, where the suction site is at `target` (used by reset only)."""
        q = self.solve_ik(np.asarray(target, dtype=np.float64))
        self.data.qpos[self.arm_qpos] = q
        self.data.qvel[self.arm_dof] = 0.0
        self.data.ctrl[self.actuators] = q

    def place_object(self, i: int, xy: NDArray[np.float64], yaw: float = 0.0) -> None:
        adr = self.obj_qpos[i]
        z = self.table_top + self.obj_half_height[i]
        self.data.qpos[adr:adr + 3] = [xy[0], xy[1], z]
        self.data.qpos[adr + 3:adr + 7] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
        self.data.qvel[self.obj_dof[i]:self.obj_dof[i] + 6] = 0.0

    # -- suction -------------------------------------------------------------------------
    def can_attach(self, i: int, tol: float = 0.015) -> bool:
        """Whether the pad touches the top of object `i` (within `tol` metres)."""
        top = self.object_pos(i) + np.array([0.0, 0.0, self.obj_half_height[i]])
        return bool(np.linalg.norm(self.site_pos() - top) <= tol)

    def attach(self, i: int) -> None:
        """Switch suction on: a weld holding object `i` where it is now relative to the pad."""
        d = self.data
        p1, q1 = d.xpos[self.pad_body], d.xquat[self.pad_body]
        p2, q2 = d.xpos[self.obj_body[i]], d.xquat[self.obj_body[i]]
        r1 = d.xmat[self.pad_body].reshape(3, 3)
        q1_inv = np.zeros(4)
        mujoco.mju_negQuat(q1_inv, q1)
        relq = np.zeros(4)
        mujoco.mju_mulQuat(relq, q1_inv, q2)
        eq = self.weld[i]
        self.model.eq_data[eq, 0:3] = 0.0  # anchor at the pad's origin
        self.model.eq_data[eq, 3:6] = r1.T @ (p2 - p1)
        self.model.eq_data[eq, 6:10] = relq
        d.eq_active[eq] = 1

    def detach(self) -> None:
        """Switch suction off: whatever was held now falls under gravity."""
        self.data.eq_active[self.weld] = 0

    def attached(self) -> list[int]:
        return [i for i in range(N_OBJECTS) if self.data.eq_active[self.weld[i]]]

    # -- state and images ----------------------------------------------------------------
    def get_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The full integration state and the welds' relative poses (set at attach time)."""
        state = np.empty(mujoco.mj_stateSize(self.model, self._state_sig))
        mujoco.mj_getState(self.model, self.data, state, self._state_sig)
        return state, self.model.eq_data[self.weld].copy()

    def set_state(self, state: NDArray[np.float64], welds: NDArray[np.float64]) -> None:
        mujoco.mj_setState(self.model, self.data, state, self._state_sig)
        self.model.eq_data[self.weld] = welds
        mujoco.mj_forward(self.model, self.data)

    def render(self, height: int = 64, width: int = 64) -> NDArray[np.uint8]:
        """An RGB image from the overhead camera."""
        if self._renderer is None or (self._renderer.height, self._renderer.width) != (height,
                                                                                      width):
            self.close()
            self._renderer = mujoco.Renderer(self.model, height=height, width=width)
        self._renderer.update_scene(self.data, camera=self.camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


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
