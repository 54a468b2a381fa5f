"""From observations to the inputs of multi-agent S-NOD: attention, human proxy, evidence and the
speed law's factor (the controllers' shared perception-to-opinion map, `InputParams`; the
adjacency is the network's, `control.network`).

Per robot i, over its movers j (every human, and every other robot with weight robot_weight),
with risk_j and side_j from their closest point of approach (`control.risk`):

    risk_i  = max_j w_j risk_j                                  collision risk, in [0, 1]
    u_i     = u0 + att_gain * risk_i                            attention (u0 < d / a_self: quiet)
    b_i     = side_gain * clip(sum_j (w_j risk_j)^2 side_j, +-1)  evidence: go where there is room
    h_i     = human_gain * r* * clip(tan eta_h,j*, +-proxy_max)  proxy of the riskiest human j*
                                                                (paper sec. IV-B; off by default)
    speed_i = speed.speed_factor(movers)                        the shared speed law,
                                                                capped by the walls (wall_cap)

w_j = 1 for humans, robot_weight for robots. Walls and obstacles (`obs.obstacles`) enter
twice: each lane's side clearance is capped by the room they leave it (`risk.lane_room`), and
the speed never drives into them (`speed.wall_cap`). The square on the evidence keeps far, low-risk
movers from nudging an opinion that sits near its ultrasensitive point (docs/design.md).

A robot parked at its goal is judged standing (speed 0, lanes beside its heading) and from
humans only: its teammates see it standing and steer around it, and one may be about to park
next to it.

Signs: positive z, eta, eta_h, side are counter-clockwise, i.e. "left", for robots and humans
alike. A human veering to its own left (eta_h > 0) pushes the robot to its left: both swerve the
same way. Another robot is a mover with the velocity it reports (its own speed and heading
sensors, shared over the network the opinions travel on).

Plain Python floats, as the observations are: with a few robots and humans, numpy's per-call
overhead would cost more than the arithmetic (this runs at the control rate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from snod_mujoco.control.backoff import BackOffBudget
from snod_mujoco.control.risk import GAP_CAP, KEEP_RIGHT, lane_room, mover_risk
from snod_mujoco.control.speed import SpeedParams, speed_factor, wall_cap
from snod_mujoco.core.contracts import Observations
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.task.goal import TaskStatus
from snod_mujoco.task.params import TaskParams


@dataclass(frozen=True)
class InputParams:
    """The perception-to-opinion map: attention from the risk of every mover's closest point of
    approach (`control.risk`: how soon, and how close, it would pass the robot on its heading),
    the evidence toward the side with more room, and the paper's human-heading proxy."""

    # Attention u = u0 + att_gain * risk.
    u0: float = param(
        0.7, ge=0, doc="basal attention, below u* = d / a_self so that a robot alone never spikes"
    )
    att_gain: float = param(
        0.7, ge=0, doc="attention u = u0 + att_gain * risk of the riskiest mover"
    )
    att_time: float = param(
        4.0,
        gt=0,
        unit="s",
        doc="time to the closest approach at which the risk's time factor is 1/2",
    )
    att_power: float = param(4.0, gt=0, le=64, doc="Hill exponent of the risk's time factor")
    att_gap: float = param(
        0.5,
        gt=0,
        unit="m",
        doc="gap at the closest approach at which the risk's miss factor is 1/2",
    )
    robot_weight: float = param(
        1.0, ge=0, le=1, doc="weight of other robots as movers (0: ignored)"
    )
    # A robot's att_gap: teammates drive in formation and park beside each other, closer than
    # the room a human is given.
    robot_gap: float = param(0.3, gt=0, unit="m", doc="att_gap for other robots")
    human_gain: float = param(
        0.0,
        ge=0,
        doc="weight of the paper's human-opinion proxy h (tan of the riskiest human's heading "
        "angle); 0: off",
    )
    proxy_max: float = param(2.0, gt=0, doc="bound on the proxy's |tan eta_h|")
    side_gain: float = param(2.0, ge=0, doc="evidence b toward the side with more room")
    side_shift: float = param(
        0.8, gt=0, le=10, unit="m", doc="lateral shift of the two lanes the side is judged on"
    )

    def __post_init__(self) -> None:
        check_ranges(self)

    def attention(self, risk: float) -> float:
        """The attention u of a robot whose riskiest mover has this risk (in [0, 1])."""
        return self.u0 + self.att_gain * risk

    @property
    def risk_attention(self) -> float | None:
        """The attention at which a robot counts as at risk in the social metrics (None: no
        attention gain, no risk to see): its riskiest mover's risk reaches 1/(1 + 2^att_power)
        (1/17: a collision course 2 att_time away, or a pass with a gap of 2 att_gap, where the
        robot starts to attend; decisions come well below u*, docs/design.md, metrics)."""
        if self.att_gain > 0:
            return self.u0 + self.att_gain / (1.0 + 2.0**self.att_power)
        return None


class OpinionInputs(NamedTuple):
    """The inputs of eq. (5) for R robots over one control period (plain floats)."""

    u: list[float]  # attention (R,)
    h: list[float]  # human opinion proxy inside the coupling sum (R,)
    b: list[float]  # evidence (R,)
    speed: list[float]  # speed factor (R,), x cruise_speed (`speed.speed_factor`)


def opinion_inputs(
    obs: Observations,
    p: InputParams,
    law: SpeedParams,
    task: TaskParams,
    status: TaskStatus,
    aim: list[float] | None = None,
    backoff: BackOffBudget | None = None,
) -> OpinionInputs:
    """Attention, proxy, evidence and speed factor of every robot from its observations, with
    the speed law `law`, the task's cruise speed and the task's decisions of this period
    (`status`: distance to the goal, parked). A parked robot (`task.GoalTask`: at its goal since
    an earlier period) is judged standing still where it is, its lanes to either side of its
    heading: what threatens it is a mover that will walk into it."""
    n = len(obs.heading)
    u, h, b, speed_f = [0.0] * n, [0.0] * n, [0.0] * n, [1.0] * n  # u: set for every robot
    pos, heading, speed, radius = obs.position, obs.heading, obs.speed, obs.radius
    goals, distance, parked = obs.goal, status.distance, status.parked
    all_humans, all_vel, eta_h = obs.human_position, obs.human_velocity, obs.eta_h
    walls = obs.obstacles  # None: nobody asked (a controller that ignores walls)
    # Named once (no *args tuple per call: mover_risk runs ~10 times a period for a team).
    att_time, att_power, att_gap = p.att_time, p.att_power, p.att_gap
    robot_gap, shift = p.robot_gap, p.side_shift
    robots_move = p.robot_weight > 0.0 and n > 1
    if robots_move:
        v = [(sp * math.cos(th), sp * math.sin(th)) for sp, th in zip(speed, heading, strict=True)]
    for i in range(n):
        xi, yi = pos[i]
        th, cruise = heading[i], task.cruise_speed
        dist = distance[i]
        standing = parked[i]
        if standing:
            tg, t_goal = th, 0.0  # it stands: its "goal line" is its heading
        else:
            # The lanes run along the heading it aims by (`control.route`), else the goal's.
            tg = math.atan2(goals[i][1] - yi, goals[i][0] - xi) if aim is None else aim[i]
            t_goal = dist / cruise  # [s] to the goal, where the robot will stop
        worst, worst_j, evidence = 0.0, -1, 0.0
        movers = []
        seen = walls[i] if walls is not None else None
        # The room the walls leave each lane, over the way to the goal (or the attention
        # horizon, whichever is nearer); GAP_CAP each in the open.
        left_room = right_room = GAP_CAP
        if seen:
            reach = cruise * (t_goal if t_goal < att_time else att_time)
            left_room, right_room = lane_room(xi, yi, tg, shift, reach, radius[i], seen)
        # Sum of the radii of robot i and each human [m], from the sensed centre and surface
        # distances.
        r_sum = obs.radius_sums(i)
        humans, h_vel = all_humans[i], all_vel[i]  # the humans robot i perceives
        for j, (x, y) in enumerate(humans):
            vx, vy = h_vel[j]
            rx, ry = x - xi, y - yi
            m = mover_risk(
                rx,
                ry,
                vx,
                vy,
                r_sum[j],
                th,
                tg,
                cruise,
                att_time,
                att_power,
                att_gap,
                shift,
                t_goal,
                left_room,
                right_room,
                KEEP_RIGHT,
            )
            evidence += m.risk * m.risk * m.side
            movers.append((rx, ry, vx, vy, r_sum[j]))
            if m.risk > worst:
                worst, worst_j = m.risk, j
        riskiest_human = worst
        # A parked robot gives way to humans only: a teammate sees it standing and steers
        # around it, and may be about to park beside it.
        if robots_move and not standing:
            for k in range(n):
                if k == i:
                    continue
                x, y = pos[k]
                vx, vy = v[k]
                r_ik = radius[i] + radius[k]
                m = mover_risk(
                    x - xi,
                    y - yi,
                    vx,
                    vy,
                    r_ik,
                    th,
                    tg,
                    cruise,
                    att_time,
                    att_power,
                    robot_gap,
                    shift,
                    t_goal,
                    left_room,
                    right_room,
                )
                w = p.robot_weight * m.risk
                evidence += w * w * m.side
                movers.append((x - xi, y - yi, vx, vy, r_ik))
                if w > worst:  # max(worst, w)
                    worst = w
        if law.speed_horizon > 0.0:
            speed_f[i] = speed_factor(
                movers,
                th,
                cruise,
                law.top_speed,
                law.speed_horizon,
                len(humans),
                law.reverse_factor if backoff is None or backoff.allowed(i) else 0.0,
                law.reverse_gap,
                law.speed_gap,
            )
            if backoff is not None:  # negative here: backing off from a human
                backoff.record(i, speed_f[i] < 0.0)
        if seen:
            speed_f[i] = wall_cap(speed_f[i], xi, yi, th, radius[i], seen, cruise, law)
        u[i] = p.attention(worst)
        b[i] = p.side_gain * min(max(evidence, -1.0), 1.0)
        # The heading of a human not yet seen moving is unknown (NaN): no proxy then.
        if worst_j >= 0 and not math.isnan(eta_h[i][worst_j]):
            proxy = min(max(math.tan(eta_h[i][worst_j]), -p.proxy_max), p.proxy_max)
            h[i] = p.human_gain * riskiest_human * proxy
    return OpinionInputs(u, h, b, speed_f)
