"""From observations to the inputs of multi-option S-NOD over known ways through (passages,
`core.contracts.Passage`: a world's doors, the gaps of a line of people), and where each robot
heads for the one it has chosen.

Per robot i and passage j (its ends a_j, b_j, width w_j, centre m_j; the robot's radius r_i):

    o_ij = min(1, L_ij / open_ref)               openness, in [0, 1], as robot i perceives it
    L_ij = the longest stretch of the opening where the robot's centre fits (r_i + margin from
           either end) that no perceived person blocks: a person at q (now, and walked on at its
           perceived velocity for door_time / 2 and door_time) within door_band of the
           opening's line blocks its projection +- (r_i + r_person + margin)
    c_ij = |p_i - m_j| + |m_j - goal_i| - min_k (...)      the detour through j [m], >= 0
    s_ij = open_gain o_ij - detour_gain c_ij                the passage's score
    b_ij = s_ij - mean_k s_ik                                the evidence toward j (zero-sum)
    u_i  = attention(risk_i) + urgency_gain / (1 + (e_i / urgency_range)^2)

risk_i is the shared map's riskiest mover (`control.inputs`), e_i the robot's distance to the
line of the passages (to the nearest passage's line). So with every way open the nearer way
wins (the detour), a way people walk into closes (its openness falls, within door_time of their
arrival), and the nearer the robot is to the wall the more attentive it is: S-NOD spikes there,
a decision it revisits when the inputs change. Once a robot is past the passages (on its goal's
side of the chosen one's line by `CROSSED` [m]) its evidence is 0 and its urgency too.

Steering (`waypoint`): toward a point `lead` beyond the chosen passage's centre, on the goal's
side; from farther than `APPROACH` [m] before the line and off to the side of the opening, first
toward a point `lead` in front of it (so the robot lines up with the opening rather than
grazing a jamb); once past, toward the goal.

Plain Python floats, as `control.inputs`: a few passages and people per robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snod_mujoco.control.speed import STILL, SpeedParams, wall_cap
from snod_mujoco.core.contracts import Observations, Passage
from snod_mujoco.core.fields import check_ranges, param

CROSSED = 0.2  # [m]: past the passage's line by this, a robot has gone through
APPROACH = 0.8  # [m]: farther than this before the line, it lines up with the opening first
MARGIN = 0.05  # [m]: kept from a jamb and from a person when judging where the robot fits


@dataclass(frozen=True)
class OptionInputParams:
    """The map from what a robot perceives to its inputs over the passages (module docstring):
    how open each way is, what its detour costs, and how attentive the robot is near them."""

    options: int = param(
        0,
        ge=0,
        le=16,
        doc="options N_o: 0, as many as the scenario's passages (two sides of the oncoming "
        "mover where it has none); else exactly that many, one per passage",
    )
    open_gain: float = param(1.5, ge=0, le=100, doc="evidence for a fully open passage")
    open_ref: float = param(
        0.5,
        gt=0,
        le=10,
        unit="m",
        doc="free width for the robot's centre at which a passage counts as fully open",
    )
    detour_gain: float = param(
        0.3, ge=0, le=100, unit="1/m", doc="evidence lost per metre of detour through a passage"
    )
    door_time: float = param(
        1.5, ge=0, le=30, unit="s", doc="people are judged where they will walk within this"
    )
    door_band: float = param(
        0.8,
        gt=0,
        le=10,
        unit="m",
        doc="a person this near a passage's line blocks its stretch of the opening",
    )
    lead: float = param(
        0.6, gt=0, le=10, unit="m", doc="the robot heads this far beyond (or before) a passage"
    )
    urgency_gain: float = param(
        0.5, ge=0, le=10, doc="attention added at the passages' line (a decision is due there)"
    )
    urgency_range: float = param(
        3.0,
        gt=0,
        le=100,
        unit="m",
        doc="distance from the passages' line at which the added attention is half",
    )

    def __post_init__(self) -> None:
        check_ranges(self)


def _frame(p: Passage) -> tuple[float, float, float, float, float]:
    """(ax, ay, ex, ey, w): one end, the unit vector along the opening, its width [m]."""
    (ax, ay), (bx, by) = p.a, p.b
    w = math.hypot(bx - ax, by - ay)
    return ax, ay, (bx - ax) / w, (by - ay) / w, w


def side(p: Passage, x: float, y: float) -> float:
    """Signed distance [m] of (x, y) from the passage's line (+: left of a -> b)."""
    ax, ay, ex, ey, _ = _frame(p)
    return (x - ax) * -ey + (y - ay) * ex


def crossed(p: Passage, x: float, y: float, gx: float, gy: float) -> bool:
    """Whether (x, y) is on the goal's side of the passage's line, past it by `CROSSED`."""
    g = side(p, gx, gy)
    return g != 0.0 and side(p, x, y) * math.copysign(1.0, g) > CROSSED


def openness(
    p: Passage,
    radius: float,
    people: list[list[float]],
    velocity: list[tuple[float, float]],
    radii: list[float],
    q: OptionInputParams,
) -> float:
    """o in [0, 1] of passage `p` for a robot of `radius` [m], among the perceived people at
    `people` (M, 2) [m] walking at `velocity` (M, 2) [m/s], each of radius-sum `radii` (M,)
    (robot + person) [m] (module docstring)."""
    ax, ay, ex, ey, w = _frame(p)
    lo, hi = radius + MARGIN, w - radius - MARGIN
    if hi <= lo:
        return 0.0
    blocked = []
    half = 0.5 * q.door_time
    for (x, y), (vx, vy), rr in zip(people, velocity, radii, strict=True):
        for tau in (0.0, half, q.door_time):
            dx, dy = x + vx * tau - ax, y + vy * tau - ay
            if abs(-dx * ey + dy * ex) < q.door_band:
                s = dx * ex + dy * ey
                blocked.append((s - rr - MARGIN, s + rr + MARGIN))
    longest, start = 0.0, lo
    for b0, b1 in sorted(blocked):  # the free stretches between the blocked ones
        if b0 > start:
            longest = max(longest, min(b0, hi) - start)
        start = max(start, b1)
        if start >= hi:
            break
    longest = max(longest, hi - start)
    return min(1.0, max(longest, 0.0) / q.open_ref)


def option_inputs(
    obs: Observations,
    passages: tuple[Passage, ...],
    goals: list[list[float]],
    q: OptionInputParams,
) -> tuple[list[list[float]], list[list[float]], list[float], list[bool]]:
    """(b (R, N_o), scores s (R, N_o), urgency (R,), past (R,)) of every robot over the
    passages (module docstring): b the zero-sum evidence, s the scores it is made of, the
    attention the passages add, and whether the robot is past them (its evidence and urgency
    0 then)."""
    n, k = len(obs.position), len(passages)
    b, scores, urgency, past = [], [], [0.0] * n, [False] * n
    centres = [p.centre for p in passages]
    for i in range(n):
        x, y = obs.position[i]
        gx, gy = goals[i]
        if all(crossed(p, x, y, gx, gy) for p in passages):
            past[i] = True
            b.append([0.0] * k)
            scores.append([0.0] * k)
            continue
        radii = obs.radius_sums(i)
        people, vel = obs.human_position[i], obs.human_velocity[i]
        via = [math.hypot(cx - x, cy - y) + math.hypot(gx - cx, gy - cy) for cx, cy in centres]
        best = min(via)
        s = [
            q.open_gain * openness(p, obs.radius[i], people, vel, radii, q)
            - q.detour_gain * (d - best)
            for p, d in zip(passages, via, strict=True)
        ]
        mean = sum(s) / k
        scores.append(s)
        b.append([v - mean for v in s])
        e = min(abs(side(p, x, y)) for p in passages)
        urgency[i] = q.urgency_gain / (1.0 + (e / q.urgency_range) ** 2)
    return b, scores, urgency, past


def waypoint(
    p: Passage, x: float, y: float, gx: float, gy: float, radius: float, lead: float
) -> tuple[float, float]:
    """Where a robot at (x, y) [m] heads to go through `p` toward its goal (gx, gy) (module
    docstring): the goal itself once it is through."""
    if crossed(p, x, y, gx, gy):
        return gx, gy
    _, _, ex, ey, w = _frame(p)
    cx, cy = p.centre
    nx, ny = -ey, ex  # the line's normal, toward the goal's side
    if side(p, gx, gy) < 0.0:
        nx, ny = -nx, -ny
    before = -((x - cx) * nx + (y - cy) * ny)  # [m] in front of the line
    along = abs((x - cx) * ex + (y - cy) * ey)
    if before > APPROACH and along > 0.5 * w - radius - MARGIN:
        return cx - lead * nx, cy - lead * ny
    return cx + lead * nx, cy + lead * ny


def standing_cap(
    factor: float,
    x: float,
    y: float,
    heading: float,
    people: list[list[float]],
    velocity: list[tuple[float, float]],
    radii: list[float],
    cruise: float,
    law: SpeedParams,
) -> float:
    """The speed factor `factor` [x cruise] capped by the perceived people at `people` (M, 2)
    [m] who stand (slower than `speed.STILL`, by `velocity` [m/s]), each as a post of the
    walls (`speed.wall_cap`: the robot's and the person's radii, `radii` [m], swept along
    `heading` [rad] from (x, y) [m]). A robot heading through a passage is not steered around
    people (its opinion picks the passage, not a side of them; the shared speed law leaves
    standing people to the steering), so one standing in its way stops it short of them,
    instead of it driving into them, until they walk on or its choice moves it elsewhere."""
    for (px, py), (vx, vy), rr in zip(people, velocity, radii, strict=True):
        if vx * vx + vy * vy < STILL * STILL:
            factor = wall_cap(factor, x, y, heading, rr, [(px, py, px, py)], cruise, law)
    return factor
