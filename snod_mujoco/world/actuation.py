"""(v, omega) body commands -> wheel angular-velocity commands in `data.ctrl`.

Differential drive kinematics with each robot's wheel radius r and track width W (read from its
compiled model, `world.scene`):
    left  = (v - omega W / 2) / r,   right = (v + omega W / 2) / r      [rad/s]
Clipping: when either wheel would exceed its actuator's ctrlrange, *both* wheel speeds are
scaled by the same factor, so the commanded curvature omega / v (the path shape) is kept and
only the pace drops. This module writes `data.ctrl` and nothing else.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from snod_mujoco.world.scene import Scene


def _floats(x: Sequence[float] | np.ndarray) -> list[float]:
    """R commands as a list of floats (a 1-D array, a list, a tuple)."""
    if isinstance(x, np.ndarray):
        if x.ndim != 1:
            raise ValueError(f"expected one command per robot, got shape {x.shape}")
        return x.tolist()
    return [float(c) for c in x]


class Actuation:
    """Writes wheel speed commands for every robot into `scene.data.ctrl`.

    Attributes:
        wheel_radius, track_width: (R,) [m]; limit: (R, 2) wheel speed limits [rad/s].
    """

    def __init__(self, scene: Scene) -> None:
        self.wheel_radius = scene.wheel_radius.copy()
        self.track_width = scene.track_width.copy()
        self.limit = scene.wheel_speed_limit.copy()
        idx = scene.actuator_ids
        # wheels = v k_v + omega k_w, per robot: k_v = (1/r, 1/r), k_w = (-W/2r, +W/2r).
        r = self.wheel_radius[:, None]
        self._k_v = np.broadcast_to(1.0 / r, self.limit.shape).copy()
        self._k_w = np.array([-0.5, 0.5]) * self.track_width[:, None] / r
        self._lim_min = float(self.limit.min(initial=np.inf))
        self._kv_list, self._kw_list = self._k_v.tolist(), self._k_w.tolist()
        self._limit_list = self.limit.tolist()
        self._n = len(self.limit)
        ctrl = scene.data.ctrl
        # Usual case: the wheel actuators are ctrl[0:2R] as (left, right) pairs: one view.
        if np.array_equal(idx.ravel(), np.arange(idx.size)):
            self._ctrl, self._ctrl_idx = ctrl[: idx.size].reshape(self.limit.shape), ...
            self._ctrl_flat: np.ndarray | None = ctrl[: idx.size]
        else:
            self._ctrl, self._ctrl_idx = ctrl, idx
            self._ctrl_flat = None

    def wheel_speeds(self, v: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Clipped (left, right) wheel speeds [rad/s], shape (R, 2), for v [m/s], omega [rad/s].

        Raises:
            ValueError: if a command is not finite (a NaN must never reach the physics).
        """
        return np.array(self._wheel_speeds(v, omega)).reshape(self.limit.shape)

    def _wheel_speeds(
        self, v: Sequence[float] | np.ndarray, omega: Sequence[float] | np.ndarray
    ) -> list[float]:
        """`wheel_speeds` as a flat list (left0, right0, left1, ...), in plain floats: per
        element the same IEEE products and sums as numpy's, a few µs cheaper per period."""
        v, omega = _floats(v), _floats(omega)
        if len(v) != self._n or len(omega) != len(v):
            raise ValueError(f"expected v and omega of shape ({self._n},)")
        out: list[float] = []
        for i, (vi, wi) in enumerate(zip(v, omega, strict=True)):
            (kvl, kvr), (kwl, kwr) = self._kv_list[i], self._kw_list[i]
            left, right = vi * kvl + wi * kwl, vi * kvr + wi * kwr
            if not max(abs(left), abs(right)) <= self._lim_min:
                # Saturated, or NaN (which fails every comparison).
                if not (math.isfinite(left) and math.isfinite(right)):
                    raise ValueError(f"non-finite wheel command: v={v}, omega={omega}")
                lim_l, lim_r = self._limit_list[i]
                scale = max(abs(left) / lim_l, abs(right) / lim_r, 1.0)  # > 1: a wheel saturates
                left, right = left / scale, right / scale
            out += (left, right)
        return out

    def write(self, v: Sequence[float] | np.ndarray, omega: Sequence[float] | np.ndarray) -> None:
        """Write the wheel commands for forward speeds v (R,) [m/s] and yaw rates omega (R,)
        [rad/s] into `data.ctrl`: the values of `wheel_speeds`, without building its array.

        Raises:
            ValueError: as `wheel_speeds`.
        """
        wheels = self._wheel_speeds(v, omega)
        if self._ctrl_flat is not None:
            self._ctrl_flat[:] = wheels  # list -> float64: the same values as via an array
        else:
            self._ctrl[self._ctrl_idx] = np.array(wheels).reshape(self.limit.shape)
