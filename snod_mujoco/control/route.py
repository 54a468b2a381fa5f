"""Where to head for the goal among walls: straight at it while the way there is free, else the
free heading nearest it (a door, a gap between obstacles, the way round a corner).

    aim_i = theta_goal,i                       if the disc's way along it is free for d_i
          = theta_goal,i +- k route_step      the least k for which the way is free for d_i
                                              and, from where it leads, straight on to the
                                              goal (+, left, first); if no k leads on, the
                                              least k whose way is free for d_i
    d_i   = min(distance to the goal - radius - route_margin, route_lookahead)

"Free" is the robot's footprint grown by `route_margin` driving along a heading without
touching a perceived edge (`core.segments.free_distance`). The second leg tells a door from a
dead end: beside a door, the way up the wall is as free as the way to the door, but only from
the door does the goal lie in the open. Every controller aims its goal
regulation and its lanes along aim_i (`control.inputs`, `control.steering`): a robot that swerved
for a person in a doorway turns back through the door instead of driving at the wall beside it,
and one whose goal lies behind an obstacle goes round it. It is the task's heading, not a
safety layer: the opinion still chooses the side to pass people on, and the speed law and the
turn limit stay as they are. With no perceived edge, or `route_lookahead = 0`, aim_i is the
goal's bearing: the open-world runs are unchanged.
"""

from __future__ import annotations

import math

from snod_mujoco.core.segments import Segment, free_distance


def route_heading(
    x: float,
    y: float,
    gx: float,
    gy: float,
    radius: float,
    walls: list[Segment],
    lookahead: float,
    margin: float,
    step: float,
) -> float:
    """The heading [rad] robot at (x, y) [m] of footprint `radius` [m] aims for its goal
    (gx, gy) [m] by, among the edges `walls` (module docstring; lookahead, margin [m], step
    [rad])."""
    direct = math.atan2(gy - y, gx - x)
    if not walls or lookahead <= 0.0:
        return direct
    r = radius + margin
    need = min(math.hypot(gx - x, gy - y) - r, lookahead)
    if need <= 0.0 or free_distance(x, y, direct, r, walls, need) >= need:
        return direct
    first_free = None
    for k in range(1, int(math.pi / step) + 1):
        for heading in (direct + k * step, direct - k * step):
            if free_distance(x, y, heading, r, walls, need) < need:
                continue
            # Where this heading leads: is the goal in the open from there?
            qx, qy = x + need * math.cos(heading), y + need * math.sin(heading)
            rest = math.hypot(gx - qx, gy - qy) - r
            on = math.atan2(gy - qy, gx - qx)
            if rest <= 0.0 or free_distance(qx, qy, on, r, walls, rest) >= rest:
                return heading
            if first_free is None:
                first_free = heading
    return direct if first_free is None else first_free  # boxed in: the goal's heading
