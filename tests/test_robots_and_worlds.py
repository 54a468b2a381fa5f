"""Robot models and worlds are data: a new robot is a folder, a new world a file."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco.core.errors import InputError
from snod_mujoco.io.resources import models_dir
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.world.actuation import Actuation
from snod_mujoco.world.robots import load_robot, robot_models
from snod_mujoco.world.worlds import world_names, world_path

# A bigger robot with other element names: every number and name differs from diffdrive's.
WHEEL_R, HALF_TRACK, CHASSIS_R = 0.08, 0.26, 0.3


def big_robot(folder: Path) -> Path:
    """A second robot model, made from diffdrive.xml with renamed elements and new sizes."""
    xml = (models_dir() / "diffdrive" / "diffdrive.xml").read_text()
    renames = {
        'name="chassis"': 'name="base"',
        'name="root"': 'name="free"',
        'name="left_wheel"': 'name="wheel_l"',
        'name="right_wheel"': 'name="wheel_r"',
        'joint="left_wheel"': 'joint="wheel_l"',
        'joint="right_wheel"': 'joint="wheel_r"',
        'geom1="chassis"': 'geom1="base"',
        'size="0.05 0.05 0.015"': f'size="{WHEEL_R} {WHEEL_R} 0.015"',
        'pos="0 0.17 0"': f'pos="0 {HALF_TRACK} 0.03"',
        'pos="0 -0.17 0"': f'pos="0 {-HALF_TRACK} 0.03"',
        'size="0.2 0.05" pos="0 0 0.03"': f'size="{CHASSIS_R} 0.05" pos="0 0 0.03"',
        'name="pos"': 'name="p"',
        'name="touch"': 'name="bump"',
    }
    for old, new in renames.items():
        assert old in xml, old
        xml = xml.replace(old, new)
    # The bigger wheels' axles sit 3 cm above the body frame (0.05 m up), i.e. at their radius;
    # the caster stays where it was, on the floor: three-point support.
    folder.mkdir()
    (folder / "big.xml").write_text(xml)
    toml = (models_dir() / "diffdrive" / "robot.toml").read_text()
    toml = re.sub(r'mjcf = ".*?"', 'mjcf = "big.xml"', toml)
    for old, new in (
        ('root_body = "chassis"', 'root_body = "base"'),
        ('free_joint = "root"', 'free_joint = "free"'),
        ('chassis_geom = "chassis"', 'chassis_geom = "base"'),
        ('wheel_geoms = ["left_wheel", "right_wheel"]', 'wheel_geoms = ["wheel_l", "wheel_r"]'),
        (
            'wheel_actuators = ["left_wheel", "right_wheel"]',
            'wheel_actuators = ["wheel_l", "wheel_r"]',
        ),
        ('position = "pos"', 'position = "p"'),
        ('touch = "touch"', 'touch = "bump"'),
    ):
        assert old in toml, old
        toml = toml.replace(old, new)
    (folder / "robot.toml").write_text(toml)
    return folder


@pytest.fixture(scope="module")
def two_models(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    tmp = tmp_path_factory.mktemp("robots")
    folder = big_robot(tmp / "big")
    scenario = tmp / "mixed.toml"
    scenario.write_text(
        f"""description = "a diffdrive and a bigger robot side by side, one human"
world = "open"
duration = 16.0
[[robots]]
start = [0.0, -1.0]
heading = 0.0
goal = [8.0, -1.0]
[[robots]]
start = [0.0, 1.5]
heading = 0.0
goal = [8.0, 1.5]
model = "{folder}"
[[humans]]
type = "walker"
start = [9.0, 4.0]
heading = -1.5708
speed = 1.0
delay = 20.0
"""
    )
    return folder, scenario


def test_a_second_robot_model_is_a_folder_and_no_code(two_models) -> None:
    _, scenario = two_models
    episode = Episode(load_scenario(str(scenario)))
    scene = episode.scene
    # Each robot's geometry comes from its own compiled model.
    np.testing.assert_allclose(scene.wheel_radius, [0.05, WHEEL_R])
    np.testing.assert_allclose(scene.track_width, [0.34, 2 * HALF_TRACK])
    np.testing.assert_allclose(scene.robot_radius, [0.2, CHASSIS_R])
    assert scene.model.body(scene.robot_body_ids[1]).name == "robot1/base"
    # Actuation uses it: v = 0.5 m/s, omega = 1 rad/s on the big robot.
    wheels = Actuation(scene).wheel_speeds([0.5, 0.5], [1.0, 1.0])
    expected = [(0.5 - HALF_TRACK) / WHEEL_R, (0.5 + HALF_TRACK) / WHEEL_R]
    np.testing.assert_allclose(wheels[1], expected, rtol=1e-12)
    # Perception uses it: surface distance subtracts this robot's radius.
    obs = episode.perception.perceive(episode.sensors.read())
    assert obs.rho[1][0] - obs.rho_surface[1][0] == pytest.approx(CHASSIS_R + 0.25)
    # And the closed loop drives it to its goal like the other one.
    result = episode.run()
    assert [r["reached_goal"] for r in result.metrics["robots"]] == [True, True]
    assert not any(any(r["collisions"].values()) for r in result.metrics["robots"])


def test_robot_descriptions_are_validated(tmp_path: Path) -> None:
    assert robot_models() == ["diffdrive"]
    with pytest.raises(InputError, match=r"unknown robot model \(valid: diffdrive"):
        load_robot("no_such_robot")
    folder = big_robot(tmp_path / "broken")
    toml = folder / "robot.toml"
    good = toml.read_text()
    for text, field in (
        ('colour = "red"\n' + good, "colour"),
        (good.replace('mjcf = "big.xml"', 'mjcf = "missing.xml"'), "mjcf"),
        (good.replace('kinematics = "diffdrive"', 'kinematics = "omni"'), "kinematics"),
        (
            good.replace('wheel_geoms = ["wheel_l", "wheel_r"]', 'wheel_geoms = ["w"]'),
            "wheel_geoms",
        ),
        (good.replace("[sensors]", "[sensors]\nlidar = 'x'"), "sensors.lidar"),
        (good.replace("[sensors]", "[sensors"), "toml"),
    ):
        toml.write_text(text)
        load_robot.cache_clear()
        with pytest.raises(InputError) as err:
            load_robot(str(folder))
        assert err.value.field == field and err.value.file == str(toml)
    load_robot.cache_clear()


def test_worlds_are_the_files_in_models_worlds() -> None:
    files = sorted(p.stem for p in (models_dir() / "worlds").glob("*.xml"))
    assert world_names() == files and {"open", "corridor"} <= set(files)
    with pytest.raises(InputError, match="valid: corridor, open"):
        world_path("moon")


def test_scene_timestep_gives_no_attach_conflict_and_no_log_file(tmp_path: Path) -> None:
    """The MJCF files set no timestep of their own, so any scenario timestep attaches cleanly."""
    code = (
        "from snod_mujoco.scenario.load import RobotPlacement\n"
        "from snod_mujoco.humans.scripts import WaypointWalker\n"
        "from snod_mujoco.world.scene import build_scene\n"
        "s = build_scene('corridor', [RobotPlacement((0, 0), 0, (1, 0))],\n"
        "                [WaypointWalker(start=(3.0, 0.0))], timestep=0.004)\n"
        "print(s.model.opt.timestep)\n"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert res.returncode == 0, res.stderr
    assert math.isclose(float(res.stdout), 0.004)
    assert "conflict" not in (res.stdout + res.stderr).lower()
    assert list(tmp_path.iterdir()) == []  # no MUJOCO_LOG.TXT


# ------------------------------------------------------------- the corridor's usable extent


def _walls(scene) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) [m] between the corridor's walls, from the compiled wall
    geoms: along their length, between their inner faces."""
    m = scene.model
    walls = scene.wall_geom_ids
    x = m.geom_pos[walls, 0]
    y, hx, hy = m.geom_pos[walls, 1], m.geom_size[walls, 0], m.geom_size[walls, 1]
    inner_lo, inner_hi = (y + hy)[y < 0].max(), (y - hy)[y > 0].min()
    return float((x - hx).max()), float((x + hx).min()), float(inner_lo), float(inner_hi)


def test_the_corridor_declares_its_usable_extent_between_its_walls() -> None:
    from snod_mujoco.world.extent import floor_extent, usable_extent

    scene = Episode(load_scenario("corridor")).scene
    declared = usable_extent(scene)  # the MJCF's custom numeric "usable_extent"
    assert declared == pytest.approx(_walls(scene))
    floor = floor_extent(scene)  # the floor reaches 2 m past the walls' ends
    assert floor is not None and floor[1] > declared[1] and floor[0] < declared[0]
    assert usable_extent(Episode(load_scenario("sharp_turn")).scene) is None  # open: the floor


CORRIDOR_PAST_THE_WALLS = """\
description = "the goal lies past the end of the corridor's walls, still on its floor"
world = "corridor"
duration = 30.0
[[robots]]
start = [-8.0, 0.0]
heading = 0.0
goal = [11.0, 0.0]
"""


@pytest.mark.parametrize(
    ("where", "field"),
    [("goal = [11.0, 0.0]", "robots[0].goal"), ("start = [-8.0, 0.0]", None)],
)
def test_a_goal_past_the_corridors_walls_is_refused_naming_the_field_and_extent(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch, where: str, field
) -> None:
    from snod_mujoco import cli

    monkeypatch.chdir(tmp_path)
    text = CORRIDOR_PAST_THE_WALLS
    if field is None:  # a start behind the left wall, on the floor; the goal inside
        text = text.replace("goal = [11.0, 0.0]", "goal = [8.0, 0.0]")
        text = text.replace("start = [-8.0, 0.0]", "start = [-8.0, 3.0]")
        field = "robots[0].start"
    path = tmp_path / "past.toml"
    path.write_text(text)
    assert cli.main(["run", str(path), "--metrics", "m.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    x0, x1, y0, y1 = _walls(Episode(load_scenario("corridor")).scene)
    assert err == [
        f"error: {path}: {field}: ({'11, 0' if 'goal' in field else '-8, 3'}) is outside the "
        f"corridor world's usable extent, x in [{x0:g}, {x1:g}] m, y in [{y0:g}, {y1:g}] m"
    ]
    assert not (tmp_path / "m.json").exists() and not (tmp_path / "runs").exists()


def test_a_malformed_usable_extent_is_an_input_error_naming_the_world_file() -> None:
    import types

    import mujoco

    from snod_mujoco.world.extent import usable_extent

    spec = mujoco.MjSpec.from_file(str(world_path("corridor")))
    spec.numerics[0].data = [10.0, -10.0, -2.0, 2.0]  # x_min > x_max
    scene = types.SimpleNamespace(model=spec.compile(), world="corridor")
    with pytest.raises(InputError) as caught:
        usable_extent(scene)
    assert caught.value.file == str(world_path("corridor"))
    assert caught.value.field == "usable_extent"
