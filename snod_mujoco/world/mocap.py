"""Scripted movers -> MuJoCo mocap poses, precomputed on the physics step grid.

`HumanDriver` precomputes the mocap poses of all humans for a chunk of physics steps (t = k dt)
and hands them out as rows, so writing one step's poses costs one or two small array copies.
It serves the two stepping modes of `world.stepping`: `rows(k, n)` for every step of a stretch,
`row_at(k, stride)` for one step in `stride` (coarse stepping, where only the pose before the last
step of a stretch is observed).
"""

from __future__ import annotations

from types import EllipsisType
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from snod_mujoco.humans.scripts import HumanScript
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


class HumanDriver:
    """Every human's scripted pose, as rows for the mocap arrays of `scene.data`.

    Poses are precomputed for `chunk_steps` physics steps at a time (the step grid t = k dt).

    Attributes:
        scripts: one script per human, in scene order.
        scripted: True when every script is a known function of time (`movers`), which is what
            coarse stepping needs.
    """

    def __init__(
        self,
        scene: Scene,
        scripts: list[HumanScript] | tuple[HumanScript, ...] | None = None,
        chunk_steps: int = 2500,
    ) -> None:
        self.scripts = list(scene.human_scripts if scripts is None else scripts)
        if len(self.scripts) != scene.n_humans:
            raise ValueError(
                f"{len(self.scripts)} scripts for {scene.n_humans} humans in the scene"
            )
        self._dt = scene.timestep
        self._inv_dt = 1.0 / scene.timestep
        self._ids = scene.human_mocap_ids
        n = len(self._ids)
        # The usual case (humans are the only mocap bodies, in order) copies whole arrays: an
        # Ellipsis index is the cheapest numpy assignment.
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
        self.scripted = all(s.scripted for s in self.scripts)
        self._mpos = scene.data.mocap_pos
        self._mquat = scene.data.mocap_quat

    def poses(self, t: np.ndarray | float) -> np.ndarray:
        """Poses of all humans at times t: array (..., M, 3) of (x [m], y [m], heading [rad])."""
        t = np.asarray(t, dtype=float)
        if not self.scripts:
            return np.zeros((*t.shape, 0, 3))
        return np.stack([s.poses(t) for s in self.scripts], axis=-2)

    def _fill(self, k0: int, n: int) -> None:
        """Precompute the poses of steps k0 .. k0 + max(n, chunk) - 1."""
        size = max(self._chunk, n)
        t = (k0 + np.arange(size)) * self._dt
        self._pos, self._quat = _mocap_table(self.poses(t))
        self._k0 = k0
        # Where the heading did not change since the previous step (walking straight) the
        # quaternion needs no copy: `rows` hands None there, so the stepping loop skips it.
        self._same_quat = [False, *np.all(self._quat[1:] == self._quat[:-1], axis=(1, 2)).tolist()]

    def rows(self, k: int, n: int) -> tuple[list, list, Index]:
        """Mocap poses of physics steps k .. k+n-1 (t = step * timestep) for a stepping loop.

        Returns:
            (pos, quat, index): lists of n rows, (M, 3) and (M, 4); write pos[i] into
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
        """Mocap pose of physics step k alone: (pos (M, 3), quat (M, 4), index).

        For coarse stepping, which needs one pose every `stride` steps: poses are precomputed
        for steps k, k + stride, k + 2 stride, ... (the same times, hence the same values, as
        `rows`), instead of for every step.
        """
        i, rem = divmod(k - self._sk0, stride) if stride == self._stride else (-1, 0)
        if rem or not 0 <= i < len(self._spos):
            count = max(self._chunk // stride, 16)
            times = (k + stride * np.arange(count)) * self._dt
            self._spos, self._squat = _mocap_table(self.poses(times))
            self._sk0, self._stride, i = k, stride, 0
        return self._spos[i], self._squat[i], self._slice

    def apply(self, t: float) -> None:
        """Set each human's mocap pose to its scripted pose at time t [s] (nearest step)."""
        k = int(t * self._inv_dt + 0.5)
        pos, quat, idx = self.rows(max(k, 0), 1)
        self._mpos[idx] = pos[0]
        self._mquat[idx] = quat[0]
