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
        # wheels = v k_v + omega k_w, with k_v = (1/r, 1/r) and k_w = (-W/2r, +W/2r).
        self._k_v = np.full(2, 1.0 / self.wheel_radius)
        self._k_w = np.array([-0.5, 0.5]) * self.track_width / self.wheel_radius
        self._lim_min = float(self.limit.min())
        self._data: mujoco.MjData | None = None

    def wheel_speeds(self, v: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Clipped (left, right) wheel speeds [rad/s], shape (R, 2), for v [m/s], omega [rad/s].

        Raises:
            ValueError: if a command is not finite (a NaN must never reach the physics).
        """
        wheels = np.multiply.outer(v, self._k_v) + np.multiply.outer(omega, self._k_w)
        if wheels.shape != self.limit.shape:
            raise ValueError(f"expected v and omega of shape ({len(self.limit)},)")
        if not float(np.abs(wheels).max(initial=0.0)) <= self._lim_min:
            # Saturated somewhere, or NaN (which fails every comparison).
            if not np.isfinite(wheels).all():
                raise ValueError(f"non-finite wheel command: v={v}, omega={omega}")
            excess = np.abs(wheels) / self.limit  # > 1 where a wheel saturates
            wheels /= np.maximum(excess.max(axis=1, keepdims=True), 1.0)
        return wheels

    def apply(self, data: mujoco.MjData, v: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Write the wheel commands for forward speeds v (R,) [m/s] and yaw rates omega (R,)
        [rad/s] into `data.ctrl`; returns the (R, 2) wheel speeds written [rad/s]."""
        wheels = self.wheel_speeds(v, omega)
        if data is not self._data:  # cache the ctrl view of this data
            self._data = data
            # Usual case: the wheel actuators are ctrl[0:2R] as (left, right) pairs.
            if np.array_equal(self._idx, np.arange(len(self._idx))):
                self._ctrl = data.ctrl[: len(self._idx)].reshape(self.limit.shape)
                self._ctrl_idx = ...
            else:
                self._ctrl = data.ctrl
                self._ctrl_idx = self._idx.reshape(self.limit.shape)
        self._ctrl[self._ctrl_idx] = wheels
        return wheels
