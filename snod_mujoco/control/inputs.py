"""From observations to the inputs of multi-agent S-NOD: attention, human proxy, evidence and
the robot-robot adjacency (the controllers' shared perception-to-opinion map).

Per robot i, over its movers j (every human, and every other robot with weight robot_weight),
with risk_j and side_j from their closest point of approach (`control.risk`):

    risk_i  = max_j w_j risk_j                                  collision risk, in [0, 1]
    u_i     = u0 + att_gain * risk_i                            attention (u0 < d / a_self: quiet)
    b_i     = side_gain * clip(sum_j (w_j risk_j)^2 side_j, +-1)  evidence: go where there is room
    h_i     = human_gain * r* * clip(tan eta_h,j*, +-proxy_max)  proxy of the riskiest human j*
                                                                (paper sec. IV-B; off by default)
    A_ii    = a_self,  A_ik = sign * strength * exp(-dist_ik / decay)   (i != k)
    speed_i = speed.speed_factor(movers)                        the shared speed law

w_j = 1 for humans, robot_weight for robots. The square on the evidence keeps far, low-risk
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
from typing import NamedTuple

from snod_mujoco.control.params import ControllerParams, NetworkParams
from snod_mujoco.control.risk import mover_risk
from snod_mujoco.control.speed import speed_factor
from snod_mujoco.world.sensing import Observations


class OpinionInputs(NamedTuple):
    """The inputs of eq. (5) for R robots over one control period (plain floats)."""

    u: list[float]  # attention (R,)
    h: list[float]  # human opinion proxy inside the coupling sum (R,)
    b: list[float]  # evidence (R,)
    A: list[list[float]]  # adjacency (R x R), a_ii on the diagonal
    speed: list[float]  # speed factor (R,), x cruise_speed (`speed.speed_factor`)


def opinion_inputs(
    obs: Observations,
    p: ControllerParams,
    net: NetworkParams,
    parked: list[bool] | None = None,
) -> OpinionInputs:
    """Attention, proxy, evidence, adjacency and speed factor of every robot from its
    observations. A `parked` robot (at its goal) is judged standing still where it is, its lanes
    to either side of its heading: what threatens it is a mover that will walk into it."""
    n = len(obs.heading)
    u, h, b, speed_f = [p.u0] * n, [0.0] * n, [0.0] * n, [1.0] * n
    pos, heading, speed, radius = obs.position, obs.heading, obs.speed, obs.radius
    goals = obs.goal
    humans, h_vel, eta_h = obs.human_position, obs.human_velocity, obs.eta_h
    # Named once (no *args tuple per call: mover_risk runs ~10 times a period for a team).
    att_time, att_power, att_gap, robot_gap, shift = (
        p.att_time, p.att_power, p.att_gap, p.robot_gap, p.side_shift
    )  # fmt: skip
    robots_move = p.robot_weight > 0.0 and n > 1
    if robots_move:
        v = [(sp * math.cos(th), sp * math.sin(th)) for sp, th in zip(speed, heading, strict=True)]
    for i in range(n):
        xi, yi = pos[i]
        th, cruise = heading[i], p.cruise_speed
        gx, gy = goals[i][0] - xi, goals[i][1] - yi
        dist = math.hypot(gx, gy)
        standing = parked is not None and parked[i] and dist < p.goal_tolerance
        if standing:
            tg, t_goal = th, 0.0  # it stands: its "goal line" is its heading
        else:
            tg = math.atan2(gy, gx)
            t_goal = dist / cruise  # [s] to the goal, where the robot will stop
        worst, worst_j, evidence = 0.0, -1, 0.0
        movers = []
        # Sum of the radii of robot i and each human [m], from the sensed centre and surface
        # distances.
        r_sum = [a - c for a, c in zip(obs.rho[i], obs.rho_surface[i], strict=True)]
        for j, (x, y) in enumerate(humans):
            vx, vy = h_vel[j]
            rx, ry = x - xi, y - yi
            m = mover_risk(rx, ry, vx, vy, r_sum[j], th, tg, cruise, att_time, att_power,
                           att_gap, shift, t_goal)  # fmt: skip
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
                m = mover_risk(x - xi, y - yi, vx, vy, r_ik, th, tg, cruise, att_time,
                               att_power, robot_gap, shift, t_goal)  # fmt: skip
                w = p.robot_weight * m.risk
                evidence += w * w * m.side
                movers.append((x - xi, y - yi, vx, vy, r_ik))
                if w > worst:  # max(worst, w)
                    worst = w
        if p.speed_horizon > 0.0:
            speed_f[i] = speed_factor(
                movers, th, cruise, p.top_speed, p.speed_horizon, len(humans),
                p.reverse_factor, p.reverse_gap,
            )  # fmt: skip
        u[i] += p.att_gain * worst
        b[i] = p.side_gain * min(max(evidence, -1.0), 1.0)
        # The heading of a human not yet seen moving is unknown (NaN): no proxy then.
        if worst_j >= 0 and not math.isnan(eta_h[i][worst_j]):
            proxy = min(max(math.tan(eta_h[i][worst_j]), -p.proxy_max), p.proxy_max)
            h[i] = p.human_gain * riskiest_human * proxy
    if n == 1:
        return OpinionInputs(u, h, b, [[p.a_self]], speed_f)
    # a_ik = sign * strength * exp(-dist_ik / decay); robot_dist is NaN on the diagonal.
    c, k = net.sign_value * net.strength, -1.0 / net.decay
    A = [[c * math.exp(k * x) for x in row] for row in obs.robot_dist]
    for i in range(n):
        A[i][i] = p.a_self
    return OpinionInputs(u, h, b, A, speed_f)
