"""Per-robot observations from MuJoCo sensors only (never qpos / xpos ground truth).

Sensors read (all on sites, defined in the MJCF files): for each robot, `framepos`,
`framequat`, `velocimeter` and `gyro` on its base site (wheel-axle midpoint); for each human,
`framepos` on its base site (on the floor under its centre). Relative geometry is computed
from these in numpy, for all robots at once.

Conventions (DESIGN.md section 3): angles counter-clockwise positive; bearings, headings and
`eta_h` are in (-pi, pi] (numpy.angle).
- `eta`: bearing of the human in the robot frame, 0 = straight ahead, + = to the left.
- `eta_h = wrap(human_heading - atan2(p_robot - p_human))`: the angle from the human->robot
  line to the human's heading; 0 when the human walks straight at the robot, > 0 when it veers
  to its own left (CCW).
- The human's heading and velocity are estimated from successive sensed positions (finite
  difference over the interval between two `observe` calls). While a human moves slower than
  `min_speed` the last heading estimate is kept; before any estimate exists the heading is
  unknown: `human_heading` and `eta_h` are NaN and `human_heading_known` is False.

Two forms of the same data: `Sensing.observe_batch` returns one `Observations` with arrays over
robots (R, ...), cheapest for a vectorised controller; `Sensing.observe` returns the contract's
list of per-robot `RobotObservation` (rows of the batch; each costs a few µs more).

Note: MuJoCo computes sensors at the start of `mj_step`, so after a step `sensordata` describes
the state one physics step before `data.time` (true of every MuJoCo sensor; 2 ms by default).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

import numpy as np

if TYPE_CHECKING:
    import mujoco

    from snod_mujoco.scene import Scene


_T = TypeVar("_T")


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


@dataclass(frozen=True)
class Observations:
    """All robots' observations at once: the fields of RobotObservation with a leading robot
    axis (R) on the per-robot ones. `human_position`, `human_heading`, `human_heading_known`
    and `human_velocity` are shared, (M, ...); `robot_heading` is `heading`.

    Attributes:
        time [s]; position (R, 2) [m]; heading, speed, yaw_rate (R,) [rad], [m/s], [rad/s];
        goal (R, 2) [m]; human_position (M, 2) [m]; human_rel (R, M, 2) [m]; rho, rho_surface,
        eta, eta_h (R, M) [m], [rad]; human_heading (M,) [rad]; human_heading_known (M,);
        human_velocity (M, 2) [m/s]; robot_rel (R, R, 2) [m]; robot_dist, robot_bearing
        (R, R) [m], [rad] (NaN on the diagonal).
    """

    time: float
    position: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    yaw_rate: np.ndarray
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

    def robot(self, i: int) -> RobotObservation:
        """The observation of robot i (views of the batch arrays)."""
        return _fast(
            RobotObservation,
            {
                "time": self.time,
                "position": self.position[i],
                "heading": float(self.heading[i]),
                "speed": float(self.speed[i]),
                "yaw_rate": float(self.yaw_rate[i]),
                "goal": self.goal[i],
                "human_position": self.human_position,
                "human_rel": self.human_rel[i],
                "rho": self.rho[i],
                "rho_surface": self.rho_surface[i],
                "eta": self.eta[i],
                "eta_h": self.eta_h[i],
                "human_heading": self.human_heading,
                "human_heading_known": self.human_heading_known,
                "human_velocity": self.human_velocity,
                "robot_rel": self.robot_rel[i],
                "robot_dist": self.robot_dist[i],
                "robot_bearing": self.robot_bearing[i],
                "robot_heading": self.heading,
            },
        )

    def split(self) -> list[RobotObservation]:
        """One RobotObservation per robot, in robot order."""
        return [self.robot(i) for i in range(len(self.heading))]


def _fast(cls: type[_T], fields: dict) -> _T:
    """Build a frozen dataclass instance from its complete field dict, bypassing __init__.

    The generated frozen __init__ sets each field through object.__setattr__ (~4 µs for 19
    fields); observations are built for every robot at the control rate, so they fill __dict__
    directly (~0.5 µs). The result has the same fields as one built normally and is frozen.
    """
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj


class Sensing:
    """Turns `data.sensordata` into observations; keeps the human position history.

    Args:
        scene: the scene (sensor addresses, radii, goals).
        min_speed: below this sensed human speed [m/s] the heading estimate is not updated.

    Planar geometry is done with complex numbers (x + iy) so that one numpy operation covers
    all robot-robot and robot-human pairs.
    """

    def __init__(self, scene: Scene, min_speed: float = 0.05) -> None:
        n_r, n_h = scene.n_robots, scene.n_humans
        self._n_r, self._n_h = n_r, n_h
        # One gather from sensordata: [x, y of each robot, then of each human | x, y of each
        # robot's forward axis | forward speeds | yaw rates]. Interleaved x, y reads as x + iy.
        pos = np.concatenate((scene.robot_pos_adr, scene.human_pos_adr))
        ax = scene.robot_xaxis_adr
        self._idx = np.concatenate(
            (
                np.stack((pos, pos + 1), axis=-1).ravel(),
                np.stack((ax, ax + 1), axis=-1).ravel(),
                scene.robot_vel_adr,
                scene.robot_gyro_adr + 2,
            )
        ).astype(np.intp)
        self._goals = scene.goals
        self._r_sum = scene.robot_radius + scene.human_radius
        self._min_speed = float(min_speed)
        # NaN on the robot-robot diagonal (self entries), 0 elsewhere and for humans.
        self._self_nan = np.zeros((n_r, n_r + n_h), dtype=complex)
        self._self_nan[np.arange(n_r), np.arange(n_r)] = complex(np.nan, np.nan)
        self._all_known = np.ones(n_h, dtype=bool)
        self._data: mujoco.MjData | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the human position history (e.g. after resetting the data)."""
        self._prev_t: float | None = None
        self._prev_h = np.zeros(self._n_h, dtype=complex)
        # Conjugate of each human's last velocity while moving (NaN while unknown).
        self._h_dir_conj = np.full(self._n_h, np.nan, dtype=complex)
        self._h_heading = np.full(self._n_h, np.nan)
        self._h_known = np.zeros(self._n_h, dtype=bool)
        self._h_vel = np.zeros((self._n_h, 2))

    def observe(self, data: mujoco.MjData) -> list[RobotObservation]:
        """Observations of every robot at `data.time`, in robot order."""
        return self.observe_batch(data).split()

    def observe_batch(self, data: mujoco.MjData) -> Observations:
        """Observations of all robots at `data.time`, as arrays over robots."""
        n_r, n_p = self._n_r, self._n_r + self._n_h
        t = float(data.time)
        if data is not self._data:  # cache the sensordata view of this data
            self._data, self._sd = data, data.sensordata
        g = self._sd[self._idx]
        xy = g[: 2 * n_p]
        pts = xy.view(np.complex128)  # (R+M,) robots then humans, world frame
        e = g[2 * n_p : 2 * (n_p + n_r)].view(np.complex128)  # forward axis, cos h + i sin h
        h = pts[n_r:]

        # Human velocity and heading estimates from the previous observation.
        if self._prev_t is not None and t > self._prev_t and self._n_h:
            vel = (h - self._prev_h) / (t - self._prev_t)
            sp = np.abs(vel)
            # Only the direction of conj(vel) matters (eta_h is an angle): no normalisation.
            if float(sp.min()) > self._min_speed:  # the usual case: everybody walking
                self._h_dir_conj = np.conjugate(vel)
                self._h_heading = np.arctan2(vel.imag, vel.real)
                self._h_known = self._all_known
            else:
                moving = sp > self._min_speed
                if moving.any():
                    self._h_dir_conj = np.where(moving, np.conjugate(vel), self._h_dir_conj)
                    heading = np.arctan2(vel.imag, vel.real)
                    self._h_heading = np.where(moving, heading, self._h_heading)
                    self._h_known = ~np.isnan(self._h_heading)
            self._h_vel = vel.view(np.float64).reshape(-1, 2)
        self._prev_t, self._prev_h = t, h

        # (R, R+M): other minus self, world frame; NaN on the self entries, which propagates
        # to every robot-robot quantity derived from d.
        d = pts - pts[:n_r, None] + self._self_nan
        dist = np.abs(d)  # rotation-invariant
        # Rotate into each robot's frame (e normalised: the axis may tilt slightly off the floor).
        rel = d * (np.conjugate(e) / np.abs(e))[:, None]
        bearing = np.arctan2(rel.imag, rel.real)
        rel_xy = rel.view(np.float64).reshape(n_r, n_p, 2)  # (x, y) in the robot frame
        # eta_h = angle(u_h) - angle(-d), with u_h the human's unit heading vector:
        # conj(u_h) * d has angle angle(d) - angle(u_h) = pi - eta_h, hence the sign flip on x.
        q = d[:, n_r:] * self._h_dir_conj
        rho = dist[:, n_r:]
        rest = g[2 * (n_p + n_r) :]
        return _fast(
            Observations,
            {
                "time": t,
                "position": xy[: 2 * n_r].reshape(n_r, 2),
                "heading": np.arctan2(e.imag, e.real),
                "speed": rest[:n_r],
                "yaw_rate": rest[n_r:],
                "goal": self._goals,
                "human_position": xy[2 * n_r :].reshape(-1, 2),
                "human_rel": rel_xy[:, n_r:],
                "rho": rho,
                "rho_surface": rho - self._r_sum,
                "eta": bearing[:, n_r:],
                "eta_h": np.arctan2(q.imag, -q.real),
                "human_heading": self._h_heading,
                "human_heading_known": self._h_known,
                "human_velocity": self._h_vel,
                "robot_rel": rel_xy[:, :n_r],
                "robot_dist": dist[:, :n_r],
                "robot_bearing": bearing[:, :n_r],
            },
        )
