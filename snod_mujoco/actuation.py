"""(v, omega) body commands -> wheel angular-velocity commands in `data.ctrl`.

Differential drive kinematics with the wheel radius r and track width W read from the model:
    left  = (v - omega W / 2) / r,   right = (v + omega W / 2) / r      [rad/s]
Clipping: when either wheel would exceed its actuator's ctrlrange, *both* wheel speeds are
scaled by the same factor, so the commanded curvature omega / v (the path shape) is kept and
only the pace drops. This module writes `data.ctrl` and nothing else.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import mujoco

    from snod_mujoco.scene import Scene


class Actuation:
    """Writes wheel speed commands for every robot.

    Attributes:
        wheel_radius: [m]; track_width: [m]; limit: (R, 2) wheel speed limits [rad/s].
    """

    def __init__(self, scene: Scene) -> None:
        self.wheel_radius = scene.wheel_radius
        self.track_width = scene.track_width
        self.limit = scene.wheel_speed_limit.copy()
        self._idx = scene.actuator_ids.ravel()
        # Contiguous (left, right, left, right, ...) actuators from 0: write one slice.
        n = len(self._idx)
        self._slice = slice(0, n) if np.array_equal(self._idx, np.arange(n)) else self._idx
        self._inv_r = 1.0 / self.wheel_radius
        self._half_w = 0.5 * self.track_width

    def wheel_speeds(self, v: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Clipped (left, right) wheel speeds [rad/s], shape (R, 2), for v [m/s], omega [rad/s].

        Raises:
            ValueError: if a command is not finite (a NaN must never reach the physics).
        """
        v = np.asarray(v, dtype=float)
        omega = np.asarray(omega, dtype=float)
        wheels = np.empty(self.limit.shape)
        wheels[:, 0] = (v - omega * self._half_w) * self._inv_r
        wheels[:, 1] = (v + omega * self._half_w) * self._inv_r
        if not np.isfinite(wheels).all():
            raise ValueError(f"non-finite wheel command from v={v}, omega={omega}")
        excess = np.abs(wheels) / self.limit  # > 1 where a wheel saturates
        scale = np.maximum(excess.max(axis=1, keepdims=True), 1.0)
        wheels /= scale
        return wheels

    def apply(self, data: mujoco.MjData, v: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Write the wheel commands for forward speeds v (R,) [m/s] and yaw rates omega (R,)
        [rad/s] into `data.ctrl`; returns the (R, 2) wheel speeds written [rad/s]."""
        wheels = self.wheel_speeds(v, omega)
        data.ctrl[self._slice] = wheels.ravel()
        return wheels
