"""Collision risk, side evidence and the speed law from the geometry of every mover (humans and
other robots): the perception side of the opinion controllers.

Each mover j is a disc moving at constant velocity (its sensed or communicated velocity) and the
robot a disc moving at `cruise_speed` along a heading psi. Their closest point of approach
(CPA), with r the mover's position relative to the robot and w(psi) its velocity relative to the
robot:

    t*(psi)  = -(r . w) / |w|^2               time to the CPA [s] (approaching: t* > 0)
    gap(psi) = |r + w t*| - R_j                surface gap at the CPA [m], R_j = the two radii

The robot stops at its goal, t_goal [s] away: past t_goal the mover walks on at its own velocity
toward a robot that stands, and the CPA is the closer of the two pieces. The goal is no refuge:
a teammate parked beside it is no threat, a human who will walk through it is.

Risk of mover j (in [0, 1]): the larger of the risks along the robot's heading theta and along
the goal direction theta_g (the way the robot returns to after a swerve),

    risk_j = 1 / (1 + (t* / att_time)^att_power) * 1 / (1 + (max(gap, 0) / att_gap)^4),

zero for a mover that is not approaching; other robots use `robot_gap` for att_gap. Unlike a
distance-and-bearing risk it sees a human who crosses from the side, ignores one who walks
beside the robot, and jumps within one control period when a human turns into the robot's path.

Side evidence of mover j, in [-1, 1]: which lane buys clearance,

    side_j = (gap+(lane + shift) - gap+(lane - shift)) / GAP_CAP,

the CPA gaps, clipped to [0, GAP_CAP], of the robot driving toward its goal along the lanes
`shift` [m] to its left and right. Positive: passing on the left gives more room. A lane, not a
heading, because a spike is a swerve that returns to the goal line: judged by heading, running
ahead of a crossing human looks safe until the robot turns back into it; judged by lane, the
robot passes behind a crossing human that arrives first and in front of one that arrives late.
A mover met exactly head-on, or crossing exactly on time, gives side_j = 0: the choice is then
the opinion's own (the pitchfork breaks the tie).

The speed law (`speed_factor`) is the one every controller shares; it never steers.
"""

from __future__ import annotations

import math
from typing import NamedTuple

GAP_CAP = 2.0  # [m]: clearance beyond which a mover no longer matters for the side


class MoverRisk(NamedTuple):
    """Risk and side evidence of one mover for one robot."""

    risk: float  # in [0, 1]
    side: float  # in [-1, 1]; > 0: turning left gains clearance


def cpa(
    rx: float,
    ry: float,
    wx: float,
    wy: float,
    radius: float,
    t_max: float = math.inf,
    vx: float = 0.0,
    vy: float = 0.0,
) -> tuple[float, float]:
    """(t*, gap) of a mover at r [m] moving at w [m/s] relative to the robot; t* = inf and gap =
    the current gap when it is not approaching.

    The robot stops at its goal after `t_max` [s]: from then on the mover moves at its own
    velocity v [m/s], and the CPA is the closer of the two pieces. The goal is no refuge: a
    human who will walk through it is a risk to a robot that is about to park there.
    """
    rw = rx * wx + ry * wy
    ww = wx * wx + wy * wy
    t = min(-rw / ww, t_max) if rw < 0.0 else 0.0  # ww > 0 whenever rw < 0
    gap = math.hypot(rx + wx * t, ry + wy * t) - radius
    if t_max < math.inf:
        # Then the robot stands at its goal and the mover walks on: the second piece's CPA.
        sx, sy = rx + wx * t_max, ry + wy * t_max
        sv = sx * vx + sy * vy
        t2 = -sv / (vx * vx + vy * vy) if sv < 0.0 else 0.0
        gap2 = math.hypot(sx + vx * t2, sy + vy * t2) - radius
        if gap2 < gap:
            t, gap = t_max + t2, gap2
    if t == 0.0:  # closest now: not approaching
        return math.inf, gap
    return t, gap


def _clear(
    rx: float,
    ry: float,
    wx: float,
    wy: float,
    radius: float,
    cap: float,
    t_max: float,
    vx: float,
    vy: float,
) -> float:
    t, gap = cpa(rx, ry, wx, wy, radius, t_max, vx, vy)
    return cap if math.isinf(t) else min(max(gap, 0.0), cap)


def mover_risk(
    rx: float,
    ry: float,
    vx: float,
    vy: float,
    radius: float,
    heading: float,
    goal_heading: float,
    speed: float,
    att_time: float,
    att_power: float,
    att_gap: float,
    shift: float,
    t_goal: float = math.inf,
) -> MoverRisk:
    """Risk and side evidence of a mover at r [m] (world frame, relative to the robot) with
    velocity v [m/s], for a robot heading `heading` [rad] at `speed` [m/s] whose goal lies
    along `goal_heading` [rad], `t_goal` [s] away at that speed (module docstring). `radius` is
    the sum of the two radii [m]."""
    c, s = math.cos(heading), math.sin(heading)
    t, gap = cpa(rx, ry, vx - speed * c, vy - speed * s, radius, t_goal, vx, vy)
    cg, sg = math.cos(goal_heading), math.sin(goal_heading)
    wx, wy = vx - speed * cg, vy - speed * sg
    tg, gap_g = cpa(rx, ry, wx, wy, radius, t_goal, vx, vy)
    hill = (att_time, att_power, att_gap)
    risk = max(_risk(t, gap, *hill), _risk(tg, gap_g, *hill))
    if risk == 0.0:
        return MoverRisk(0.0, 0.0)
    # The two lanes parallel to the goal line, `shift` to the left and to the right.
    dx, dy = -sg * shift, cg * shift
    left = _clear(rx - dx, ry - dy, wx, wy, radius, GAP_CAP, t_goal, vx, vy)
    right = _clear(rx + dx, ry + dy, wx, wy, radius, GAP_CAP, t_goal, vx, vy)
    return MoverRisk(risk, (left - right) / GAP_CAP)


def _risk(t: float, gap: float, att_time: float, att_power: float, att_gap: float) -> float:
    if math.isinf(t):
        return 0.0
    # (x / a)^p overflows for a huge ratio (att_power <= 64); the factor is then 0 either way.
    ratio = t / att_time
    tf = 1.0 / (1.0 + ratio**att_power) if ratio < 1e4 else 0.0
    return tf / (1.0 + min(max(gap, 0.0) / att_gap, 1e6) ** 4)


SPEED_FACTORS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)  # candidate speeds, x cruise_speed
SPEED_TOLERANCE = 0.05  # [m]: gaps this close to the best count as equally good
STILL = 0.1  # [m/s]: a mover slower than this stands


def speed_factor(
    movers: list[tuple[float, float, float, float, float]],
    heading: float,
    cruise: float,
    top_speed: float,
    horizon: float,
) -> float:
    """The forward speed [x cruise] along `heading` that passes the movers with the most room.

    The movers that count, of (rx, ry, vx, vy, radius), are those walking (faster than STILL
    [m/s]), except those ahead walking within 25 degrees of the robot's heading, whose CPA at
    cruise speed or standing is within `horizon` [s]: going slower does not get the robot past
    one that stands or walks ahead its way, steering does; one closing from behind counts (only
    speed gets away from it), and so does one that would walk into the robot if it stopped.
    Each candidate of SPEED_FACTORS (up to `top_speed` [m/s]) is scored by its smallest CPA gap
    over them within the horizon, clipped to [0, GAP_CAP]; the candidate nearest to 1 among
    those within SPEED_TOLERANCE of the best wins, so the robot keeps its cruise speed unless
    slowing down (yielding) or speeding up buys room.
    """

    c, s = math.cos(heading), math.sin(heading)
    near = []
    for m in movers:
        rx, ry, vx, vy, radius = m
        speed2 = vx * vx + vy * vy
        # Standing movers, and those ahead walking the robot's way (within 25 degrees), are
        # passed by steering: slowing down for them would only follow them. One walking the
        # robot's way from behind counts: it is closing in, and only speed gets away from it.
        if speed2 > STILL * STILL and (
            vx * c + vy * s < 0.9 * math.sqrt(speed2) or rx * c + ry * s < 0.0
        ):
            # Near: met within the horizon at cruise speed, or standing (what yielding means).
            t, _ = cpa(rx, ry, vx - cruise * c, vy - cruise * s, radius)
            if t <= horizon or cpa(rx, ry, vx, vy, radius)[0] <= horizon:
                near.append(m)
    if not near:
        return 1.0
    scores = []
    for f in SPEED_FACTORS:
        v = f * cruise
        if v > top_speed + 1e-9:
            break
        score = GAP_CAP
        for rx, ry, vx, vy, radius in near:
            # `cpa` inlined (the hot loop of the controller), the same arithmetic.
            wx, wy = vx - v * c, vy - v * s
            rw = rx * wx + ry * wy
            if rw < 0.0:  # approaching; a CPA beyond the horizon is not this period's concern
                t = -rw / (wx * wx + wy * wy)
                if 0.0 < t <= horizon:
                    gap = math.hypot(rx + wx * t, ry + wy * t) - radius
                    score = min(score, max(gap, 0.0))
        scores.append((f, score))
    best = max(score for _, score in scores)
    # The candidate nearest to 1 within the tolerance of the best; first of equals: the slower.
    choice, distance = 1.0, math.inf
    for f, score in scores:
        if score >= best - SPEED_TOLERANCE and abs(f - 1.0) < distance:
            choice, distance = f, abs(f - 1.0)
    return choice
