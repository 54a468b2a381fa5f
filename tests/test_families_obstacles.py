"""The families in generated worlds (`campaign/families_obstacles.py`): their samples pass every
placement check (starts, goals and human paths off the walls and obstacles), and each draws the
geometry it claims: lines through the door, a line around the L corner's inner corner, a human
hidden in the branch until the robot is near, obstacles off every robot's line and human path.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from snod_mujoco.campaign import load_campaign, sample
from snod_mujoco.core.segments import point_distance, segments_cross
from snod_mujoco.sim import Episode
from snod_mujoco.world.statics import static_segments

FAMILIES = ("doorway", "blind_corner", "cluttered")
N = 20  # samples per family


@pytest.fixture(scope="module")
def drawn() -> dict[str, list]:
    out = {}
    for name in FAMILIES:
        campaign = load_campaign(name)
        out[name] = [sample(campaign, i) for i in range(N)]
    return out


@pytest.fixture(scope="module")
def built(drawn) -> dict[str, list[Episode]]:
    """Each sample's episode: building one runs every placement check (`sim.placement`)."""
    return {name: [Episode(s.scenario, "goal") for s in samples] for name, samples in drawn.items()}


def _edges(episode: Episode) -> list[tuple[float, float, float, float]]:
    scene = episode.scene
    return static_segments(scene.model, scene.wall_geom_ids)


@pytest.mark.parametrize("name", FAMILIES)
def test_samples_pass_the_placement_checks_and_keep_the_chassis_off_the_walls(built, name) -> None:
    for episode in built[name]:
        edges = _edges(episode)
        assert edges  # a world with walls or obstacles
        for r in episode.scenario.robots:
            for p in (r.start, r.goal):
                assert min(point_distance(*p, e) for e in edges) >= 0.2 + 0.2  # chassis + 0.2


def _line_clearance(edges, a, b, n: int = 200) -> float:
    """Least distance [m] from the straight line a -> b (sampled) to the edges."""
    pts = np.linspace(a, b, n)
    return min(point_distance(float(x), float(y), e) for x, y in pts for e in edges)


def test_doorway_robots_drive_through_the_door_and_humans_walk_through_it(built) -> None:
    ways = set()
    for episode in built["doorway"]:
        s, edges = episode.scenario, _edges(episode)
        lo = s.world.door_y - s.world.door_width / 2
        hi = s.world.door_y + s.world.door_width / 2
        for r in s.robots:
            (x0, y0), (x1, y1) = r.start, r.goal
            assert x0 * x1 < 0  # on either side of the wall
            y_at_wall = y0 + (y1 - y0) * (0 - x0) / (x1 - x0)
            assert lo + 0.25 <= y_at_wall <= hi - 0.25
            assert _line_clearance(edges, r.start, r.goal) >= 0.2  # the chassis clears the jambs
            ways.add(x0 < 0)
        for h in s.humans:
            xs = [p[0] for p in (h.start, *h.waypoints)]
            assert xs[0] * xs[-1] < 0
    assert ways == {True, False}  # both ways


def test_blind_corner_robot_passes_or_cuts_the_corner_and_the_human_is_hidden(built, drawn) -> None:
    shapes, hidden = set(), []
    for episode, drawn_sample in zip(built["blind_corner"], drawn["blind_corner"], strict=True):
        s, edges = episode.scenario, _edges(episode)
        robot, human = s.robots[0], s.humans[0]
        shapes.add(s.world.shape)
        # The robot's straight line stays off every wall by more than its chassis.
        assert _line_clearance(edges, robot.start, robot.goal) >= 0.2 + 0.25 - 1e-9
        if s.world.shape == "L":
            assert robot.goal[1] > s.world.width / 2  # it ends in the branch: it turns
        # At the start, the walls stand between the robot and the waiting human (not always: a
        # human by the branch's far wall is in sight of a robot by the corridor's near one).
        sight = (*robot.start, *human.start)
        hidden.append(any(segments_cross(sight, e) for e in edges))
        # It steps out of the branch (y = width / 2) when the robot, driving at cruise speed
        # (0.8 m/s), is `ahead` of the junction (x = 0), or as soon as it can walk 0.3 m out.
        w, speed = s.world.width / 2, human.speeds[0]
        t_out = human.delay + (human.start[1] - w) / speed
        due = max(0.0, (-robot.start[0] - drawn_sample.params["ahead"]) / 0.8)
        assert t_out == pytest.approx(max(due, 0.3 / speed))
    assert shapes == {"T", "L"} and sum(hidden) >= 0.75 * len(hidden)


def test_cluttered_obstacles_keep_off_the_robots_lines_and_the_humans_paths(built) -> None:
    counts = set()
    for episode in built["cluttered"]:
        s, edges = episode.scenario, _edges(episode)
        counts.add(s.world.count)
        assert len(edges) >= 4 * s.world.count
        for r in s.robots:
            assert _line_clearance(edges, r.start, r.goal) >= 0.2 + 0.45 - 0.03  # 12-gon slack
        for h in s.humans:
            path = [h.start, *h.waypoints]
            for a, b in itertools.pairwise(path):
                assert _line_clearance(edges, a, b) >= 0.25 + 0.05
    assert len(counts) > 1


def test_a_family_sample_is_the_same_world_drawn_twice() -> None:
    campaign = load_campaign("cluttered")
    a, b = sample(campaign, 5), sample(campaign, 5)
    assert a.scenario.world == b.scenario.world
    assert a.scenario.world.layout() == b.scenario.world.layout()
    assert math.isfinite(a.params["clutter_seed"])
