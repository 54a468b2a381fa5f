"""Movers -> MuJoCo mocap poses, before every physics step.

`MoverDriver` holds one run-time mover (`humans.base.Mover`) per human and serves the stepping
modes of `world.stepping`:
- scripted movers (the fast path, `humans.base.ScriptedMover`): poses precomputed for a chunk of
  physics steps (t = k dt) and handed out as rows, so writing one step's poses costs one or two
  small array copies: `rows(k, n)` for every step of a stretch, `row_at(k, stride)` for one step
  in `stride` (coarse stepping, where only the pose before the last step of a stretch is
  observed);
- planned movers (`humans.base.PlannedMover`, the reactive pedestrians): told the static scene
  once (`bind`: the walls' footprint edges from `world.statics`, the radii, the step), asked to
  decide at their instants (`plan(k)`, which the stepper calls at every step k where one is
  `due`, the world's view at t = k dt), and between decisions served like scripts (their
  `poses(t)` hold until the next decision): the tables of rows are dropped at each decision and
  filled only for the stretch asked for;
- every other mover: `step_others(k)` before each physics step k, which builds the world's view
  at t = k dt (`humans.base.WorldView`, from `qpos`, `qvel` and the mocap poses) and writes the
  pose each such mover returns.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from types import EllipsisType
from typing import TYPE_CHECKING

import numpy as np

from snod_mujoco.core.errors import SimulationError
from snod_mujoco.humans.base import (
    Mover,
    Sighting,
    States,
    Surroundings,
    WorldView,
    is_planned,
    is_scripted,
    mover_poses,
    plan_movers,
)

if TYPE_CHECKING:
    from snod_mujoco.world.scene import Scene

# Where a row of poses goes in the mocap arrays: all of them (...), a slice, or body ids.
Index = EllipsisType | slice | np.ndarray


def _mocap_table(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mocap positions (..., 3) on the floor and quaternions (..., 4) (wxyz, about +z) from
    planar poses (..., 3) of (x [m], y [m], heading [rad])."""
    pos = np.zeros((*poses.shape[:-1], 3))
    pos[..., :2] = poses[..., :2]
    half = 0.5 * poses[..., 2]
    quat = np.zeros((*poses.shape[:-1], 4))
    quat[..., 0] = np.cos(half)
    quat[..., 3] = np.sin(half)
    return pos, quat


def _yaw(quat: np.ndarray) -> np.ndarray:
    """Yaw [rad] of unit quaternions (..., 4) (w, x, y, z)."""
    # Columns by index, not `np.moveaxis` (which costs as much as the arithmetic here).
    w, x, y, z = quat[..., 0], quat[..., 1], quat[..., 2], quat[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class MoverDriver:
    """Every human's pose, written into the mocap arrays of `scene.data`.

    Scripted poses are precomputed for `chunk_steps` physics steps at a time (the step grid
    t = k dt); with planned movers, for the stretch asked for only.

    Attributes:
        movers: one run-time mover per human, in scene order.
        scripted: True when every mover is scripted or planned (what coarse stepping needs:
            the poses of a stretch between decisions are known).
        planned: True when some mover is planned (the stepper then calls `plan` at `due` steps).
        max_speed: the scripted and planned movers' fastest speed [m/s] (0 without any).
    """

    def __init__(self, scene: Scene, movers: Sequence[Mover], chunk_steps: int = 2500) -> None:
        self.movers = list(movers)
        if len(self.movers) != scene.n_humans:
            raise ValueError(f"{len(self.movers)} movers for {scene.n_humans} humans in the scene")
        fast = [is_scripted(m) or is_planned(m) for m in self.movers]
        self._scripts = [m for m, f in zip(self.movers, fast, strict=True) if f]
        self._others = [j for j, f in enumerate(fast) if not f]
        self.scripted = not self._others
        # Planned movers: (index among all humans, mover, physics steps between decisions).
        self._plans = [(j, m) for j, m in enumerate(self.movers) if is_planned(m)]
        self.planned = bool(self._plans)
        if self.planned:
            self._bind(scene)
        self._every = [int(m.decision_steps) for _, m in self._plans]  # type: ignore[attr-defined]
        self._periods = sorted(set(self._every))  # asked every control period: few, not many
        self._sight = Sighting(scene.timestep)  # what the planned movers see of the humans
        self.max_speed = max((float(s.max_speed) for s in self._scripts), default=0.0)  # type: ignore[attr-defined]
        self._dt = scene.timestep
        ids = scene.human_mocap_ids
        self._ids = ids[np.array(fast, dtype=bool)] if len(ids) else ids
        n = len(self._ids)
        # The usual case (humans are the only mocap bodies, in order, all scripted) copies whole
        # arrays: an Ellipsis index is the cheapest numpy assignment.
        self._slice: Index = self._ids
        if np.array_equal(self._ids, np.arange(n)):
            self._slice = ... if n == scene.model.nmocap else slice(0, n)
        self._chunk = int(chunk_steps)
        self._k0 = 0
        self._pos = np.zeros((0, n, 3))
        self._quat = np.zeros((0, n, 4))
        self._same_quat: list[bool] = []
        # The strided table of `row_at`.
        self._sk0, self._stride = 0, 0
        self._spos = np.zeros((0, n, 3))
        self._squat = np.zeros((0, n, 4))
        self._mpos = scene.data.mocap_pos
        self._mquat = scene.data.mocap_quat
        # What `step_others` reads: every human's mocap row, each robot's free joint.
        self._all_ids = ids
        self._other_ids = ids[self._others]
        self._qpos, self._qvel = scene.data.qpos, scene.data.qvel
        q0, v0 = scene.robot_qpos[:, 0], scene.robot_dofs[:, 0]
        # Where `view` reads each robot's position, quaternion and planar velocity.
        self._q_xy, self._q_quat = q0[:, None] + np.arange(2), q0[:, None] + np.arange(3, 7)
        self._v_xy = v0[:, None] + np.arange(2)
        self._seen = Sighting(scene.timestep)  # what `step_others` shows of the humans

    def _bind(self, scene: Scene) -> None:
        """Tell each planned mover the static scene (`humans.base.Surroundings`)."""
        from snod_mujoco.world.statics import static_segments

        walls = tuple(static_segments(scene.model, scene.wall_geom_ids))
        for j, mover in self._plans:
            mover.bind(  # type: ignore[attr-defined]
                Surroundings(
                    walls, scene.robot_radius.copy(), float(scene.human_radius[j]), scene.timestep
                )
            )

    def reset(self, seed: int) -> None:
        """Every mover back to t = 0. Mover j is reset with its own seed, drawn from
        `SeedSequence(seed, spawn_key=(j,))`, so that two movers of one type draw apart."""
        for j, mover in enumerate(self.movers):
            state = np.random.SeedSequence(seed, spawn_key=(j,)).generate_state(1)
            mover.reset(int(state[0]))
        self._seen.reset()
        self._sight.reset()
        self._drop()

    def _drop(self) -> None:
        """Forget the precomputed rows (a decision changed the planned movers' paths)."""
        self._pos = self._pos[:0]
        self._spos = self._spos[:0]

    def due(self, k: int) -> bool:
        """Does a planned mover decide at physics step k?"""
        return any(k % m == 0 for m in self._periods)

    def next_decision(self, k: int) -> int:
        """The first physics step after k at which a planned mover decides."""
        return min((k // m + 1) * m for m in self._periods)

    def plan(self, k: int) -> None:
        """Every planned mover that decides at physics step k decides, seeing the world at
        t = k dt (the others as they stood before any of them decided: order changes nothing)."""
        t = k * self._dt
        robots, humans = self.view(k, self._sight)
        plan_movers(self._plans, self._every, k, t, robots, humans)
        self._drop()

    def poses(self, t: np.ndarray | float) -> np.ndarray:
        """Poses of the scripted movers (all of them when `scripted`) at times t: array
        (..., S, 3) of (x [m], y [m], heading [rad])."""
        return mover_poses(self._scripts, t)

    def _fill(self, k0: int, n: int) -> None:
        """Precompute the poses of steps k0 .. k0 + max(n, chunk) - 1."""
        size = n if self.planned else max(self._chunk, n)
        t = (k0 + np.arange(size)) * self._dt
        self._pos, self._quat = _mocap_table(self.poses(t))
        self._k0 = k0
        # Where the heading did not change since the previous step (walking straight) the
        # quaternion needs no copy: `rows` hands None there, so the stepping loop skips it.
        self._same_quat = [False, *np.all(self._quat[1:] == self._quat[:-1], axis=(1, 2)).tolist()]

    def rows(self, k: int, n: int) -> tuple[list, list, Index]:
        """Mocap poses of the scripted movers for physics steps k .. k+n-1 (t = step *
        timestep), for a stepping loop.

        Returns:
            (pos, quat, index): lists of n rows, (S, 3) and (S, 4); write pos[i] into
            `mocap_pos[index]` and, unless quat[i] is None (heading unchanged since the
            previous step), quat[i] into `mocap_quat[index]` before step k + i. quat[0] is
            never None, so a loop may start at any step.
        """
        i = k - self._k0
        if i < 0 or i + n > len(self._pos):
            self._fill(max(k, 0), n)
            i = k - self._k0
        # Row lists are built per call, not per chunk: coarse stepping asks for one row per
        # control period, and most rows of a chunk are never used.
        pos = list(self._pos[i : i + n])
        quat = [
            None if same and r > 0 else q
            for r, (same, q) in enumerate(
                zip(self._same_quat[i : i + n], self._quat[i : i + n], strict=True)
            )
        ]
        return pos, quat, self._slice

    def row_at(self, k: int, stride: int) -> tuple[np.ndarray, np.ndarray, Index]:
        """Mocap pose of the scripted movers at physics step k alone: (pos (S, 3), quat (S, 4),
        index).

        For coarse stepping, which needs one pose every `stride` steps: poses are precomputed
        for steps k, k + stride, k + 2 stride, ... (the same times, hence the same values, as
        `rows`), instead of for every step.
        """
        i, rem = divmod(k - self._sk0, stride) if stride == self._stride else (-1, 0)
        if rem or not 0 <= i < len(self._spos):
            # Planned movers' poses are known up to their next decision (which drops the
            # table): the rows before it.
            count = (
                (self.next_decision(k) - k - 1) // stride + 1
                if self.planned
                else max(self._chunk // stride, 16)
            )
            times = (k + stride * np.arange(count)) * self._dt
            self._spos, self._squat = _mocap_table(self.poses(times))
            self._sk0, self._stride, i = k, stride, 0
        return self._spos[i], self._squat[i], self._slice

    def view(self, k: int, sight: Sighting | None = None) -> tuple[States, States]:
        """The world at the start of physics step k: (robots, humans), every human as it
        stands (its mocap pose, the velocity of its move since the last call with the same
        `sight`: zero at the first call after a reset; default: `step_others`' own)."""
        qpos, qvel = self._qpos, self._qvel
        robots = States(qpos[self._q_xy], _yaw(qpos[self._q_quat]), qvel[self._v_xy])
        xy = self._mpos[self._all_ids, :2]
        velocity = (sight or self._seen).see(k, xy)
        return robots, States(xy, _yaw(self._mquat[self._all_ids]), velocity)

    def step_others(self, k: int) -> None:
        """Step every mover that is not scripted for physics step k and write its pose: each
        sees the world at t = k dt (`view`), the others as they stood before any of them moved
        (so the order of the movers changes nothing). Call before the scripted rows of step k
        are written (they would show as already moved)."""
        t = k * self._dt
        robots, humans = self.view(k)
        poses = []
        for j in self._others:
            others = States(*(np.delete(a, j, axis=0) for a in humans))
            x, y, heading = self.movers[j].step(t, WorldView(t, robots, others))
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(heading)):
                what = f"human{j}'s mover returned a non-finite pose ({x}, {y}, {heading})"
                raise SimulationError(t, "", what)
            poses.append((x, y, heading))
        pos, quat = _mocap_table(np.array(poses, dtype=float))
        self._mpos[self._other_ids] = pos
        self._mquat[self._other_ids] = quat
