"""Families of encounters between walls (registered with the others by `campaign.families`).

`corridor`: the shipped `corridor` world (20 m long along x, 4 m between the inner wall faces,
y in [-2, 2]). Two robots drive its length, the second one the same way as the first or the
other way, while two to four humans walk along it: oncoming, or ahead the robots' way (to be
overtaken), drifting from one lateral position to another. Every human walks inside the walls
(|y| <= HUMAN_Y), from its start to just past the corridor's end (x = +-END). Starts and goals
keep the robots' chassis off the walls; positions in [m], speeds in [m/s].
"""

from __future__ import annotations

import math

from snod_mujoco.campaign.distributions import Choice, Domain, Uniform
from snod_mujoco.campaign.family import Document, Draws, FamilyParam, family

HALF_WIDTH = 2.0  # [m]: the corridor world's inner wall faces at y = +-2
ROBOT_Y = 1.4  # [m]: robot starts and goals within |y| <= ROBOT_Y (chassis 0.6 m off the walls)
HUMAN_Y = 1.6  # [m]: humans walk within |y| <= HUMAN_Y
END = 11.0  # [m]: the humans walk out to x = +-END, past the walls' end at +-10
SEPARATION = 1.0  # [m]: least distance between the two robots' starts and goals


def _u(lo: float, hi: float, unit: str, doc: str, **domain: float) -> FamilyParam:
    return FamilyParam(Uniform(lo, hi), Domain("float", **domain), unit, doc)


def _choice(values: tuple, doc: str) -> FamilyParam:
    kind = "int" if isinstance(values[0], int) else "str"
    if kind == "int":
        return FamilyParam(Choice(values), Domain("int", ge=min(values), le=max(values)), "", doc)
    return FamilyParam(Choice(values), Domain("str", choices=tuple(sorted(set(values)))), "", doc)


def _robot(x0: float, y0: float, x1: float, y1: float) -> dict:
    return {
        "start": [x0, y0],
        "heading": math.atan2(y1 - y0, x1 - x0),
        "goal": [x1, y1],
    }


@family(
    "corridor",
    "two robots drive the 4 m x 20 m corridor, the second the same way or the other, among 2-4 "
    "humans walking along it (oncoming or ahead)",
    team=_choice(("same", "opposite"), "the second robot drives the first one's way, or against"),
    robot_x=_u(
        -9.0, -7.5, "m", "per robot: start x (mirrored for a robot driving west)", ge=-9.5, le=-5.0
    ),
    robot_y=_u(-ROBOT_Y, ROBOT_Y, "m", "per robot: start y", ge=-ROBOT_Y, le=ROBOT_Y),
    goal_x=_u(
        7.5, 9.0, "m", "per robot: goal x (mirrored for a robot driving west)", ge=5.0, le=9.5
    ),
    goal_y=_u(-ROBOT_Y, ROBOT_Y, "m", "per robot: goal y", ge=-ROBOT_Y, le=ROBOT_Y),
    n_humans=_choice((2, 3, 4), "number of humans"),
    human_dir=FamilyParam(
        Choice((-1, -1, 1)),
        Domain("int", choices=(-1, 1)),
        "",
        "per human: -1 walks west, against robot 0 (from the east), 1 east, ahead of it",
    ),
    human_x=_u(
        -0.2,
        1.0,
        "",
        "per human: start along its stretch (0: x = 2 m or -4 m, 1: 6.5 m "
        "or 0.5 m, oncoming or ahead)",
        ge=-1.0,
        le=2.0,
    ),
    human_y=_u(-HUMAN_Y, HUMAN_Y, "m", "per human: start y", ge=-HUMAN_Y, le=HUMAN_Y),
    human_end_y=_u(
        -HUMAN_Y, HUMAN_Y, "m", "per human: y where it leaves the corridor", ge=-HUMAN_Y, le=HUMAN_Y
    ),
    human_speed=_u(
        0.6, 1.4, "m/s", "per human: walking speed (x 0.6 for one ahead)", gt=0.05, le=2.5
    ),
    human_delay=_u(0.0, 3.0, "s", "per human: time standing before it walks", ge=0.0, le=20.0),
)
def corridor(d: Draws) -> Document:
    team = d("team")
    robots = []
    for i in range(2):
        sign = -1.0 if (i == 1 and team == "opposite") else 1.0
        x0, y0, x1, y1 = d("robot_x", i), d("robot_y", i), d("goal_x", i), d("goal_y", i)
        robots.append(_robot(sign * x0, y0, sign * x1, y1))
    a, b = robots
    if (
        math.dist(a["start"], b["start"]) < SEPARATION
        or math.dist(a["goal"], b["goal"]) < SEPARATION
    ):
        # Side by side at one end: the second one a lane over (deterministic, no redraw).
        for key in ("start", "goal"):
            y = a[key][1]
            b[key][1] = y - 1.2 if y > 0 else y + 1.2
        b["heading"] = math.atan2(b["goal"][1] - b["start"][1], b["goal"][0] - b["start"][0])
    humans = []
    m = d("n_humans")
    per_human = ("human_dir", "human_x", "human_y", "human_end_y", "human_speed", "human_delay")
    for j in range(d.most("n_humans")):
        if j >= m:
            for name in per_human:
                d.skip(name, j)
            continue
        direction, where, y0, y1, speed, delay = (d(name, j) for name in per_human)
        if direction < 0:  # oncoming
            x0, x_end = 2.0 + 4.5 * where, -END
        else:  # ahead, walking the robots' way (slower: they overtake)
            x0, x_end, speed = -4.0 + 4.5 * where, END, 0.6 * speed
        humans.append(
            {
                "type": "waypoints",
                "start": [x0, y0],
                "waypoints": [[x_end, y1]],
                "speeds": [speed],
                "delay": delay,
            }
        )
    return {"world": "corridor", "duration": 40.0, "robots": robots, "humans": humans}
