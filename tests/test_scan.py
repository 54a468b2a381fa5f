"""The planar range sensor (issue 22, item 1): MuJoCo ray casting from the robot's lidar site,
against the corridor's walls, a human and another robot, with its noise and dropout."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from snod_mujoco.core.errors import InputError
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.world.robots import load_robot
from snod_mujoco.world.scan import Scanner

ROOT = Path(__file__).resolve().parent.parent
HUMAN_RADIUS = 0.25  # [m] models/human/human.xml, the collision cylinder
CHASSIS_RADIUS = 0.2  # [m] models/diffdrive/diffdrive.xml

SCENE = """
description = "scan test"
world = "corridor"
duration = 5.0

[[robots]]
start = [-5.0, 0.5]
heading = 0.0
goal = [8.0, 0.5]

[[robots]]
start = [-5.0, -1.0]
heading = 0.0
goal = [8.0, -1.0]

[[humans]]
type = "walker"
start = [-3.0, 0.5]
heading = 0.0
speed = 0.0
"""


def _scanner(tmp_path: Path, noise: float | None = 0.0, seed: int = 0, **changes) -> Scanner:
    path = tmp_path / "scan.toml"
    path.write_text(SCENE)
    ep = Episode(load_scenario(path), "goal")
    ep.reset()
    mujoco.mj_forward(ep.scene.model, ep.scene.data)
    scanner = Scanner.of_scene(ep.scene, seed)
    if noise is not None:
        changes["noise"] = noise
    scanner.params = [dataclasses.replace(p, **changes) for p in scanner.params]
    return scanner


def _beam(scanner: Scanner, deg: float) -> int:
    return int(np.argmin(np.abs(np.degrees(scanner.params[0].bearings) - deg)))


def test_beams_read_the_distance_to_the_nearest_surface_they_meet(tmp_path: Path) -> None:
    scanner = _scanner(tmp_path)
    bearings = scanner.params[0].bearings
    ranges = scanner.scan(0.0)[0].ranges
    assert len(ranges) == 360 and scanner.params[0].noise == 0.0
    # To the left the wall's inner face at y = 2 is 1.5 m away: along bearing b, 1.5 / sin b.
    for deg in (30.0, 60.0, 90.5, 120.0, 150.0):
        k = _beam(scanner, deg)
        assert ranges[k] == pytest.approx(1.5 / math.sin(bearings[k]), abs=1e-9)
    # Straight ahead the human stands 2 m off: its cylinder's surface at 2 - 0.25 m.
    assert ranges[_beam(scanner, 0.5)] == pytest.approx(2.0 - HUMAN_RADIUS, abs=2e-3)
    # Straight down (-90 deg) robot1 stands 1.5 m to the right: its chassis surface first.
    assert ranges[_beam(scanner, -89.5)] == pytest.approx(1.5 - CHASSIS_RADIUS, abs=2e-3)
    # Backwards the corridor's open end: no return within 8 m (the floor is not hit).
    assert math.isinf(ranges[_beam(scanner, 179.5)])
    # Its own chassis is not seen: nothing nearer than the robot beside it.
    assert ranges.min() > 1.0


def test_the_human_hides_the_wall_behind_it_from_robot1(tmp_path: Path) -> None:
    scanner = _scanner(tmp_path)
    r1 = scanner.scan(0.0)[1].ranges  # robot1 at (-5, -1): the human at (-3, 0.5)
    bearing = math.atan2(1.5, 2.0)
    k = int(np.argmin(np.abs(scanner.params[1].bearings - bearing)))
    assert r1[k] == pytest.approx(math.hypot(2.0, 1.5) - HUMAN_RADIUS, abs=0.02)
    # The beam just past the human's edge reaches the wall at y = 2, 3 m up.
    clear = bearing + math.asin(HUMAN_RADIUS / math.hypot(2.0, 1.5)) + math.radians(3)
    k = int(np.argmin(np.abs(scanner.params[1].bearings - clear)))
    assert r1[k] == pytest.approx(3.0 / math.sin(scanner.params[1].bearings[k]), abs=1e-6)


def test_noise_and_dropout_have_their_declared_statistics(tmp_path: Path) -> None:
    scanner = _scanner(tmp_path, noise=0.05, dropout=0.2, seed=3)
    exact = _scanner(tmp_path).scan(0.0)[0].ranges
    draws = np.array([scanner.scan(0.1 * k)[0].ranges for k in range(40)])  # 40 scans x 360 beams
    hit = np.isfinite(exact)
    lost = ~np.isfinite(draws[:, hit])
    # Dropout: a binomial fraction of 40 x (beams with a return); 5 sigma is < 0.02.
    assert abs(lost.mean() - 0.2) < 0.02
    errors = (draws[:, hit] - exact[hit])[~lost]
    assert abs(errors.mean()) < 0.005 and abs(errors.std() / 0.05 - 1.0) < 0.05


def test_the_same_seed_gives_the_same_scans(tmp_path: Path) -> None:
    a = _scanner(tmp_path, noise=0.05, dropout=0.1, seed=7)
    b = _scanner(tmp_path, noise=0.05, dropout=0.1, seed=7)
    first = [a.scan(0.1 * k)[0].ranges for k in range(3)]
    assert all(np.array_equal(x, b.scan(0.1 * k)[0].ranges) for k, x in enumerate(first))
    a.reset(7)
    assert np.array_equal(a.scan(0.0)[0].ranges, first[0])
    c = _scanner(tmp_path, noise=0.05, dropout=0.1, seed=8)
    assert not np.array_equal(c.scan(0.0)[0].ranges, first[0])


def test_scans_are_due_at_the_rate(tmp_path: Path) -> None:
    scanner = _scanner(tmp_path, rate=5.0)
    assert scanner.due(0.0)
    scanner.scan(0.0)
    assert not scanner.due(0.1) and scanner.due(0.2)


def _robot_with(tmp_path: Path, scan_lines: str) -> str:
    folder = tmp_path / "bot"
    shutil.copytree(ROOT / "models" / "diffdrive", folder)
    text = (folder / "robot.toml").read_text()
    text = text[: text.index("[scan]")] + "[scan]\n" + scan_lines
    (folder / "robot.toml").write_text(text)
    load_robot.cache_clear()
    return str(folder)


@pytest.mark.parametrize(
    ("lines", "field", "what"),
    [
        ("beams = 0\n", "scan.beams", "out of range"),
        ("beams = 2.5\n", "scan.beams", "expected a number"),
        ("fov = 0.0\n", "scan.fov", "out of range"),
        ("fov = 400.0\n", "scan.fov", "out of range"),
        ("range = -1.0\n", "scan.range", "out of range"),
        ("rate = 0\n", "scan.rate", "out of range"),
        ("noise = -0.1\n", "scan.noise", "out of range"),
        ("dropout = 1.0\n", "scan.dropout", "out of range"),
        ("min_range = 9.0\n", "scan.min_range", "below range"),
        ("beams = nan\n", "scan.beams", "expected a number"),
        ("range = inf\n", "scan.range", "finite"),
        ("sweep = 3\n", "scan.sweep", "unknown field"),
    ],
)
def test_a_bad_scan_table_is_one_error_naming_the_file_and_field(
    tmp_path: Path, lines: str, field: str, what: str
) -> None:
    folder = _robot_with(tmp_path, lines)
    with pytest.raises(InputError, match=what) as caught:
        load_robot(folder)
    assert caught.value.field == field
    assert caught.value.file.endswith("robot.toml")
    load_robot.cache_clear()
