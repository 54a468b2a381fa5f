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
A human that leaves both lanes the same room, some but less than the lanes' own (met exactly
head-on, or crossing exactly on time), gives side_j = -KEEP_RIGHT: a nudge to keep right, the
pedestrians' convention, since with no noise an opinion at z = 0 with b = 0 stays at 0 however
attentive (the pitchfork needs a nudge); any asymmetry larger than the nudge still decides.
Another robot met so gives 0: the robots' coupling (`[network]`) is what breaks their ties (the
paper's Fig. 6). Walls and obstacles cap each lane's clearance by the room they leave it
(`lane_room`): next to a wall, the lane on the wall's side has less room or none, so the
evidence points away from the wall, and only while a mover is a risk (the walls alone never
make a robot decide).

The speed law built on the same CPA is `control.speed`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from snod_mujoco.core.segments import Segment, segment_distance, segments_cross

GAP_CAP = 2.0  # [m]: clearance beyond which a mover no longer matters for the side
KEEP_RIGHT = 0.05  # side evidence toward the right for a mover that cuts both lanes alike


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
    # min() and max() spelled as comparisons, here and below: the same values (min keeps its
    # first argument unless the second is smaller), without a builtin call (the controller
    # calls cpa ~40 times a period for three robots and two humans).
    t = -rw / ww if rw < 0.0 else 0.0  # ww > 0 whenever rw < 0
    if rw < 0.0 and t_max < t:
        t = t_max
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
    if math.isinf(t):
        return cap
    gap = 0.0 if gap < 0.0 else gap
    return cap if cap < gap else gap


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
    left_room: float = GAP_CAP,
    right_room: float = GAP_CAP,
    keep_right: float = 0.0,
) -> MoverRisk:
    """Risk and side evidence of a mover at r [m] (world frame, relative to the robot) with
    velocity v [m/s], for a robot heading `heading` [rad] at `speed` [m/s] whose goal lies
    along `goal_heading` [rad], `t_goal` [s] away at that speed (module docstring). `radius` is
    the sum of the two radii [m]. `left_room` and `right_room` [m] cap each lane's clearance:
    the room the walls leave it (`lane_room`), GAP_CAP in the open. `keep_right` is the side
    evidence toward the right for a mover that cuts both lanes alike (KEEP_RIGHT for humans;
    0 for robots, whose coupling is what breaks their ties)."""
    c, s = math.cos(heading), math.sin(heading)
    t, gap = cpa(rx, ry, vx - speed * c, vy - speed * s, radius, t_goal, vx, vy)
    cg, sg = math.cos(goal_heading), math.sin(goal_heading)
    wx, wy = vx - speed * cg, vy - speed * sg
    tg, gap_g = cpa(rx, ry, wx, wy, radius, t_goal, vx, vy)
    risk = _risk(t, gap, att_time, att_power, att_gap)
    risk_g = _risk(tg, gap_g, att_time, att_power, att_gap)
    if risk_g > risk:
        risk = risk_g
    if risk == 0.0:
        return MoverRisk(0.0, 0.0)
    # The two lanes parallel to the goal line, `shift` to the left and to the right.
    dx, dy = -sg * shift, cg * shift
    left = _clear(rx - dx, ry - dy, wx, wy, radius, left_room, t_goal, vx, vy)
    right = _clear(rx + dx, ry + dy, wx, wy, radius, right_room, t_goal, vx, vy)
    if keep_right and left == right and 0.0 < left < min(left_room, right_room):
        # The mover passes both lanes alike (met exactly head-on): no side buys room, and a
        # noiseless opinion at z = 0 with b = 0 would stay there whatever its attention, while
        # the speed law backed the robot away. Keep right, the pedestrians' convention. (Both
        # lanes blocked, gaps clipped at 0, is another tie: left as it was, evidence 0.)
        return MoverRisk(risk, -keep_right)
    return MoverRisk(risk, (left - right) / GAP_CAP)


def lane_room(
    x: float,
    y: float,
    goal_heading: float,
    shift: float,
    length: float,
    radius: float,
    obstacles: list[Segment],
) -> tuple[float, float]:
    """The room [m] the static edges `obstacles` leave the left and the right lane of a robot
    of footprint `radius` [m] at (x, y): each lane `shift` [m] beside the robot, `length` [m]
    along the goal direction, the lane's distance to the nearest edge less the radius (0: the
    lane runs into a wall), at most GAP_CAP. A lane behind a wall (one that crosses the way from
    the robot to the lane) has no room."""
    cg, sg = math.cos(goal_heading), math.sin(goal_heading)
    rooms = []
    for side in (1.0, -1.0):
        nx, ny = -sg * shift * side, cg * shift * side
        lane = (x + nx, y + ny, x + nx + cg * length, y + ny + sg * length)
        way = (x, y, x + nx, y + ny)
        room = GAP_CAP + radius
        for s in obstacles:
            # A wall across the way to the lane leaves it no room; one beside the way does not
            # count (the robot's own clearance is not the lane's).
            if segments_cross(way, s):
                room = 0.0
                break
            d = segment_distance(lane, s)
            if d < room:
                room = d
        room -= radius
        rooms.append(room if room > 0.0 else 0.0)
    return rooms[0], rooms[1]


def _risk(t: float, gap: float, att_time: float, att_power: float, att_gap: float) -> float:
    if math.isinf(t):
        return 0.0
    # (x / a)^p overflows for a huge ratio (att_power <= 64); the factor is then 0 either way.
    ratio = t / att_time
    tf = 1.0 / (1.0 + ratio**att_power) if ratio < 1e4 else 0.0
    x = (0.0 if gap < 0.0 else gap) / att_gap
    return tf / (1.0 + (1e6 if x > 1e6 else x) ** 4)
