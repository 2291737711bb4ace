"""The MuJoCo side of the sorting task: the scene, the arm's motions by IK, suction by welds.

`ObjectSortingEnv` (xrl_core.envs.sorting) holds the task and asks the simulator everything
through `SortingPhysics`: where an object lies, motions, suction, rendering, saving and
restoring the state.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on the CPU (Mesa)

from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

SCENE = Path(__file__).parent / "assets" / "sorting.xml"
N_OBJECTS = 6
"""Objects in the scene (obj0 ... obj5), boxes and cylinders."""
CUBE, CYLINDER = 0, 1
CLASSES = ("cube", "cylinder")
ARM_JOINTS = ("yaw", "shoulder", "elbow", "wrist")
TABLE_GEOMS = ("table_left", "table_centre", "table_right")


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
