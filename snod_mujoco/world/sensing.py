"""Per-robot observations from MuJoCo sensors only (never qpos / xpos ground truth).

Sensors read (all on sites, defined in the MJCF files and named in each robot's robot.toml): for
each robot, `framepos`, `framexaxis`, `velocimeter` and `gyro` on its base site (wheel-axle
midpoint); for each human, `framepos` on its base site (on the floor under its centre).

Conventions (docs/design.md): angles counter-clockwise positive, bearings and headings in
[-pi, pi] (atan2).
- `eta`: bearing of the human in the robot frame, 0 = straight ahead, + = to the left.
- `eta_h = wrap(human_heading - atan2(p_robot - p_human))`: the angle from the human->robot
  line to the human's heading; 0 when the human walks straight at the robot, > 0 when it veers
  to its own left (CCW).
- The human's heading and velocity are estimated from successive sensed positions (finite
  difference over the interval between two `observe` calls). While a human moves slower than
  `min_speed` the last heading estimate is kept; before any estimate exists the heading is
  unknown: `human_heading` and `eta_h` are NaN and `human_heading_known` is False.

`Sensing.observe()` returns one `core.contracts.Observations`: what every controller sees
(`control` imports that type only, from `core`; it never sees MuJoCo). Its fields are plain
Python floats in nested lists, indexed [robot][human] or [robot][robot]: the geometry of a few
agents is a few dozen multiplications, and in plain floats it costs less than numpy's per-call
overhead at the control rate (the controllers compute in plain floats as well).
`numpy.asarray(obs.rho)` gives an (R, M) array.

Note: MuJoCo computes sensors at the start of `mj_step`, so after a step `sensordata` describes
the state one physics step before `data.time` (true of every MuJoCo sensor; 2 ms by default).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from snod_mujoco.core.contracts import Observations, Pair

if TYPE_CHECKING:
    from snod_mujoco.world.scene import Scene

_NAN = math.nan
_new_tuple = tuple.__new__  # builds a NamedTuple from all its fields, skipping the checks


class Sensing:
    """Turns `scene.data.sensordata` into observations; keeps the human position history.

    Args:
        scene: the scene (sensor addresses, radii, goals).
        min_speed: below this sensed human speed [m/s] the heading estimate is not updated.
    """

    def __init__(self, scene: Scene, min_speed: float = 0.05) -> None:
        n_r, n_h = scene.n_robots, scene.n_humans
        self._n_r, self._n_h = n_r, n_h
        # One gather from sensordata: [x, y of each robot, then of each human | x, y of each
        # robot's forward axis | forward speeds | yaw rates].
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
        self._goals = scene.goals.tolist()
        # Sum of radii of robot i and human j [m].
        self._r_sum = (scene.robot_radius[:, None] + scene.human_radius[None, :]).tolist()
        self._radius = scene.robot_radius.tolist()
        self._min_speed = float(min_speed)
        self._data = scene.data
        self._sd = scene.data.sensordata
        self.reset()

    def reset(self) -> None:
        """Forget the human position history (e.g. after resetting the data)."""
        n_h = self._n_h
        self._prev_t: float | None = None
        self._prev_h: list[Pair] = []
        # Each human's last velocity while moving (None while unknown): its direction is what
        # eta_h needs, so it is not normalised.
        self._h_dir: list[Pair | None] = [None] * n_h
        self._h_heading = [_NAN] * n_h
        self._h_known = [False] * n_h
        self._h_vel: list[Pair] = [(0.0, 0.0)] * n_h

    def _update_humans(self, t: float, humans: list[Pair]) -> None:
        """Velocity and heading estimates of every human from its previous sensed position."""
        if self._prev_t is not None and t > self._prev_t:
            dt = t - self._prev_t
            vel = []
            hypot, atan2, min_speed = math.hypot, math.atan2, self._min_speed
            for j, ((x, y), (px, py)) in enumerate(zip(humans, self._prev_h, strict=True)):
                vx, vy = (x - px) / dt, (y - py) / dt
                vel.append((vx, vy))
                if hypot(vx, vy) > min_speed:
                    self._h_dir[j] = (vx, vy)
                    self._h_heading[j] = atan2(vy, vx)
                    self._h_known[j] = True
            self._h_vel = vel
        self._prev_t, self._prev_h = t, humans

    def observe(self) -> Observations:
        """Observations of all robots at `data.time`."""
        # Plain loops and C-level map/zip rather than comprehensions (each costs a frame): this
        # runs every control period.
        n_r, n_p = self._n_r, self._n_r + self._n_h
        t = float(self._data.time)
        g = self._sd[self._idx].tolist()
        points = list(zip(g[0 : 2 * n_p : 2], g[1 : 2 * n_p : 2], strict=True))
        ex_all, ey_all = g[2 * n_p : 2 * (n_p + n_r) : 2], g[2 * n_p + 1 : 2 * (n_p + n_r) : 2]
        rest = g[2 * (n_p + n_r) :]
        robots, humans = points[:n_r], points[n_r:]
        self._update_humans(t, humans)
        atan2, hypot = math.atan2, math.hypot
        h_dir = self._h_dir

        rel_h, rho, surface, eta, eta_h = [], [], [], [], []
        rel_r, dist_r, bearing_r = [], [], []
        for i, ((xi, yi), ex, ey, r_sum) in enumerate(
            zip(robots, ex_all, ey_all, self._r_sum, strict=True)
        ):
            norm = hypot(ex, ey)  # the axis may tilt slightly off the floor
            cx, cy = ex / norm, ey / norm
            row_rel, row_rho, row_surface, row_eta, row_eta_h = [], [], [], [], []
            for (x, y), r, v in zip(humans, r_sum, h_dir, strict=True):
                dx, dy = x - xi, y - yi
                fx, fy = dx * cx + dy * cy, dy * cx - dx * cy  # into the robot frame
                d = hypot(dx, dy)
                row_rel.append((fx, fy))
                row_rho.append(d)
                row_surface.append(d - r)
                row_eta.append(atan2(fy, fx))
                if v is None:
                    row_eta_h.append(_NAN)
                else:  # the angle of d minus the human's heading is pi - eta_h
                    qx, qy = dx * v[0] + dy * v[1], dy * v[0] - dx * v[1]
                    row_eta_h.append(atan2(qy, -qx))
            rel_h.append(row_rel)
            rho.append(row_rho)
            surface.append(row_surface)
            eta.append(row_eta)
            eta_h.append(row_eta_h)
            row_rel_r, row_dist, row_bearing = [], [], []
            for k, (x, y) in enumerate(robots):
                if k == i:
                    row_rel_r.append((_NAN, _NAN))
                    row_dist.append(_NAN)
                    row_bearing.append(_NAN)
                    continue
                dx, dy = x - xi, y - yi
                fx, fy = dx * cx + dy * cy, dy * cx - dx * cy
                row_rel_r.append((fx, fy))
                row_dist.append(hypot(dx, dy))
                row_bearing.append(atan2(fy, fx))
            rel_r.append(row_rel_r)
            dist_r.append(row_dist)
            bearing_r.append(row_bearing)
        # Every field, in order, straight into the tuple: a third of the cost of the
        # NamedTuple's generated __new__.
        return _new_tuple(
            Observations,
            (
                t,  # time
                list(map(list, robots)),  # position
                list(map(atan2, ey_all, ex_all)),  # heading
                rest[:n_r],  # speed
                rest[n_r:],  # yaw_rate
                self._goals,  # goal
                list(map(list, humans)),  # human_position
                rel_h,  # human_rel
                rho,  # rho
                surface,  # rho_surface
                eta,  # eta
                eta_h,  # eta_h
                self._h_heading.copy(),  # human_heading
                self._h_known.copy(),  # human_heading_known
                self._h_vel.copy(),  # human_velocity
                rel_r,  # robot_rel
                dist_r,  # robot_dist
                bearing_r,  # robot_bearing
                self._radius,  # radius
            ),
        )
