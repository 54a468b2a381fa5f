"""Where a robot aims for its goal among walls (control/route.py): straight at it while the way
is free, else the free heading nearest it; a robot whose straight line to the goal meets the
wall beside a door goes through the door, under the oracle and the sensed perception alike."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from snod_mujoco.control.route import route_heading
from snod_mujoco.core.segments import box_edges, free_distance
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

# A wall across x = 0 (0.2 m thick) from y = -4 to 4 with a 1.2 m door centred at y = 0.
WALL = box_edges(0.0, 2.3, 0.1, 1.7, 0.0) + box_edges(0.0, -2.3, 0.1, 1.7, 0.0)
STEP = math.radians(5.0)


def test_the_goal_heading_while_the_way_is_free() -> None:
    assert route_heading(-3.0, 0.0, 3.0, 0.0, 0.2, WALL, 2.0, 0.1, STEP) == 0.0  # the door
    assert route_heading(-3.0, 2.0, 3.0, 2.0, 0.2, [], 2.0, 0.1, STEP) == 0.0  # no walls
    far = route_heading(-9.0, 2.0, 3.0, 2.0, 0.2, WALL, 2.0, 0.1, STEP)
    assert far == 0.0  # the wall is beyond the lookahead: not yet in the way
    off = route_heading(-3.0, 2.0, 3.0, 2.0, 0.2, WALL, 0.0, 0.1, STEP)
    assert off == 0.0  # route_lookahead = 0: always the goal's heading


def test_a_wall_in_the_way_turns_the_aim_to_the_nearest_free_heading() -> None:
    # 1 m before the wall, 1.5 m beside the door, the goal straight across the wall.
    x, y = -1.0, 1.5
    aim = route_heading(x, y, 3.0, 1.5, 0.2, WALL, 2.0, 0.1, STEP)
    assert aim < 0.0  # towards the door, below
    assert free_distance(x, y, aim, 0.3, WALL, 2.0) >= 2.0  # free for the lookahead
    # ... and the nearest such heading: one step closer to the goal's is not free.
    assert free_distance(x, y, aim + STEP, 0.3, WALL, 2.0) < 2.0


def test_a_goal_just_beside_a_wall_is_aimed_at_directly() -> None:
    # The goal 0.25 m before the wall: the grown footprint would touch the wall there, but the
    # way is judged only up to the goal less the footprint.
    assert route_heading(-2.0, 2.0, -0.35, 2.0, 0.2, WALL, 2.0, 0.1, STEP) == 0.0


SCENE = """
description = "goal behind the wall beside a door"
world = {{ type = "doorway", length = 16.0, width = 8.0, door_width = 1.2, door_y = 0.0 }}
duration = 30.0

[controller_params]
route_lookahead = {lookahead}

[perception]
type = "{perception}"

[[robots]]
start = [-5.0, 2.5]
heading = 0.0
goal = [5.0, 2.5]
"""


@pytest.mark.parametrize("perception", ["oracle", "sensed"])
def test_a_robot_goes_through_the_door_instead_of_pressing_on_the_wall(
    tmp_path: Path, perception: str
) -> None:
    results = {}
    for lookahead in (2.0, 0.0):
        path = tmp_path / f"door{lookahead}.toml"
        path.write_text(SCENE.format(lookahead=lookahead, perception=perception))
        results[lookahead] = Episode(load_scenario(path), "snod").run().metrics["robots"][0]
    assert results[2.0]["reached_goal"] and results[2.0]["collisions"]["wall"] == 0
    assert results[2.0]["time_pinned"] == 0.0
    # Aiming at the goal alone, it stops at the wall (the speed law keeps it off) and stays.
    assert not results[0.0]["reached_goal"]
