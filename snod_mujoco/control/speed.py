"""The speed law every controller shares (snod, nod, goal): the forward speed with the most room
past the movers, from their closest points of approach (`control.risk.cpa`). It never steers.
Its parameters are `SpeedParams` (component `speed`, set in a scenario's `[controller_params]`).

Each candidate speed v along the robot's heading is scored by the smallest CPA gap it leaves to
the movers that count (below), within `horizon` [s], clipped to at most GAP_CAP. A gap may be
negative, down to minus the two radii: among speeds that all end in contact, the one whose CPA
is the least central (the robot nearest to slipping past) scores best, where a gap clipped at 0
would leave all of them tied and the choice to the tie-break.

The candidates are SPEED_FACTORS x cruise (up to `top_speed`), and the one nearest to cruise
among those within SPEED_TOLERANCE of the best wins: the robot keeps its cruise speed unless
yielding or speeding up buys room; room beyond `speed_gap` (by default GAP_CAP) buys nothing.
If even the best of them lets a human within `reverse_gap` [m] (the intimate zone: a human
walking into the robot, where standing still does not help), the robot may also back off,
at REVERSE_STEPS x `reverse_factor` x cruise, each scored over the whole CPA, not only within
the horizon. Backing off answers humans only: two robots that back away from each other would
do so until the run ends. How long a robot may back off in a row is the controller's
(`control.backoff`, `reverse_time`; no limit by default).

Walls and obstacles the robot perceives cap the result (`wall_cap`): it never drives faster
than reaches the nearest static edge along its way within `wall_time`, keeping `wall_margin`;
closer than the margin it backs away (slowly, at most WALL_BACK x cruise): a robot pressed
against a wall recovers instead of pushing into it. Backing off from a human is capped the same
way by what lies behind the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snod_mujoco.control.risk import GAP_CAP, cpa
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.segments import Segment, free_distance

SPEED_FACTORS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)  # candidate speeds, x cruise_speed
REVERSE_STEPS = (-1.0, -0.75, -0.5, -0.25)  # backing-off candidates, x reverse_factor x cruise
SPEED_TOLERANCE = 0.05  # [m]: gaps this close to the best count as equally good
STILL = 0.1  # [m/s]: a mover slower than this stands
WALL_BACK = 0.25  # fastest backing away from a wall closer than wall_margin, x cruise_speed


@dataclass(frozen=True)
class SpeedParams:
    """The speed law: slow down or speed up with the risk, back off from a human walking into
    the robot (the goal approach is the steering's, with the task's `approach_radius`)."""

    speed_horizon: float = param(
        5.0, ge=0, unit="s", doc="movers met within this time set the speed (0: constant speed)"
    )
    # Physical range: a wheeled robot, not a projectile (the wheels' limits cap the rest).
    top_speed: float = param(
        1.2, ge=0.01, le=10, unit="m/s", doc="fastest forward speed the speed law may pick"
    )
    # Backing off: when every forward speed, standing included, would let a human within
    # reverse_gap (the intimate zone), the robot may reverse at up to
    # reverse_factor x cruise_speed (0: never).
    reverse_factor: float = param(
        1.0,
        ge=0,
        le=1,
        doc="fastest backing-off speed, x cruise_speed, when no forward speed keeps a human "
        "out of reverse_gap (0: never back off)",
    )
    reverse_gap: float = param(
        0.45,
        ge=0,
        unit="m",
        doc="back off only when every forward speed, standing included, would let a human "
        "closer than this (the intimate zone)",
    )
    speed_gap: float = param(
        GAP_CAP,
        gt=0,
        le=GAP_CAP,
        unit="m",
        doc="a speed whose closest approach leaves a mover this much room is as good as any "
        "that leaves more",
    )
    reverse_time: float = param(
        0.0,
        ge=0,
        le=60,
        unit="s",
        doc="back off from humans for at most this long in a row, then not again until as "
        "long has passed without (`control.backoff`; 0: no limit)",
    )

    wall_time: float = param(
        1.0,
        gt=0,
        le=60,
        unit="s",
        doc="never faster than reaches the nearest wall or obstacle ahead in this time",
    )
    wall_margin: float = param(
        0.1,
        ge=0,
        le=2,
        unit="m",
        doc="gap kept to walls and obstacles; closer, the robot backs away",
    )

    def __post_init__(self) -> None:
        check_ranges(self)


def wall_cap(
    factor: float,
    x: float,
    y: float,
    heading: float,
    radius: float,
    obstacles: list[Segment],
    cruise: float,
    law: SpeedParams,
) -> float:
    """The speed factor `factor` [x cruise] capped by the static edges `obstacles` (module
    docstring) for a robot of footprint `radius` [m] at (x, y) [m] heading `heading` [rad]."""
    scale = cruise * law.wall_time
    ahead = free_distance(x, y, heading, radius, obstacles, law.wall_margin + scale * 2.0)
    cap = (ahead - law.wall_margin) / scale
    if factor > cap:
        factor = cap if cap > -WALL_BACK else -WALL_BACK
    if factor < 0.0:  # backing: what lies behind caps it the same way
        behind = free_distance(x, y, heading + math.pi, radius, obstacles, law.wall_margin + scale)
        floor = -(behind - law.wall_margin) / scale
        floor = floor if floor < 0.0 else 0.0
        if factor < floor:
            factor = floor
    return factor


def speed_factor(
    movers: list[tuple[float, float, float, float, float]],
    heading: float,
    cruise: float,
    top_speed: float,
    horizon: float,
    n_humans: int | None = None,
    reverse_factor: float = 0.0,
    reverse_gap: float = 0.0,
    enough: float = GAP_CAP,
) -> float:
    """The speed [x cruise] along `heading` that passes the movers with the most room (module
    docstring); negative: backing off.

    The movers that count, of (rx, ry, vx, vy, radius), are those walking (faster than STILL
    [m/s]), except those ahead walking within 25 degrees of the robot's heading, whose CPA at
    cruise speed or standing is within `horizon` [s]: going slower does not get the robot past
    one that stands or walks ahead its way, steering does; one closing from behind counts (only
    speed gets away from it), and so does one that would walk into the robot if it stopped.
    The first `n_humans` movers are humans (None: all), the rest other robots.
    """
    c, s = math.cos(heading), math.sin(heading)
    near = []
    human_near = False
    for k, m in enumerate(movers):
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
                human_near = human_near or n_humans is None or k < n_humans
    if not near:
        return 1.0
    scores = _scores(near, SPEED_FACTORS, cruise, c, s, top_speed, horizon, enough)
    best = max(score for _, score in scores)
    if reverse_factor > 0.0 and human_near and best < reverse_gap:
        # Scored without the horizon: backing away from a human who keeps walking at the robot
        # only pushes the contact past the horizon, which would look safe.
        back = _scores(
            near,
            [f * reverse_factor for f in REVERSE_STEPS],
            cruise,
            c,
            s,
            top_speed,
            math.inf,
            enough,
        )
        best = max(best, *(score for _, score in back))
        scores = back + scores
    # The candidate nearest to 1 within the tolerance of the best; first of equals: the slower.
    choice, distance = 1.0, math.inf
    for f, score in scores:
        if score >= best - SPEED_TOLERANCE and abs(f - 1.0) < distance:
            choice, distance = f, abs(f - 1.0)
    return choice


def _scores(
    near: list[tuple[float, float, float, float, float]],
    factors: tuple[float, ...] | list[float],
    cruise: float,
    c: float,
    s: float,
    top_speed: float,
    horizon: float,
    enough: float = GAP_CAP,
) -> list[tuple[float, float]]:
    """(factor, score) of each candidate up to `top_speed` [m/s]: its smallest CPA gap [m] to
    the near movers within the horizon, in [-radius, GAP_CAP]."""
    scores = []
    for f in factors:
        v = f * cruise
        if v > top_speed + 1e-9:
            break
        score = enough
        for rx, ry, vx, vy, radius in near:
            # `cpa` inlined (the hot loop of the controller), the same arithmetic.
            wx, wy = vx - v * c, vy - v * s
            rw = rx * wx + ry * wy
            if rw < 0.0:  # approaching; a CPA beyond the horizon is not this period's concern
                t = -rw / (wx * wx + wy * wy)
                if 0.0 < t <= horizon:
                    gap = math.hypot(rx + wx * t, ry + wy * t) - radius
                    gap = -radius if -radius > gap else gap  # max(gap, -radius)
                    if gap < score:  # min(score, gap), without the builtin calls
                        score = gap
        scores.append((f, score))
    return scores
