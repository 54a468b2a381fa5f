"""The steering and speed law every controller shares: the opinion steers, the speed law and
the goal approach set the speed. Its gains are `SteeringParams`; the speeds and radii are the
task's (`task.TaskParams`), and so are the decisions it acts on (`task.GoalTask`: arrived,
on alert).

    omega_i = -k_theta wrap(theta_i - theta_goal,i) + k_z z_i
    v_i     = cruise_speed s_i g_i

The opinion term is positive feedback that overrides goal regulation up to a heading error of
k_z |z_i| / k_theta; no other term steers away from movers. s_i is the speed law's factor
(`control.speed.speed_factor`: yield to a crossing human, speed away from one closing from
behind, back off from one walking into the robot). Within `approach_radius` of the goal,
g_i = max(dist / approach_radius, 1/4) max(cos(heading error), 0): the robot slows down and turns
on the spot toward a goal beside or behind it, where a constant speed would circle it (0.8 m/s at
a yaw rate of k_theta pi / 2 orbits 0.36 m from the goal, outside the 0.3 m tolerance); else 1.
A robot that has arrived (within `goal_tolerance` of its goal now, `task.GoalTask`) stops there.
A robot on alert (its attention above that of `alert_risk`) is not slowed by the approach,
which would make it a sitting target; a parked one on alert is steered by its opinion alone
(k_z z_i, at the speed law's speed): it leaves its goal to let a human by, then comes back.

Walls and obstacles the robot perceives limit the turn, never its sign: where the heading
omega_i would reach in `turn_lookahead` has less free travel than the present one
(`core.segments.free_distance`) and less than `turn_clearance`, omega_i is scaled down in
proportion, to 0 at a heading that would touch. So the opinion still chooses the side, but
does not turn the robot into a wall it sees; turning away is never limited.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.geometry import wrap_angle
from snod_mujoco.core.segments import Segment, free_distance
from snod_mujoco.task.params import TaskParams

APPROACH_FLOOR = 0.25  # least speed factor of the goal approach, so a robot still arrives


@dataclass(frozen=True)
class SteeringParams:
    """The steering gains: the opinion steers, goal regulation brings the robot back."""

    # Physical ranges: a wheeled robot (the wheels' limits cap the rest).
    k_theta: float = param(
        1.4, ge=0, le=100, unit="1/s", doc="heading regulation gain toward the goal"
    )
    k_z: float = param(
        2.5,
        ge=0,
        le=100,
        unit="rad/s",
        doc="steering gain of the opinion: omega = -k_theta * error + k_z * z",
    )

    turn_lookahead: float = param(
        0.5,
        ge=0,
        le=10,
        unit="s",
        doc="a turn is judged by the heading it reaches in this time (0: walls never limit it)",
    )
    turn_clearance: float = param(
        0.6,
        gt=0,
        le=10,
        unit="m",
        doc="a turn toward a wall or obstacle is limited once the heading it reaches has less "
        "free travel than this",
    )
    route_lookahead: float = param(
        2.0,
        ge=0,
        le=50,
        unit="m",
        doc="the goal's heading is kept while this much of the way along it is free, else the "
        "free heading nearest it is aimed at (control.route; 0: always the goal's heading)",
    )
    route_margin: float = param(
        0.1, ge=0, le=2, unit="m", doc="the footprint grows by this when the way is judged free"
    )
    route_step: float = param(
        5.0, gt=0, le=90, unit="deg", doc="headings tried either side of the goal's, this apart"
    )

    def __post_init__(self) -> None:
        check_ranges(self)


def wall_turn(
    omega: float,
    x: float,
    y: float,
    heading: float,
    radius: float,
    obstacles: list[Segment],
    p: SteeringParams,
) -> float:
    """The yaw rate `omega` [rad/s] limited by the static edges `obstacles` (module
    docstring), for a robot of footprint `radius` [m] at (x, y) [m] heading `heading`."""
    if omega == 0.0 or p.turn_lookahead == 0.0:
        return omega
    clear = p.turn_clearance
    turned = free_distance(x, y, heading + omega * p.turn_lookahead, radius, obstacles, clear)
    if turned >= clear:
        return omega
    now = free_distance(x, y, heading, radius, obstacles, clear)
    if turned >= now:  # turning away, or along
        return omega
    return omega * turned / clear


def steer(
    z: list[float],
    speed_factor: list[float],
    position: list[list[float]],
    heading: list[float],
    goals: list[list[float]],
    distance: list[float],
    arrived: list[bool],
    p: SteeringParams,
    task: TaskParams,
    alert: list[bool] | None = None,
    obstacles: list[list[Segment]] | None = None,
    robot_radius: list[float] | None = None,
    aim: list[float] | None = None,
) -> tuple[list[float], list[float]]:
    """Forward speeds v [m/s] and yaw rates omega [rad/s] of R robots.

    Args:
        z: opinions (R,); speed_factor: the speed law's factor s_i (R,), x cruise_speed;
        position: (R, 2) [m];
        heading: (R,) [rad]; goals: (R, 2) [m].
        distance: (R,) to the goal [m]; arrived: (R,) within the goal tolerance now (the
            task's decisions, `task.TaskStatus`).
        p: the steering gains; task: the cruise speed and approach radius.
        alert: robots on alert (R,, `task.GoalTask.alert`); None: none.
        obstacles: the static edges each robot perceives (R,, `Observations.obstacles`) and
            robot_radius its footprint radius (R,) [m]; None: no walls limit the turns.
        aim: the heading each robot aims for its goal by (R,) [rad] (`control.route`); None:
            the goal's bearing.
    """
    n = len(z)
    v, omega = [0.0] * n, [0.0] * n
    cruise, radius = task.cruise_speed, task.approach_radius
    for i in range(n):
        dx, dy = goals[i][0] - position[i][0], goals[i][1] - position[i][1]
        dist = distance[i]
        threat = alert is not None and alert[i]
        if arrived[i]:
            if threat:  # threatened where it stands: the opinion steers it aside
                omega[i] = p.k_z * z[i]
                v[i] = cruise * speed_factor[i]
                if obstacles is not None and obstacles[i] and robot_radius is not None:
                    x, y = position[i]
                    omega[i] = wall_turn(
                        omega[i], x, y, heading[i], robot_radius[i], obstacles[i], p
                    )
            continue  # else parked
        error = wrap_angle(heading[i] - (math.atan2(dy, dx) if aim is None else aim[i]))
        omega[i] = p.k_z * z[i] - p.k_theta * error
        if obstacles is not None and obstacles[i] and robot_radius is not None:
            x, y = position[i]
            omega[i] = wall_turn(omega[i], x, y, heading[i], robot_radius[i], obstacles[i], p)
        speed = cruise * speed_factor[i]
        if dist < radius and not threat:
            speed *= max(dist / radius, APPROACH_FLOOR) * max(math.cos(error), 0.0)
        v[i] = speed
    return v, omega
