"""Per-robot observations from MuJoCo sensors only (never qpos / xpos ground truth).

Sensors read (all on sites, defined in the MJCF files): for each robot, `framepos`,
`framequat`, `velocimeter` and `gyro` on its base site (wheel-axle midpoint); for each human,
`framepos` on its base site (on the floor under its centre). Relative geometry is computed
from these in numpy, for all robots at once.

Conventions (DESIGN.md section 3): angles counter-clockwise positive, wrapped to [-pi, pi).
- `eta`: bearing of the human in the robot frame, 0 = straight ahead, + = to the left.
- `eta_h = wrap(human_heading - atan2(p_robot - p_human))`: the angle from the human->robot
  line to the human's heading; 0 when the human walks straight at the robot, > 0 when it veers
  to its own left (CCW).
- The human's heading and velocity are estimated from successive sensed positions (finite
  difference over the interval between two `observe` calls). While a human moves slower than
  `min_speed` the last heading estimate is kept; before any estimate exists the heading is
  unknown: `human_heading` and `eta_h` are NaN and `human_heading_known` is False.

Note: MuJoCo computes sensors at the start of `mj_step`, so after a step `sensordata` describes
the state one physics step before `data.time` (true of every MuJoCo sensor; 2 ms by default).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import mujoco

    from snod_mujoco.scene import Scene


def wrap_angle(a: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [-pi, pi) [rad]."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class RobotObservation:
    """What robot i senses at one control instant (world frame unless stated).

    Attributes:
        time: `data.time` of the observation [s].
        position: (2,) own position (wheel-axle midpoint) [m].
        heading: own yaw, CCW from +x [rad].
        speed: signed forward speed (velocimeter x, robot frame) [m/s].
        yaw_rate: gyro z [rad/s] (CCW positive; equals the world yaw rate on flat floor).
        goal: (2,) own goal [m] (known, not sensed).
        human_position: (M, 2) sensed human positions [m].
        human_rel: (M, 2) human position in the robot frame (x ahead, y left) [m].
        rho: (M,) centre-to-centre distance [m].
        rho_surface: (M,) surface-to-surface distance of the two vertical cylinders
            (rho - robot_radius - human_radius) [m]; < 0 means overlap.
        eta: (M,) bearing of each human in the robot frame (0 ahead, + left) [rad].
        eta_h: (M,) wrap(human_heading - atan2(p_robot - p_human)) [rad]; NaN if unknown.
        human_heading: (M,) estimated human heading [rad]; NaN if unknown.
        human_heading_known: (M,) bool, False until a human has been seen moving.
        human_velocity: (M, 2) estimated human velocity [m/s] (zero at the first observation).
        robot_rel: (R, 2) other robots' positions in this robot's frame [m]; own row NaN.
        robot_dist: (R,) centre-to-centre distance to each robot [m]; own entry NaN.
        robot_bearing: (R,) bearing of each robot in this robot's frame [rad]; own entry NaN.
        robot_heading: (R,) every robot's sensed heading [rad] (own entry included).
    """

    time: float
    position: np.ndarray
    heading: float
    speed: float
    yaw_rate: float
    goal: np.ndarray
    human_position: np.ndarray
    human_rel: np.ndarray
    rho: np.ndarray
    rho_surface: np.ndarray
    eta: np.ndarray
    eta_h: np.ndarray
    human_heading: np.ndarray
    human_heading_known: np.ndarray
    human_velocity: np.ndarray
    robot_rel: np.ndarray
    robot_dist: np.ndarray
    robot_bearing: np.ndarray
    robot_heading: np.ndarray


class Sensing:
    """Turns `data.sensordata` into one RobotObservation per robot; keeps human history.

    Args:
        scene: the scene (sensor addresses, radii, goals).
        min_speed: below this sensed human speed [m/s] the heading estimate is not updated.
    """

    def __init__(self, scene: Scene, min_speed: float = 0.05) -> None:
        self._n_r = scene.n_robots
        self._n_h = scene.n_humans
        two = np.arange(2)
        self._pos_idx = (scene.robot_pos_adr[:, None] + two).ravel()
        self._quat_idx = (scene.robot_quat_adr[:, None] + np.arange(4)).ravel()
        self._speed_idx = scene.robot_vel_adr  # velocimeter x: forward speed
        self._yaw_idx = scene.robot_gyro_adr + 2  # gyro z
        self._hpos_idx = (scene.human_pos_adr[:, None] + two).ravel()
        self._goals = scene.goals
        self._r_sum = scene.robot_radius + scene.human_radius
        self._min_speed = float(min_speed)
        self._eye = np.eye(self._n_r, dtype=bool)
        self.reset()

    def reset(self) -> None:
        """Forget the human position history (e.g. after resetting the data)."""
        self._prev_t: float | None = None
        self._prev_h = np.zeros((self._n_h, 2))
        self._h_heading = np.full(self._n_h, np.nan)
        self._h_vel = np.zeros((self._n_h, 2))

    def observe(self, data: mujoco.MjData) -> list[RobotObservation]:
        """Observations of every robot at `data.time`, in robot order."""
        s = data.sensordata
        t = float(data.time)
        p = s[self._pos_idx].reshape(-1, 2)
        q = s[self._quat_idx].reshape(-1, 4)
        w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
        heading = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        speed = s[self._speed_idx]
        yaw_rate = s[self._yaw_idx]
        c, sn = np.cos(heading)[:, None], np.sin(heading)[:, None]

        # Humans: history-based velocity and heading estimates.
        h = s[self._hpos_idx].reshape(-1, 2)
        if self._prev_t is not None and t > self._prev_t:
            vel = (h - self._prev_h) / (t - self._prev_t)
            moving = np.hypot(vel[:, 0], vel[:, 1]) > self._min_speed
            self._h_heading = np.where(moving, np.arctan2(vel[:, 1], vel[:, 0]), self._h_heading)
            self._h_vel = vel
        self._prev_t, self._prev_h = t, h
        dx = h[None, :, 0] - p[:, None, 0]  # (R, M)
        dy = h[None, :, 1] - p[:, None, 1]
        rel = np.stack((c * dx + sn * dy, c * dy - sn * dx), axis=-1)  # (R, M, 2)
        rho = np.hypot(dx, dy)
        eta = np.arctan2(rel[..., 1], rel[..., 0])
        eta_h = wrap_angle(self._h_heading[None, :] - np.arctan2(-dy, -dx))
        known = ~np.isnan(self._h_heading)
        rho_surface = rho - self._r_sum

        # Other robots.
        rx = p[None, :, 0] - p[:, None, 0]  # (R, R): [i, k] = x_k - x_i
        ry = p[None, :, 1] - p[:, None, 1]
        rrel = np.stack((c * rx + sn * ry, c * ry - sn * rx), axis=-1)
        rrel[self._eye] = np.nan
        rdist = np.hypot(rx, ry)
        rdist[self._eye] = np.nan
        rbear = np.arctan2(rrel[..., 1], rrel[..., 0])

        return [
            RobotObservation(
                time=t,
                position=p[i],
                heading=float(heading[i]),
                speed=float(speed[i]),
                yaw_rate=float(yaw_rate[i]),
                goal=self._goals[i],
                human_position=h,
                human_rel=rel[i],
                rho=rho[i],
                rho_surface=rho_surface[i],
                eta=eta[i],
                eta_h=eta_h[i],
                human_heading=self._h_heading,
                human_heading_known=known,
                human_velocity=self._h_vel,
                robot_rel=rrel[i],
                robot_dist=rdist[i],
                robot_bearing=rbear[i],
                robot_heading=heading,
            )
            for i in range(self._n_r)
        ]
