"""Edges and person detections from real MuJoCo range scans (issue 22, item 2): the corridor's
walls come out as edges on their faces, people (and the round robots) as detections at their
centres, a person hidden behind another not at all, and the walls never as people."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from snod_mujoco.core.segments import point_distance
from snod_mujoco.perception.scan_features import FeatureParams, scan_features
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.world.scan import Scanner

SCENE = """
description = "scan features test"
world = "corridor"
duration = 5.0

[[robots]]
start = [-5.0, 0.5]
heading = 0.3
goal = [8.0, 0.5]

[[robots]]
start = [-5.0, -1.0]
heading = 0.0
goal = [8.0, -1.0]

[[humans]]
type = "walker"
start = [-3.0, 0.5]
speed = 0.0

[[humans]]
type = "walker"
start = [-1.0, 0.5]
speed = 0.0

[[humans]]
type = "walker"
start = [0.5, -1.2]
speed = 0.0
"""


@pytest.fixture(scope="module")
def scene_and_scans(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("sf") / "scene.toml"
    path.write_text(SCENE)
    ep = Episode(load_scenario(path), "goal")
    ep.reset()
    mujoco.mj_forward(ep.scene.model, ep.scene.data)
    scanner = Scanner.of_scene(ep.scene, seed=4)  # robot.toml's scanner: 360 beams, 1 cm noise
    scans = [scanner.scan(0.1 * k) for k in range(5)]
    return ep.scene, scanner, scans


def _features(scene, scanner, scans, i):
    s = scans[i]
    return scan_features(s.ranges, s.bearings, s.pose, FeatureParams())


def test_walls_become_edges_on_their_faces(scene_and_scans) -> None:
    scene, scanner, scans = scene_and_scans
    f = _features(scene, scanner, scans[0], 0)
    faces = [(-10.0, 2.0, 10.0, 2.0), (-10.0, -2.0, 10.0, -2.0)]
    long_edges = [e for e in f.edges if math.dist(e[:2], e[2:]) > 1.0]
    assert len(long_edges) >= 2
    for e in f.edges:  # every edge lies on a wall face, within the noise and the tolerance
        for px, py in (e[:2], e[2:]):
            assert min(point_distance(px, py, w) for w in faces) < 0.06, e
    # Both faces are found, each over several metres.
    for y in (2.0, -2.0):
        along = sum(math.dist(e[:2], e[2:]) for e in f.edges if abs(e[1] - y) < 0.1)
        assert along > 4.0, y


def test_people_are_detected_at_their_centres_and_hidden_ones_not(scene_and_scans) -> None:
    scene, scanner, scans = scene_and_scans
    humans = [(-3.0, 0.5), (-1.0, 0.5), (0.5, -1.2)]
    robot1 = (-5.0, -1.0)
    for scan in scans:
        people = _features(scene, scanner, scan, 0).people
        # human0 in the open, 2 m off: within 3 cm of its centre (the circle fit to ~14 returns
        # with 1 cm noise; the nearest return alone was 3.3 cm off).
        assert min(math.dist(p, humans[0]) for p in people) < 0.03
        # human1 stands right behind human0 as robot0 sees it: hidden, not detected.
        assert all(math.dist(p, humans[1]) > 0.5 for p in people)
        # Every detection is a person or the other robot (round, so it looks like one to a
        # scan; a sensing perception tells them apart by what the robots say): no wall is.
        for p in people:
            assert min(math.dist(p, q) for q in [*humans, robot1]) < 0.15, p


def test_a_flat_narrow_face_is_an_edge_and_a_lone_return_a_point() -> None:
    # A synthetic scan: a 0.5 m flat face 2 m ahead (a box end) and one lone return 5 m to
    # the left (too few returns for a person: something static all the same).
    bearings = np.radians(np.arange(-180, 180, 1.0) + 0.5)
    ranges = np.full(len(bearings), np.inf)
    ahead = np.abs(bearings) < math.atan(0.25 / 2.0)
    ranges[ahead] = 2.0 / np.cos(bearings[ahead])
    ranges[270] = 5.0  # bearing 90.5 deg
    f = scan_features(ranges, bearings, (0.0, 0.0, 0.0))
    assert f.people == []
    point, face = sorted(f.edges, key=lambda e: math.dist(e[:2], e[2:]))
    assert abs(face[0] - 2.0) < 1e-9 and abs(face[2] - 2.0) < 1e-9
    assert point[:2] == point[2:] and math.dist(point[:2], (0.0, 5.0)) < 0.05


PAIR = """
description = "two people side by side"
world = "open"
duration = 2.0

[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [0.1, 0.0]

[[humans]]
type = "walker"
start = [3.3, 0.21]
speed = 0.0

[[humans]]
type = "walker"
start = [3.3, -0.24]
speed = 0.0
"""


def test_two_people_side_by_side_are_two_detections(tmp_path) -> None:
    # 0.45 m apart, centre to centre (their bodies 0.5 m wide overlap as the robot sees
    # them): one cluster 0.9 m wide, wider than a person; the dip between them splits it.
    path = tmp_path / "pair.toml"
    path.write_text(PAIR)
    ep = Episode(load_scenario(path), "goal")
    ep.reset()
    mujoco.mj_forward(ep.scene.model, ep.scene.data)
    scanner = Scanner.of_scene(ep.scene, seed=2)
    for k in range(20):
        (scan,) = scanner.scan(0.1 * k)
        f = scan_features(scan.ranges, scan.bearings, scan.pose, FeatureParams())
        assert len(f.people) == 2, f
        for centre in ((3.3, 0.21), (3.3, -0.24)):
            assert min(math.dist(p, centre) for p in f.people) < 0.06
        assert not f.edges  # nothing else in the open
