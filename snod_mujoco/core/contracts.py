"""The contracts between the world and the controllers: types only, importing nothing of
`world/`, `control/` or `sim/`, so either side depends on this module and not on the other.

- `Observations`: what every robot senses at one control instant (a perception,
  `snod_mujoco.perception`, fills it from the sensors' readings; the controllers read it).
"""

from __future__ import annotations

from typing import NamedTuple

Pair = tuple[float, float]


class Observations(NamedTuple):
    """What every robot senses at one control instant (world frame unless stated).

    R robots, M humans; robot i's own quantities are element i, pair quantities row i. A field
    that nobody reads (the controller's `reads`, `perception.base`) may be None: not computed.

    Attributes:
        time: `data.time` of the observation [s].
        position: [R][2] own position (wheel-axle midpoint) [m].
        heading: [R] own yaw, CCW from +x [rad].
        speed: [R] signed forward speed (velocimeter x, robot frame) [m/s].
        yaw_rate: [R] gyro z [rad/s] (CCW positive; the world yaw rate on flat floor).
        goal: [R][2] own goal [m] (known, not sensed).
        human_position: [M][2] sensed human positions [m] (the oracle: every human, exactly).
        human_rel: [R][M] (x ahead, y left) of each human in each robot's frame [m].
        rho: [R][M] centre-to-centre distance [m].
        rho_surface: [R][M] surface-to-surface distance of the two vertical cylinders
            (rho - robot_radius - human_radius) [m]; < 0 means overlap.
        eta: [R][M] bearing of each human in the robot frame (0 ahead, + left) [rad].
        eta_h: [R][M] wrap(human_heading - atan2(p_robot - p_human)) [rad]; NaN if unknown.
        human_heading: [M] estimated human heading [rad]; NaN if unknown.
        human_heading_known: [M] False until a human has been seen moving.
        human_velocity: [M] (vx, vy) estimated human velocity [m/s] (zero at first).
        robot_rel: [R][R] (x, y) of robot k in robot i's frame [m]; (NaN, NaN) for k = i.
        robot_dist: [R][R] centre-to-centre distances [m]; NaN for k = i.
        robot_bearing: [R][R] bearing of robot k in robot i's frame [rad]; NaN for k = i.
        radius: [R] own footprint radius [m] (known from the robot description, not sensed).
    """

    time: float
    position: list[list[float]]
    heading: list[float]
    speed: list[float]
    yaw_rate: list[float]
    goal: list[list[float]]
    human_position: list[list[float]]
    human_rel: list[list[Pair]]
    rho: list[list[float]]
    rho_surface: list[list[float]]
    eta: list[list[float]]
    eta_h: list[list[float]]
    human_heading: list[float]
    human_heading_known: list[bool]
    human_velocity: list[Pair]
    robot_rel: list[list[Pair]]
    robot_dist: list[list[float]]
    robot_bearing: list[list[float]]
    radius: list[float]
