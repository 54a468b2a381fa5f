"""Worlds generated from parameters (issue 22, item 4): every world type compiles, its walls and
obstacles are where its parameters say (footprint edges, MuJoCo ray casts, contacts), the
placement checks hold for them, bad parameters are one line and exit 2 with nothing written,
the same parameters give the same model bit for bit, and the shipped string worlds still work.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
from pathlib import Path
from typing import ClassVar

import mujoco
import numpy as np
import pytest

from snod_mujoco import cli
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.segments import point_distance
from snod_mujoco.scenario.load import RobotPlacement, load_scenario, parse_scenario
from snod_mujoco.scenario.write import scenario_toml
from snod_mujoco.sim import Episode
from snod_mujoco.world import layouts
from snod_mujoco.world.extent import floor_extent, usable_extent, usable_regions
from snod_mujoco.world.generate import world_spec
from snod_mujoco.world.layouts import layout_class, layout_names
from snod_mujoco.world.layouts.base import Box, Layout
from snod_mujoco.world.scene import build_scene
from snod_mujoco.world.sensors import Sensors
from snod_mujoco.world.statics import static_segments

ROOT = Path(__file__).resolve().parents[1]
TYPES = ("corridor", "doorway", "room", "blind_corner", "cluttered")


def _world(kind: str, **fields: object) -> object:
    return layout_class(kind)(**fields)


def _model(kind: str, **fields: object) -> mujoco.MjModel:
    return world_spec(_world(kind, **fields)).compile()


def _ray(m: mujoco.MjModel, start: tuple[float, float], heading: float) -> float:
    """MuJoCo's ray cast from (x, y) at 0.11 m up (a lidar's height) over geom group 0, as the
    range sensor casts it: the distance to the first geom, -1 for none."""
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    geomid = np.zeros(1, dtype=np.int32)
    groups = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint8)
    pnt = np.array([start[0], start[1], 0.11])
    vec = np.array([math.cos(heading), math.sin(heading), 0.0])
    return float(mujoco.mj_ray(m, d, pnt, vec, groups, 1, -1, geomid))


def _scenario(tmp_path: Path, world: str, robots: str, humans: str = "", name: str = "w") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'description = "world test"\nduration = 5.0\n\n{world}\n{robots}\n{humans}')
    return path


def _robot(start: tuple[float, float], goal: tuple[float, float], heading: float = 0.0) -> str:
    return f"[[robots]]\nstart = {list(start)}\nheading = {heading}\ngoal = {list(goal)}\n"


def _cli(argv: list[str]) -> tuple[int, list[str]]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return int(code), err.getvalue().strip().splitlines()


def test_every_world_type_is_registered_and_compiles_into_a_scene_with_its_walls() -> None:
    assert set(TYPES) <= set(layout_names())
    for kind in TYPES:
        world = _world(kind)
        layout = world.layout()
        robot = RobotPlacement(start=(layout.usable[0] + 0.5, 0.0), heading=0.0, goal=(0.0, 0.0))
        scene = build_scene(world, robots=[robot])
        names = [scene.model.geom(int(g)).name for g in scene.wall_geom_ids]
        assert names == [s.name for s in layout.shapes], kind
        m = scene.model
        for g in scene.wall_geom_ids:  # the shipped walls' conventions
            assert (m.geom_contype[g], m.geom_conaffinity[g], m.geom_group[g]) == (4, 0, 0)
        assert usable_extent(scene) == pytest.approx(layout.usable)
        assert floor_extent(scene) == pytest.approx(layout.floor)


def test_the_generated_corridor_is_the_shipped_one() -> None:
    shipped = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "worlds" / "corridor.xml"))
    made = _model("corridor", width=4.0, length=20.0)
    for field in ("geom_type", "geom_size", "geom_pos", "geom_quat", "geom_contype",
                  "geom_conaffinity", "geom_group", "numeric_data", "mat_texrepeat"):  # fmt: skip
        assert np.array_equal(getattr(made, field), getattr(shipped, field)), field
    walls = [1, 2]
    assert static_segments(made, walls) == static_segments(shipped, walls)


def test_doorway_walls_leave_exactly_the_door_open() -> None:
    m = _model("doorway", door_width=1.4, door_y=1.0, wall_x=2.0)
    # Rays along +x from x = -3 at the lidar's height: the wall's face at x = 1.95 everywhere
    # but in the door (y in [0.3, 1.7]), where nothing stops them.
    for y, hit in ((0.0, True), (0.25, True), (0.35, False), (1.0, False), (1.65, False),
                   (1.75, True), (-3.9, True), (3.9, True)):  # fmt: skip
        d = _ray(m, (-3.0, y), 0.0)
        assert (d == pytest.approx(4.95)) if hit else (d == -1.0), (y, d)
    # The side walls' inner faces at y = +-4.
    assert _ray(m, (0.0, 0.0), math.pi / 2) == pytest.approx(4.0)
    assert _ray(m, (0.0, 0.0), -math.pi / 2) == pytest.approx(4.0)


@pytest.mark.parametrize("shape", ["T", "L"])
def test_blind_corner_walls_hide_the_branch_and_bound_the_arms(shape: str) -> None:
    width, arm, branch = 2.0, 6.0, 5.0
    m = _model("blind_corner", shape=shape, width=width, arm=arm, branch=branch)
    # From the corridor, 3 m before the junction, a ray toward a person 2 m up the branch is
    # stopped by the corner's wall; one from the junction's middle is not.
    target = (0.0, 3.0)
    start = (-4.0, 0.0)
    to = math.atan2(target[1] - start[1], target[0] - start[0])
    assert 0 < _ray(m, start, to) < math.dist(start, target)
    assert _ray(m, (0.0, 0.0), math.pi / 2) == -1.0  # up the branch: open to its end
    assert _ray(m, (0.0, 0.0), -math.pi / 2) == pytest.approx(1.0)  # the south wall
    east = _ray(m, (0.0, 0.0), 0.0)
    assert east == (-1.0 if shape == "T" else pytest.approx(1.0))  # T: open; L: closed
    scene = build_scene(_world("blind_corner", shape=shape, width=width, arm=arm, branch=branch))
    regions = usable_regions(scene)
    assert regions[1] == pytest.approx((-1.0, 1.0, 1.0, branch))


def test_obstacles_keep_out_of_their_zones_and_are_seen_as_footprints() -> None:
    keep = ((0.0, 0.0, 1.0), (3.0, 2.0, 0.8))
    lanes = ((-6.0, -3.0, 6.0, -3.0, 0.6),)
    world = _world("cluttered", count=25, seed=4, keep_out=keep, lanes=lanes)
    scene = build_scene(world, robots=[RobotPlacement((0.0, 0.0), 0.0, (1.0, 0.0))])
    edges = static_segments(scene.model, scene.wall_geom_ids)
    assert len(edges) >= 25 * 4
    for x, y, r in keep:
        assert min(point_distance(x, y, e) for e in edges) >= r - 1e-9
    for xs in np.linspace(-6, 6, 61):
        assert min(point_distance(float(xs), -3.0, e) for e in edges) >= 0.6 - 1e-9
    # The oracle's walls are these edges: what the controllers (and navground's lines) get.
    assert Sensors(scene).known.walls == tuple(edges)


def test_room_pillars_stand_on_their_grid_inside_the_walls() -> None:
    world = _world("room", length=10.0, width=6.0, pillars=6, pillar_size=0.25, boxes=3, seed=2)
    shapes = {s.name: s for s in world.layout().shapes}
    pillars = [shapes[f"pillar{k}"] for k in range(6)]
    # A 4 x 2 grid of 2.5 m x 3 m cells (columns ~ sqrt(n * length / width)), row by row.
    grid = [(-3.75, -1.5), (-1.25, -1.5), (1.25, -1.5), (3.75, -1.5), (-3.75, 1.5), (-1.25, 1.5)]
    assert np.allclose([(p.x, p.y) for p in pillars], grid)
    for k in range(3):
        b = shapes[f"box{k}"]
        assert abs(b.x) + b.reach <= 5.0 - 0.8 + 1e-9 and abs(b.y) + b.reach <= 3.0 - 0.8 + 1e-9
    m = world_spec(world).compile()
    assert _ray(m, (-4.7, -1.5), 0.0) == pytest.approx(0.7, abs=1e-6)  # pillar0's face


def test_same_parameters_give_the_same_model_bit_for_bit_and_seeds_differ() -> None:
    for kind in TYPES:
        a, b = world_spec(_world(kind)), world_spec(_world(kind))
        assert a.to_xml() == b.to_xml(), kind
        ma, mb = a.compile(), b.compile()
        for field in ("geom_size", "geom_pos", "geom_quat", "geom_type"):
            assert getattr(ma, field).tobytes() == getattr(mb, field).tobytes()
    one = world_spec(_world("cluttered", seed=1)).to_xml()
    assert one != world_spec(_world("cluttered", seed=2)).to_xml()


CLUTTER = '[world]\ntype = "cluttered"\ncount = 30\nseed = 5\nshape = "cylinder"\n'


def test_a_robot_placed_in_an_obstacle_is_refused_naming_it(tmp_path: Path) -> None:
    obstacle = _world("cluttered", count=30, seed=5, shape="cylinder").layout().shapes[7]
    path = _scenario(tmp_path, CLUTTER, _robot((obstacle.x, obstacle.y), (9.0, 8.0)))
    with pytest.raises(InputError, match="inside the wall 'obstacle7'") as err:
        Episode(load_scenario(path))
    assert err.value.field == "robots[0].start" and err.value.file == str(path)
    code, lines = _cli(["run", str(path), "--no-record"])
    assert code == 2 and len(lines) == 1 and "robots[0].start: inside the wall" in lines[0]


def test_a_start_behind_the_corner_walls_and_a_human_through_them_are_refused(tmp_path) -> None:
    corner = '[world]\ntype = "blind_corner"\nshape = "L"\nwidth = 2.0\n'
    behind = _scenario(tmp_path, corner, _robot((-4.0, 3.0), (0.0, 4.0)))
    with pytest.raises(InputError, match="behind the walls of the blind_corner world") as err:
        Episode(load_scenario(behind))
    assert err.value.field == "robots[0].start"
    walker = (
        '[[humans]]\ntype = "waypoints"\nstart = [0.0, 6.0]\nwaypoints = [[-5.0, 0.0]]\n'
        "speeds = [1.0]\n"
    )  # cuts across the corner's inner walls
    through = _scenario(tmp_path, corner, _robot((-6.0, 0.0), (0.0, 5.0)), walker, "h")
    with pytest.raises(InputError, match="runs into a wall or obstacle") as err:
        Episode(load_scenario(through))
    assert err.value.field == "humans[0]"


BAD = [
    ('[world]\ntype = "doorway"\ndoor_width = 9.0\n', "world.door_width", "wider than the wall"),
    ('[world]\ntype = "doorway"\ndoor_y = 3.9\n', "world.door_y", "past the side walls"),
    ('[world]\ntype = "doorway"\nwall_x = 7.9\n', "world.wall_x", "less than 0.5 m of floor"),
    ('[world]\ntype = "cluttered"\ncount = 200\nsize = [1.0, 2.0]\n', "world.count", "fit"),
    ('[world]\ntype = "room"\nboxes = 40\n', "world.boxes", "fit"),
    ('[world]\ntype = "room"\npillars = 100\n', "world.pillars", "grid"),
    ('[world]\ntype = "blind_corner"\narm = 1.5\n', "world.arm", "beyond the junction"),
    ('[world]\ntype = "cluttered"\nkeep_out = [[0.0, 0.0]]\n', "world.keep_out[0]", "expected 3"),
    ('[world]\ntype = "cluttered"\nlanes = [[0, 0, 1, 1, -1]]\n', "world.lanes[0]", "r >= 0"),
    ('[world]\ntype = "cluttered"\nsize = [0.5, 0.2]\n', "world.size", "least > largest"),
    ('[world]\ntype = "moon"\n', "world.type", "'moon' is not one of 'corridor'"),
    ("[world]\nwidth = 3.0\n", "world.type", "missing required field"),
    ('[world]\ntype = "corridor"\nwidht = 3.0\n', "world.widht", "unknown field (valid: length"),
    ('[world]\ntype = "corridor"\nwidth = -1.0\n', "world.width", "out of range"),
    ('[world]\ntype = "corridor"\nwidth = "wide"\n', "world.width", "expected a number"),
    ('world = "moon"\n', "world", "unknown world 'moon'"),
]


@pytest.mark.parametrize(("world", "field", "words"), BAD)
def test_bad_world_parameters_are_one_line_exit_2_and_nothing_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, world: str, field: str, words: str
) -> None:
    path = _scenario(tmp_path, world, _robot((-3.0, 0.0), (3.0, 0.0)))
    monkeypatch.chdir(tmp_path)
    code, lines = _cli(["run", str(path), "--metrics", "m.json"])
    assert code == 2 and len(lines) == 1, lines
    assert lines[0].startswith(f"error: {path}: {field}: ") and words in lines[0], lines
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no runs/, no m.json


def test_a_corridor_narrower_than_the_robot_is_refused_when_built(tmp_path: Path) -> None:
    world = '[world]\ntype = "corridor"\nwidth = 0.42\n'
    path = _scenario(tmp_path, world, _robot((-3.0, 0.0), (3.0, 0.0)))
    code, lines = _cli(["run", str(path), "--no-record"])
    assert code == 2 and len(lines) == 1
    assert f"error: {path}: world.width: 0.42 m is narrower than a robot (0.4 m wide" in lines[0]


DOOR = '[world]\ntype = "doorway"\ndoor_width = 1.4\ndoor_y = 0.5\n'


def test_a_world_table_round_trips_and_episodes_reuse_equal_worlds(tmp_path: Path) -> None:
    path = _scenario(tmp_path, DOOR, _robot((-5.0, 0.5), (5.0, 0.5)))
    s = load_scenario(path)
    assert s.world == layout_class("doorway")(door_width=1.4, door_y=0.5)
    import tomllib

    again = parse_scenario(tomllib.loads(scenario_toml(s)), s.source, s.name)
    assert again == s and hash(again.world) == hash(s.world)
    episode = Episode(s)
    assert episode.load(again) is episode  # the same world: reused
    wider = DOOR.replace("1.4", "1.5")
    other = load_scenario(_scenario(tmp_path, wider, _robot((-5.0, 0.5), (5.0, 0.5)), name="o"))
    assert episode.load(other) is not episode


def test_a_robot_blind_to_an_obstacle_touches_it_and_the_contact_is_a_wall_collision(
    tmp_path: Path,
) -> None:
    world = '[world]\ntype = "room"\npillars = 1\nboxes = 0\npillar_size = 0.4\n'
    blind = "[perception]\nwall_range = 0.001\n"
    path = _scenario(tmp_path, world + blind, _robot((-4.0, 0.0), (4.0, 0.0)))
    m = Episode(load_scenario(path), "goal").run().metrics
    assert m["robots"][0]["collisions"]["wall"] >= 1 and not m["success"]
    seeing = _scenario(tmp_path, world, _robot((-4.0, 0.0), (4.0, 0.0)), name="s")
    m = Episode(load_scenario(seeing), "goal").run().metrics
    assert m["robots"][0]["collisions"]["wall"] == 0


def test_the_shipped_string_worlds_still_load_as_names() -> None:
    assert load_scenario("corridor").world == "corridor"
    assert load_scenario("sharp_turn").world == "open"
    assert build_scene("corridor").world == "corridor"


@dataclasses.dataclass(frozen=True)
class _OnePillar:
    """A test-only world type: one square pillar of half side `size` at the origin."""

    name: ClassVar[str] = "test_pillar"
    summary: ClassVar[str] = "test only: one pillar"
    size: float = param(0.5, gt=0.0, le=5.0, unit="m", doc="half side of the pillar")

    def __post_init__(self) -> None:
        check_ranges(self)

    def layout(self) -> Layout:
        return Layout("test_pillar", (-8.0, 8.0, -8.0, 8.0), (-6.0, 6.0, -6.0, 6.0),
                      (Box("pillar", 0.0, 0.0, self.size, self.size),))  # fmt: skip


@pytest.fixture
def one_pillar():
    layouts.register(_OnePillar)
    yield _OnePillar.name
    layouts._TYPES.unregister(_OnePillar.name)


def test_a_registered_world_type_is_a_scenario_world_with_no_other_edit(one_pillar, tmp_path):
    world = f'[world]\ntype = "{one_pillar}"\nsize = 0.4\n'
    s = load_scenario(_scenario(tmp_path, world, _robot((-4.0, 0.0), (4.0, 0.0))))
    assert s.world == _OnePillar(size=0.4)
    episode = Episode(s)
    assert [episode.scene.model.geom(int(g)).name for g in episode.scene.wall_geom_ids] == [
        "pillar"
    ]
    inside = _scenario(tmp_path, world, _robot((0.1, 0.0), (4.0, 0.0)), name="in")
    with pytest.raises(InputError, match="inside the wall 'pillar'"):
        Episode(load_scenario(inside))
