"""Families of encounters in generated worlds (`world.layouts`), registered by `families`.

- `doorway`: one or two robots cross a `doorway` world (a wall across an 18 m x 8 m strip at
  x = 0 with one door), the second the same way or the other, while 1-3 humans walk through the
  door either way. Every robot's line runs through the door, within `DOOR_SLACK` of its jambs
  (its slope bounded so that its chassis clears them); every human walks to the door, straight
  through it (0.8 m each side, perpendicular to the wall) and on.
- `blind_corner`: one robot in a `blind_corner` world (a T-junction or an L corner). At a T it
  drives past the junction; at an L it cuts the corner into the branch on a line that passes the
  inner corner at least `CORNER_CLEARANCE` away. A human waits in the branch, hidden by its walls,
  and steps out of it when the robot is `ahead` m from the junction (at cruise speed), then walks
  along the corridor (T: either way; L: toward the robot's start).
- `cluttered`: one or two robots cross a `cluttered` floor (obstacles drawn from a seed over
  12 m x 10 m) to the far side, among 1-3 humans walking straight across it. The obstacles keep
  off every robot's start-goal line and every human's path (the world's lanes), so no script
  walks into one and no start or goal lies in one; fewer are placed (one less at a time) when
  the drawn number does not fit.

Positions in [m], speeds in [m/s], times in [s], angles in [rad]; humans are `waypoints` movers.
"""

from __future__ import annotations

import math
from typing import Any

from snod_mujoco.campaign.distributions import Choice, Domain, Uniform
from snod_mujoco.campaign.family import Document, Draws, FamilyParam, family
from snod_mujoco.core.errors import InputError
from snod_mujoco.scenario.load import parse_world

ROBOT_RADIUS = 0.2  # [m]: the shipped diffdrive's chassis (the margins below are built on it)
HUMAN_RADIUS = 0.25  # [m]: models/human
WALL_MARGIN = 0.45  # [m]: robot starts and goals this far from a wall's face (centre)
HUMAN_MARGIN = 0.4  # [m]: humans' paths this far from a wall's face (centre)
DOOR_SLACK = 0.3  # [m]: a robot's line crosses the wall this far inside the door's jambs
CORNER_CLEARANCE = 0.5  # [m]: an L-cutting robot's line passes the inner corner this far off
SEPARATION = 1.0  # [m]: least distance between two robots' starts and goals, a human's start


def _u(lo: float, hi: float, unit: str, doc: str, **domain: float) -> FamilyParam:
    return FamilyParam(Uniform(lo, hi), Domain("float", **domain), unit, doc)


def _choice(values: tuple, doc: str, **domain: Any) -> FamilyParam:
    """A choice; ints in `domain` (default: >= 1, <= the largest), strings among `values`."""
    if isinstance(values[0], int):
        bounds = domain or {"ge": 1, "le": max(values)}
        return FamilyParam(Choice(values), Domain("int", **bounds), "", doc)
    return FamilyParam(Choice(values), Domain("str", choices=tuple(sorted(set(values)))), "", doc)


def _robot(start: tuple[float, float], goal: tuple[float, float]) -> dict[str, Any]:
    return {
        "start": [float(start[0]), float(start[1])],
        "heading": math.atan2(goal[1] - start[1], goal[0] - start[0]),
        "goal": [float(goal[0]), float(goal[1])],
    }


def _walker(points: list[tuple[float, float]], speed: float, delay: float) -> dict[str, Any]:
    return {
        "type": "waypoints",
        "start": [float(points[0][0]), float(points[0][1])],
        "waypoints": [[float(x), float(y)] for x, y in points[1:]],
        "speeds": [float(speed)] * (len(points) - 1),
        "delay": float(delay),
    }


def _off_robots(p: tuple[float, float], robots: list[dict], limit: float) -> tuple[float, float]:
    """`p` moved along y to 1.2 m beside a robot's start that it lies within SEPARATION of (on
    its own side of it, or the other if that leaves |y| <= limit): deterministic, no redraw."""
    for r in robots:
        rx, ry = r["start"]
        if math.dist(p, (rx, ry)) < SEPARATION:
            side = 1.0 if p[1] >= ry else -1.0
            y = ry + side * 1.2
            return p[0], y if abs(y) <= limit else ry - side * 1.2
    return p


def _skip(d: Draws, names: tuple[str, ...], slot: int) -> None:
    for name in names:
        d.skip(name, slot)


# --- doorway ---------------------------------------------------------------------------------

DOOR_LENGTH, DOOR_WIDTH = 18.0, 8.0  # [m]: the doorway world's strip
ROBOT_Y = DOOR_WIDTH / 2 - WALL_MARGIN  # robots' starts and goals within |y| <= this
HUMAN_Y = DOOR_WIDTH / 2 - HUMAN_MARGIN


def _door_line(cy: float, slope: float, x0: float, x1: float) -> dict[str, Any]:
    """A robot from x0 to x1 on the line y = cy + slope x, its slope cut so that both ends lie
    within |y| <= ROBOT_Y."""
    for x in (x0, x1):
        lo, hi = sorted(((-ROBOT_Y - cy) / x, (ROBOT_Y - cy) / x))
        slope = min(max(slope, lo), hi)
    return _robot((x0, cy + slope * x0), (x1, cy + slope * x1))


@family(
    "doorway",
    "one or two robots cross a wall through its one door (0.9-1.8 m), among 1-3 humans walking "
    "through it either way",
    door_width=_u(0.9, 1.8, "m", "the door's opening", ge=0.7, le=3.0),
    door_y=_u(-2.0, 2.0, "m", "the door's centre (y)", ge=-2.4, le=2.4),
    n_robots=_choice((1, 2), "number of robots"),
    team=_choice(("same", "opposite"), "the second robot crosses the first one's way, or back"),
    robot_x=_u(4.5, 6.5, "m", "per robot: its start's distance from the wall", ge=2.0, le=6.5),
    goal_x=_u(4.5, 6.5, "m", "per robot: its goal's distance beyond the wall", ge=2.0, le=6.5),
    cross=_u(
        -1.0,
        1.0,
        "",
        "per robot: where its line crosses the door (-1, 1: at the jambs less DOOR_SLACK)",
        ge=-1.0,
        le=1.0,
    ),
    slope=_u(-0.25, 0.25, "", "per robot: its line's slope dy/dx", ge=-0.3, le=0.3),
    n_humans=_choice((1, 2, 3), "number of humans", ge=1, le=5),
    human_dir=_choice((-1, 1), "per human: 1 walks east (+x), -1 west", choices=(-1, 1)),
    human_x=_u(3.0, 8.0, "m", "per human: its start's distance from the wall", ge=1.5, le=8.5),
    human_y=_u(-HUMAN_Y, HUMAN_Y, "m", "per human: start y", ge=-HUMAN_Y, le=HUMAN_Y),
    human_door=_u(
        -1.0,
        1.0,
        "",
        "per human: where it walks through the door (-1, 1: 0.1 m off the jambs)",
        ge=-1.0,
        le=1.0,
    ),
    human_end_y=_u(-HUMAN_Y, HUMAN_Y, "m", "per human: y where it ends", ge=-HUMAN_Y, le=HUMAN_Y),
    human_speed=_u(0.6, 1.3, "m/s", "per human: walking speed", gt=0.05, le=2.5),
    human_delay=_u(0.0, 6.0, "s", "per human: time standing before it walks", ge=0.0, le=30.0),
)
def doorway(d: Draws) -> Document:
    door_w, door_y = d("door_width"), d("door_y")
    world = {
        "type": "doorway",
        "length": DOOR_LENGTH,
        "width": DOOR_WIDTH,
        "door_width": door_w,
        "door_y": door_y,
    }
    n, team = d("n_robots"), d("team")
    robots: list[dict[str, Any]] = []
    first = (0.0, 0.0)
    per_robot = ("robot_x", "goal_x", "cross", "slope")
    for i in range(d.most("n_robots")):
        if i >= n:
            _skip(d, per_robot, i)
            continue
        sx, gx, cross, slope = (d(name, i) for name in per_robot)
        cy = door_y + cross * (door_w / 2 - DOOR_SLACK)
        sign = -1.0 if (i == 1 and team == "opposite") else 1.0
        if i == 1 and team == "same":  # behind the first (1.5 m at least), not beside it
            sx, gx = max(sx, first[0] + 1.5), max(gx, first[1] + 1.5)
        first = (sx, gx)
        robots.append(_door_line(cy, slope, -sign * sx, sign * gx))
    humans = []
    per_human = (
        "human_dir",
        "human_x",
        "human_y",
        "human_door",
        "human_end_y",
        "human_speed",
        "human_delay",
    )
    m = d("n_humans")
    for j in range(d.most("n_humans")):
        if j >= m:
            _skip(d, per_human, j)
            continue
        way, hx, hy, at, end_y, speed, delay = (d(name, j) for name in per_human)
        yd = door_y + at * (door_w / 2 - HUMAN_RADIUS - 0.1)
        start = _off_robots((-way * hx, hy), robots, HUMAN_Y)
        points = [start, (-way * 0.8, yd), (way * 0.8, yd), (way * (DOOR_LENGTH / 2 + 1), end_y)]
        humans.append(_walker(points, speed, delay))
    return {"world": world, "duration": 40.0, "robots": robots, "humans": humans}


# --- blind_corner ----------------------------------------------------------------------------

CORNER_ARM, CORNER_BRANCH = 8.0, 7.0  # [m]: the blind_corner world's corridor end(s), branch


def _corner_robot(d: Draws, shape: str, w: float) -> tuple[dict[str, Any], float]:
    """The robot, and the distance [m] it drives to the junction (x = 0 at a T; the corner's
    mouth at an L)."""
    approach, lateral, goal_lateral, depth = (
        d(name) for name in ("approach", "robot_y", "goal_y", "goal_depth")
    )
    y_max = w - WALL_MARGIN
    if shape == "T":
        start = (-w - approach, lateral * y_max)
        goal = (CORNER_ARM - 1.0, goal_lateral * y_max)
        return _robot(start, goal), w + approach
    # L: from near the south wall into the branch, near its east wall, passing right of the
    # inner corner (-w, w): the steepest heading that keeps CORNER_CLEARANCE from it, then back
    # toward the least that ends 0.6 m inside the branch.
    gx = w - WALL_MARGIN
    for _ in range(40):  # deterministic: start nearer the corner until a heading fits
        sx, sy = -w - approach, -w + WALL_MARGIN + (1.0 + lateral) * 0.25 * (w - WALL_MARGIN)
        reach = math.hypot(-w - sx, w - sy)
        steepest = math.atan2(w - sy, -w - sx) - math.asin(min(1.0, CORNER_CLEARANCE / reach))
        flattest = math.atan2(w + 0.6 - sy, gx - sx)
        if flattest <= steepest:
            break
        approach *= 0.9
    else:
        d.fail(f"no line cuts an L corner {2 * w:g} m wide")
    heading = flattest + depth * (steepest - flattest)
    gy = min(sy + math.tan(heading) * (gx - sx), CORNER_BRANCH - 1.0)
    gx = sx + (gy - sy) / math.tan(heading)
    return _robot((sx, sy), (gx, gy)), w + approach


@family(
    "blind_corner",
    "a robot passes a T-junction or cuts an L corner; a human hidden in the branch steps out "
    "1.5-4 m ahead of it",
    shape=_choice(("T", "L"), "T-junction (the robot drives past) or L corner (it turns)"),
    width=_u(3.0, 4.0, "m", "the corridor's and the branch's width", ge=2.0, le=5.0),
    approach=_u(2.5, 5.0, "m", "the robot's start before the junction's mouth", ge=1.0, le=6.0),
    robot_y=_u(
        -1.0, 1.0, "", "the robot's start across the corridor (-1: right wall)", ge=-1.0, le=1.0
    ),
    goal_y=_u(-1.0, 1.0, "", "T: its goal across the corridor", ge=-1.0, le=1.0),
    goal_depth=_u(
        0.0,
        1.0,
        "",
        "L: how far into the branch it aims (0: least, 1: steepest heading)",
        ge=0.0,
        le=1.0,
    ),
    human_x=_u(
        -1.0, 1.0, "", "the human's line down the branch (-1: its west wall)", ge=-1.0, le=1.0
    ),
    human_depth=_u(2.0, 4.0, "m", "how far up the branch the human waits", ge=1.0, le=5.0),
    ahead=_u(
        1.5,
        4.0,
        "m",
        "how far from the junction the robot is (at cruise speed) when the human steps out",
        ge=0.0,
        le=8.0,
    ),
    human_y=_u(-1.0, 1.0, "", "the human's line along the corridor", ge=-1.0, le=1.0),
    human_way=_choice(("toward", "away"), "T: the human turns toward the robot's start or away"),
    human_speed=_u(0.8, 1.4, "m/s", "the human's walking speed", gt=0.05, le=2.5),
)
def blind_corner(d: Draws) -> Document:
    shape, width = d("shape"), d("width")
    w = width / 2
    world = {
        "type": "blind_corner",
        "shape": shape,
        "width": width,
        "arm": CORNER_ARM,
        "branch": CORNER_BRANCH,
    }
    robot, to_junction = _corner_robot(d, shape, w)
    hx = d("human_x") * (w - HUMAN_MARGIN)
    depth, ahead = d("human_depth"), d("ahead")
    hy = d("human_y") * (w - HUMAN_MARGIN)
    way = d("human_way")
    speed = d("human_speed")
    # Out of the branch's mouth (y = w) when the robot is `ahead` from the junction.
    t_out = max(0.0, (to_junction - ahead) / d.cruise_speed)
    y0 = w + min(depth, max(0.3, speed * t_out))
    delay = max(0.0, t_out - (y0 - w) / speed)
    x_end = -(CORNER_ARM + 2.0) if (shape == "L" or way == "toward") else CORNER_ARM + 2.0
    human = _walker([(hx, y0), (hx, hy), (x_end, hy)], speed, delay)
    return {"world": world, "duration": 30.0, "robots": [robot], "humans": [human]}


# --- cluttered -------------------------------------------------------------------------------

CLUTTER_AREA = (-6.0, 6.0, -5.0, 5.0)  # [m]: where the obstacles lie
CLUTTER_MARGIN = 4.0  # [m]: floor beyond it (x in [-10, 10], y in [-9, 9])
LANE = ROBOT_RADIUS + 0.45  # [m]: obstacles keep this far from a robot's line (its centre)
HUMAN_LANE = HUMAN_RADIUS + 0.1  # [m]: ... and from a human's path


def _clutter(table: dict[str, Any], d: Draws) -> dict[str, Any]:
    """The world table, its count lowered one at a time until the obstacles fit."""
    while True:
        try:
            parse_world(table, d.file)
            return table
        except InputError as err:
            if err.field != "world.count" or table["count"] == 0:
                d.fail(f"{err.field}: {err.what}")
            table["count"] -= 1


@family(
    "cluttered",
    "one or two robots cross a floor cluttered with 8-16 obstacles, among 1-3 humans walking "
    "across it",
    count=_choice((8, 12, 16), "obstacles (fewer when they do not fit)", ge=0, le=60),
    size_max=_u(0.35, 0.6, "m", "the largest obstacle's radius or half size", ge=0.25, le=1.0),
    clutter_seed=_u(0.0, 1.0, "", "seeds the obstacles' draws (x 2^31)", ge=0.0, le=1.0),
    n_robots=_choice((1, 2), "number of robots"),
    robot_angle=_u(
        -math.pi,
        math.pi,
        "rad",
        "per robot: bearing of its start from the centre",
        ge=-math.pi,
        le=math.pi,
    ),
    robot_radius=_u(
        6.0, 7.5, "m", "per robot: its start's distance from the centre", ge=4.0, le=8.0
    ),
    goal_shift=_u(
        -2.0, 2.0, "m", "per robot: its goal sideways of the start's antipode", ge=-3.0, le=3.0
    ),
    n_humans=_choice((1, 2, 3), "number of humans", ge=1, le=5),
    human_angle=_u(
        -math.pi, math.pi, "rad", "per human: bearing of its start", ge=-math.pi, le=math.pi
    ),
    human_aim=_u(-2.0, 2.0, "m", "per human: its line's offset from the centre", ge=-4.0, le=4.0),
    human_speed=_u(0.6, 1.3, "m/s", "per human: walking speed", gt=0.05, le=2.5),
    human_delay=_u(0.0, 5.0, "s", "per human: time standing before it walks", ge=0.0, le=30.0),
)
def cluttered(d: Draws) -> Document:
    count, size_max, seed = d("count"), d("size_max"), int(d("clutter_seed") * 2**31)
    n = d("n_robots")
    robots: list[dict[str, Any]] = []
    lanes: list[list[float]] = []
    for i in range(d.most("n_robots")):
        if i >= n:
            _skip(d, ("robot_angle", "robot_radius", "goal_shift"), i)
            continue
        phi, rho, shift = d("robot_angle", i), d("robot_radius", i), d("goal_shift", i)
        start = (rho * math.cos(phi), 0.9 * rho * math.sin(phi))
        goal = (-start[0] - shift * math.sin(phi), -start[1] + shift * math.cos(phi))
        if (
            robots
            and min(math.dist(start, robots[0]["start"]), math.dist(goal, robots[0]["goal"]))
            < 2 * SEPARATION
        ):
            start, goal = (-start[1], start[0]), (-goal[1], goal[0])  # a quarter turn away
        robots.append(_robot(start, goal))
        lanes.append([*start, *goal, LANE])
    humans = []
    m = d("n_humans")
    for j in range(d.most("n_humans")):
        if j >= m:
            _skip(d, ("human_angle", "human_aim", "human_speed", "human_delay"), j)
            continue
        phi, aim = d("human_angle", j), d("human_aim", j)
        speed, delay = d("human_speed", j), d("human_delay", j)
        c, s = math.cos(phi), math.sin(phi)
        start = _off_robots((8.0 * c - aim * s, 0.8 * (8.0 * s + aim * c)), robots, 8.0)
        end = (-8.0 * c - aim * s, 0.8 * (-8.0 * s + aim * c))
        humans.append(_walker([start, end], speed, delay))
        lanes.append([*start, *end, HUMAN_LANE])
    keep_out = [[*r[key], ROBOT_RADIUS + 0.6] for r in robots for key in ("start", "goal")]
    world = _clutter(
        {
            "type": "cluttered",
            "area": list(CLUTTER_AREA),
            "margin": CLUTTER_MARGIN,
            "count": count,
            "size": [0.2, size_max],
            "seed": seed,
            "gap": 0.6,
            "keep_out": keep_out,
            "lanes": lanes,
        },
        d,
    )
    return {"world": world, "duration": 40.0, "robots": robots, "humans": humans}
