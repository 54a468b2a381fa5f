"""Recordings read back with rerun's own reader: layout, per-step values, events, faults, size.

Every recording here is of a real `sim.Episode` run of a shipped scenario (the one closed loop,
with the shipped robot, human and world models). A capture observer placed before the
`RecordingObserver` keeps what each control period produced (times, z, u_s, u, gain, MuJoCo body
poses, spike onsets, collision events), and the file is checked against that. Expected layout
(entities, geoms, colours, placements) is derived from the compiled MuJoCo model.
"""

from __future__ import annotations

import dataclasses
import types
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import assert_rrd_verifies
from rerun.chunk import RrdReader

from snod_mujoco.control.opinion import OPINION_TELEMETRY
from snod_mujoco.core.errors import InputError
from snod_mujoco.recording import (
    Recording,
    RecordingObserver,
    entity_paths,
    panels,
    read_column,
    read_events,
    read_scalars,
    robot_color,
)
from snod_mujoco.recording import record as record_episode
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

SCENARIO = "team_disagree"  # three robots, two humans, the open world
DURATION = 10.0  # [s] both spike directions happen before 10 s (asserted below)
FLUSH_EVERY = 32  # control steps per chunk: the run's step count is not a multiple of it
FAIL_AT = 75  # control step at which the faulty run raises (not a multiple of FLUSH_EVERY)
F32 = float(np.finfo(np.float32).eps)  # rerun stores poses and positions as float32

# The opinion controllers' series (snod, nod, goal: the shipped ones), their entity layout.
SERIES = panels(OPINION_TELEMETRY).entities


CAPTURED = ("t", "z", "us", "u", "gain", "v", "omega", "clearance", "xpos", "xquat", "positions")


class Capture:
    """Observer keeping what every control period produced, as the episode produced it."""

    def start(self, episode: Episode) -> None:
        self.rows: dict[str, list] = {k: [] for k in CAPTURED}
        self.spikes: list[tuple[float, int, int, np.ndarray, float]] = []
        self.events: list = []

    def step(self, episode: Episode, info) -> None:
        out, data = info.output.report, episode.scene.data
        command = info.output.command
        for key, val in (
            ("t", info.t),
            ("z", out.z),
            ("us", out.us),
            ("u", out.u),
            ("gain", out.gain),
            ("v", command.v),
            ("omega", command.omega),
            ("clearance", episode.proximity.clearance()),
            ("xpos", data.xpos),
            ("xquat", data.xquat),
            ("positions", info.positions),
        ):
            self.rows[key].append(np.array(val, copy=True))
        for i in np.flatnonzero(out.spikes):
            direction = int(out.spikes[i])
            self.spikes.append((info.t, int(i), direction, info.positions[i].copy(), out.z[i]))
        self.events.extend(info.events)

    def close(self, episode: Episode) -> None:
        pass

    def __getitem__(self, key: str) -> np.ndarray:
        return np.array(self.rows[key])


class FailAt:
    """Observer that raises at control step k, as a run failing midway would."""

    def __init__(self, k: int) -> None:
        self.k = k

    def start(self, episode: Episode) -> None:
        pass

    def step(self, episode: Episode, info) -> None:
        if info.k == self.k:
            raise FloatingPointError("simulated failure midway")

    def close(self, episode: Episode) -> None:
        pass


def record(
    path: Path,
    scenario: str = SCENARIO,
    *,
    controller: str | None = None,
    duration: float | None = DURATION,
    flush_every: int = FLUSH_EVERY,
) -> types.SimpleNamespace:
    """Run an Episode of a shipped scenario with a capture observer and a recording."""
    episode = Episode(load_scenario(scenario), controller)
    capture = Capture()
    observers = [capture, RecordingObserver(path, flush_every=flush_every)]
    result = episode.run(duration=duration, observers=observers)
    return types.SimpleNamespace(path=path, episode=episode, capture=capture, result=result)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> types.SimpleNamespace:
    """One recorded team_disagree run under S-NOD: DURATION s at the scenario's control rate."""
    return record(tmp_path_factory.mktemp("rec") / "run.rrd")


@pytest.fixture(scope="module")
def corridor(tmp_path_factory: pytest.TempPathFactory) -> types.SimpleNamespace:
    """A short recorded run in the corridor world (walls)."""
    return record(tmp_path_factory.mktemp("rec") / "corridor.rrd", "corridor", duration=1.0)


# ------------------------------------------------------------------- the model's own layout


def _name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, obj, i) or ""


def _viewer_geoms(model: mujoco.MjModel, body: int) -> list[int]:
    """Geoms of `body` that MuJoCo's viewer shows by default: groups 0-2, not transparent."""
    first, n = model.body_geomadr[body], model.body_geomnum[body]
    return [
        g
        for g in range(first, first + n)
        if model.geom_group[g] <= 2 and (model.geom_rgba[g][3] > 0 or model.geom_matid[g] >= 0)
    ]


def _agent_bodies(model: mujoco.MjModel, agent: str) -> list[int]:
    """Bodies of a robot or human: those named f"{agent}/..."."""
    return [
        b
        for b in range(model.nbody)
        if _name(model, mujoco.mjtObj.mjOBJ_BODY, b).startswith(f"{agent}/")
    ]


def _local(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int, agent: str) -> str:
    """Name of a body or geom inside its agent's model (without the "robot0/" prefix)."""
    name = _name(model, obj, i)
    assert name.startswith(f"{agent}/"), name
    return name[len(agent) + 1 :]


def _agents(scene) -> list[tuple[str, str]]:
    """(entity root, agent name) of every robot and human."""
    return [(f"world/robots/{n}", n) for n in scene.robot_names] + [
        (f"world/humans/{n}", n) for n in scene.human_names
    ]


def _expected_geom_entities(scene) -> dict[str, set[str]]:
    """Per agent, the static geom entities the model calls for."""
    m = scene.model
    expected: dict[str, set[str]] = {}
    for root, agent in _agents(scene):
        expected[agent] = {
            f"{root}/{_local(m, mujoco.mjtObj.mjOBJ_BODY, b, agent)}/"
            + _local(m, mujoco.mjtObj.mjOBJ_GEOM, g, agent)
            for b in _agent_bodies(m, agent)
            for g in _viewer_geoms(m, b)
        }
    return expected


def _env_entities(scene) -> set[str]:
    """world/env/<geom> for every drawn geom fixed to the world."""
    m = scene.model
    return {
        f"world/env/{_name(m, mujoco.mjtObj.mjOBJ_GEOM, g)}"
        for b in range(m.nbody)
        if m.body_weldid[b] == 0
        for g in _viewer_geoms(m, b)
    }


def _body_entity(scene, body: int) -> str:
    m = scene.model
    for root, agent in _agents(scene):
        if body in _agent_bodies(m, agent):
            return f"{root}/{_local(m, mujoco.mjtObj.mjOBJ_BODY, body, agent)}"
    raise AssertionError(f"body {body} belongs to no robot or human")


def _geom_id(scene, agent: str, geom: str) -> int:
    return mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, f"{agent}/{geom}")


def _static_rows(path: Path, entity: str) -> dict:
    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path == "/" + entity and chunk.is_static:
            return chunk.to_record_batch().to_pydict()
    raise AssertionError(f"no static chunk for {entity}")


def _static_rgb(path: Path, entity: str) -> list[int]:
    """The RGB of a static geom entity, whatever its archetype (colours are packed RGBA u32)."""
    rows = _static_rows(path, entity)
    (key,) = [k for k in rows if k.endswith(":colors")]
    rgba = rows[key][0][0]
    return [(rgba >> s) & 0xFF for s in (24, 16, 8)]


def _model_rgb(model: mujoco.MjModel, g: int) -> list[int]:
    return [round(c * 255) for c in model.geom_rgba[g][:3]]


def _chunk_rows(path: Path, entity: str) -> list[int]:
    return [
        chunk.num_rows
        for chunk in RrdReader(str(path)).stream()
        if chunk.entity_path == "/" + entity and not chunk.is_static
    ]


# ------------------------------------------------------------------------------------ tests


def test_entity_paths_exist(run: types.SimpleNamespace, corridor: types.SimpleNamespace) -> None:
    scene = run.episode.scene
    paths = entity_paths(run.path)
    expected = {"world/goals", "world/trajectories", "events/log", *SERIES}
    expected |= {"world/env/floor"} | _env_entities(scene)
    spiked = {i for _, i, _, _, _ in run.capture.spikes}
    assert spiked == set(range(len(scene.robot_names))), "every robot must spike in this run"
    for r in scene.robot_names:
        expected |= {f"world/robots/{r}/chassis", f"world/robots/{r}/left_wheel"}
        expected |= {f"world/robots/{r}/right_wheel", f"opinion/spikes/{r}"}
        expected |= {f"world/events/spikes/{r}"}
        expected |= {_body_entity(scene, b) for b in _agent_bodies(scene.model, r)}
        expected |= _expected_geom_entities(scene)[r]
    for h in scene.human_names:
        expected |= {f"world/humans/{h}/human"} | _expected_geom_entities(scene)[h]
    assert expected <= paths, expected - paths
    # Collision-only geoms (group 3) stay hidden behind the visual ones, as in MuJoCo's viewer.
    m = scene.model
    hidden = {
        f"{_body_entity(scene, b)}/{_local(m, mujoco.mjtObj.mjOBJ_GEOM, g, agent)}"
        for _, agent in _agents(scene)
        for b in _agent_bodies(m, agent)
        for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b])
        if m.geom_group[g] == 3
    }
    assert "world/robots/robot0/chassis/chassis" in hidden  # the chassis' collision cylinder
    assert "world/humans/human0/human/body" in hidden  # the human's collision cylinder
    assert not hidden & paths, hidden & paths
    # The open world is a floor and nothing else; the corridor adds its two walls.
    assert {p for p in paths if p.startswith("world/env/")} == {"world/env/floor"}
    corridor_env = {p for p in entity_paths(corridor.path) if p.startswith("world/env/")}
    assert corridor_env == _env_entities(corridor.episode.scene)
    assert {"world/env/floor", "world/env/wall_left", "world/env/wall_right"} <= corridor_env


def test_series_have_one_row_per_control_step_equal_to_the_controller(
    run: types.SimpleNamespace,
) -> None:
    cap, result, ep = run.capture, run.result, run.episode
    steps = round(DURATION / ep.dt)
    # The capture sees the episode's own values.
    np.testing.assert_array_equal(cap["t"], result.t)
    for key in ("z", "us", "u"):
        np.testing.assert_array_equal(cap[key], getattr(result, key))
    keys = {"opinion/z": "z", "opinion/u_s": "us", "attention/u": "u", "attention/gain": "gain",
            "command/v": "v", "command/omega": "omega", "clearance/human": "clearance"}  # fmt: skip
    assert set(keys) | {"opinion/h"} == set(SERIES)
    for entity, key in keys.items():
        t, v = read_scalars(run.path, entity)
        assert len(t) == len(cap["t"]) == steps
        assert v.shape == (steps, len(ep.scene.robot_names))  # one series per robot
        # sim_time is stored in integer nanoseconds: 0.5 ns rounding at most.
        np.testing.assert_allclose(t, cap["t"], rtol=0, atol=1e-9)
        # Scalars are float64 in the file: the values must come back bit-identical.
        np.testing.assert_array_equal(v, cap[key])


def test_buffers_reach_the_file_in_chunks_of_flush_every(run: types.SimpleNamespace) -> None:
    steps = len(run.capture["t"])
    full, rest = divmod(steps, FLUSH_EVERY)
    assert full >= 2 and rest > 0, "the run must fill several chunks and leave a partial one"
    # Full chunks while running, the rest written by close().
    assert _chunk_rows(run.path, "opinion/z") == [FLUSH_EVERY] * full + [rest]
    assert _chunk_rows(run.path, "world/robots/robot0/chassis") == [FLUSH_EVERY] * full + [rest]


def test_identical_runs_record_identical_data(tmp_path: Path) -> None:
    a, b, c = tmp_path / "a.rrd", tmp_path / "b.rrd", tmp_path / "c.rrd"
    episode = Episode(load_scenario(SCENARIO))
    record_episode(episode, a, duration=4.0)
    record_episode(episode, b, duration=4.0)  # the same episode, reset
    record_episode(Episode(load_scenario(SCENARIO)), c, duration=4.0)  # a fresh one
    for other in (b, c):
        for entity in SERIES:
            ta, va = read_scalars(a, entity)
            tb, vb = read_scalars(other, entity)
            np.testing.assert_array_equal(ta, tb)
            np.testing.assert_array_equal(va, vb)
        for entity in ("world/robots/robot1/chassis", "world/robots/robot1/left_wheel"):
            for component in ("Transform3D:translation", "Transform3D:quaternion"):
                _, pa = read_column(a, entity, component)
                _, pb = read_column(other, entity, component)
                assert pa == pb
        assert read_events(a) == read_events(other)
    _, quat = read_column(a, "world/robots/robot1/left_wheel", "Transform3D:quaternion")
    assert len({tuple(q[0]) for q in quat}) > 1, "the wheel must turn, or this checks nothing"
    assert any("spike" in text for _, _, text in read_events(a))


def test_spike_events_match_the_spike_counts(run: types.SimpleNamespace) -> None:
    path, scene = run.path, run.episode.scene
    spikes = sorted(run.capture.spikes, key=lambda s: (s[0], s[1]))
    ups = [s for s in spikes if s[2] > 0]
    downs = [s for s in spikes if s[2] < 0]
    assert ups and downs, "the run must spike both ways, or this test checks nothing"
    for i, r in enumerate(run.result.metrics["robots"]):  # the run's own spike counts
        mine = [s for s in spikes if s[1] == i]
        assert r["name"] == scene.robot_names[i]
        assert r["spikes"]["up"] == sum(s[2] > 0 for s in mine)
        assert r["spikes"]["down"] == sum(s[2] < 0 for s in mine)
    events = [e for e in read_events(path) if "spike" in e[2]]
    assert len(events) == len(spikes)
    for (t, level, text), (ts, i, direction, _, _) in zip(events, spikes, strict=True):
        word = "up" if direction > 0 else "down"
        assert text.startswith(f"{scene.robot_names[i]}: spike {word}")
        assert text.endswith(f"at {ts:.2f} s")
        assert level == "INFO"
        assert abs(t - ts) <= 1e-9
    z_on = run.episode.scenario.controller_params.opinion.z_on
    for i, name in enumerate(scene.robot_names):
        mine = [s for s in spikes if s[1] == i]
        t3, pos = read_column(path, f"world/events/spikes/{name}", "Points3D:positions")
        assert len(t3) == len(mine)
        np.testing.assert_allclose(t3, [s[0] for s in mine], rtol=0, atol=1e-9)
        for p, s in zip(pos, mine, strict=True):  # marker sits on the path where it decided
            np.testing.assert_allclose(p[0][:2], s[3], rtol=F32, atol=1e-12)
        tz, zval = read_scalars(path, f"opinion/spikes/{name}")
        assert len(tz) == len(mine)
        np.testing.assert_array_equal(zval[:, 0], [s[4] for s in mine])  # the z that spiked
        for zv, s in zip(zval[:, 0], mine, strict=True):  # dots beyond the onset threshold
            assert zv * s[2] > z_on


def test_a_spike_on_the_step_that_fills_a_chunk_keeps_its_z(
    run: types.SimpleNamespace, tmp_path: Path
) -> None:
    # Chunks sized so that the first spike's step is the last of a chunk: its z is looked up
    # after that chunk was written.
    t0, i, _, _, z = min(run.capture.spikes, key=lambda s: (s[0], s[1]))
    k = round(t0 / run.episode.dt) - 1  # step index of the spike
    assert k > 0
    again = record(tmp_path / "edge.rrd", flush_every=k + 1)
    assert _chunk_rows(again.path, "opinion/z")[0] == k + 1
    tz, zval = read_scalars(again.path, f"opinion/spikes/{run.episode.scene.robot_names[i]}")
    assert tz[0] == pytest.approx(t0, abs=1e-9)
    assert zval[0, 0] == z


def test_static_geometry_has_one_entry_per_robot_and_human(run: types.SimpleNamespace) -> None:
    path, scene = run.path, run.episode.scene
    model = scene.model
    robots, humans = set(), set()
    static_geoms: dict[str, set[str]] = {}
    for chunk in RrdReader(str(path)).stream():
        parts = chunk.entity_path.strip("/").split("/")
        if parts[:2] == ["world", "robots"]:
            robots.add(parts[2])
        if parts[:2] == ["world", "humans"]:
            humans.add(parts[2])
        if chunk.is_static and parts[0] == "world" and len(parts) == 5:
            static_geoms.setdefault(parts[2], set()).add("/".join(parts))
    assert robots == set(scene.robot_names)
    assert humans == set(scene.human_names)
    # Per robot / human: the viewer-visible geoms of each of its bodies, and no others.
    expected = _expected_geom_entities(scene)
    assert all(len(v) > 1 for v in expected.values())
    assert static_geoms == expected
    # The chassis (the largest drawn geom of the robot's root body) takes the robot's colour;
    # the root body's other geoms (caster, heading marker) and the wheels keep the model's.
    for i, name in enumerate(scene.robot_names):
        root = int(scene.robot_body_ids[i])
        root_entity = _body_entity(scene, root)
        drawn = _viewer_geoms(model, root)
        chassis = max(drawn, key=lambda g: model.geom_rbound[g])
        assert _model_rgb(model, chassis) != list(robot_color(i))
        for b in _agent_bodies(model, name):
            for g in _viewer_geoms(model, b):
                entity = (
                    f"{_body_entity(scene, b)}/{_local(model, mujoco.mjtObj.mjOBJ_GEOM, g, name)}"
                )
                want = list(robot_color(i)) if g == chassis else _model_rgb(model, g)
                assert _static_rgb(path, entity) == want, entity
        assert f"{root_entity}/chassis_visual" in expected[name]  # the shipped diffdrive


def test_geoms_are_placed_as_in_mujoco(
    run: types.SimpleNamespace, corridor: types.SimpleNamespace
) -> None:
    scene = run.episode.scene
    m = scene.model

    def close(actual, want) -> None:  # float32 in the file
        np.testing.assert_allclose(np.asarray(actual, dtype=float), want, rtol=F32, atol=1e-7)

    # A human's legs (cylinder): centred on the geom frame, length twice the half-length.
    g = _geom_id(scene, "human0", "legs_visual")
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
    legs = _static_rows(run.path, "world/humans/human0/human/legs_visual")
    close(legs["Cylinders3D:centers"][0][0], m.geom_pos[g])
    close(legs["Cylinders3D:lengths"][0][0], 2 * m.geom_size[g][1])
    close(legs["Cylinders3D:radii"][0][0], m.geom_size[g][0])
    # Torso (ellipsoid): semi-axes and centre as in the model.
    g = _geom_id(scene, "human0", "torso_visual")
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_ELLIPSOID
    torso = _static_rows(run.path, "world/humans/human0/human/torso_visual")
    close(torso["Ellipsoids3D:centers"][0][0], m.geom_pos[g])
    close(torso["Ellipsoids3D:half_sizes"][0][0], m.geom_size[g])
    # A wheel: turned about x so that its axis is the axle (MuJoCo wxyz, rerun xyzw).
    g = _geom_id(scene, "robot0", "left_wheel_visual")
    assert abs(m.geom_quat[g][1]) > 0.5  # really rotated
    wheel = _static_rows(run.path, "world/robots/robot0/left_wheel/left_wheel_visual")
    close(wheel["Cylinders3D:quaternions"][0][0], m.geom_quat[g][[1, 2, 3, 0]])
    close(wheel["Cylinders3D:centers"][0][0], m.geom_pos[g])
    # Floor plane: world frame, the model's half-extents, top face at z = 0.
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE and m.geom_size[g][0] > 0
    floor = _static_rows(run.path, "world/env/floor")
    half = np.array(floor["Boxes3D:half_sizes"][0][0])
    centre = np.array(floor["Boxes3D:centers"][0][0])
    close(half[:2], m.geom_size[g][:2])
    close(centre[:2], scene.data.geom_xpos[g][:2])
    assert abs(centre[2] + half[2]) < 1e-6
    # Corridor walls: boxes in the world frame, the model's size and place.
    cs = corridor.episode.scene
    for wall in ("wall_left", "wall_right"):
        g = mujoco.mj_name2id(cs.model, mujoco.mjtObj.mjOBJ_GEOM, wall)
        box = _static_rows(corridor.path, f"world/env/{wall}")
        close(box["Boxes3D:half_sizes"][0][0], cs.model.geom_size[g])
        close(box["Boxes3D:centers"][0][0], cs.data.geom_xpos[g])


def test_body_poses_and_paths_follow_the_simulation(run: types.SimpleNamespace) -> None:
    path, scene, cap = run.path, run.episode.scene, run.capture
    xpos, xquat = cap["xpos"], cap["xquat"]
    steps = len(xpos)
    agents = [*scene.robot_body_ids, *scene.human_body_ids]
    # Every body of every robot and human, as MuJoCo had it at the end of each period.
    for _, agent in _agents(scene):
        for b in _agent_bodies(scene.model, agent):
            entity = _body_entity(scene, b)
            t, tr = read_column(path, entity, "Transform3D:translation")
            _, q = read_column(path, entity, "Transform3D:quaternion")
            assert len(t) == steps, entity
            np.testing.assert_allclose(t, cap["t"], rtol=0, atol=1e-9)
            # Translations are float32 in rerun: ~1e-7 relative.
            np.testing.assert_allclose([r[0] for r in tr], xpos[:, b], rtol=F32, atol=1e-12)
            np.testing.assert_allclose(
                [r[0] for r in q], xquat[:, b][:, [1, 2, 3, 0]], rtol=F32, atol=1e-12
            )
    _, strips = read_column(path, "world/trajectories", "LineStrips3D:strips")
    assert len(strips) == steps
    assert all(len(row) == len(agents) for row in strips)  # robots then humans, every step
    for k, b in enumerate(agents):
        segs = np.array([row[k] for row in strips])  # agent k's segments (steps, 2, 3)
        np.testing.assert_allclose(segs[:, 1, :2], xpos[:, b, :2], rtol=F32, atol=1e-12)
        # Each segment starts where the previous one ended, across chunk boundaries too.
        np.testing.assert_array_equal(segs[1:, 0], segs[:-1, 1])
    np.testing.assert_array_equal(cap["positions"], xpos[:, scene.robot_body_ids, :2])
    assert np.ptp(xpos[:, scene.robot_body_ids[0], 0]) > 1.0  # the robots did drive
    assert np.ptp(xpos[:, scene.human_body_ids[0], 0]) > 1.0  # and the humans walk


def test_rerun_verify_accepts_the_file_and_the_blueprint_is_embedded(
    run: types.SimpleNamespace,
) -> None:
    assert_rrd_verifies(run.path)
    assert RrdReader(str(run.path)).blueprints(), "the default blueprint must travel with the file"


def test_error_midway_leaves_a_valid_recording_of_what_was_simulated(tmp_path: Path) -> None:
    path = tmp_path / "fail.rrd"
    full, rest = divmod(FAIL_AT, FLUSH_EVERY)
    assert full >= 1 and rest > 0  # written chunks and a buffer still in memory at the failure
    episode, cap = Episode(load_scenario(SCENARIO)), Capture()
    # The faulty observer sits before the recording: step FAIL_AT is simulated, not recorded.
    observers = [cap, FailAt(FAIL_AT), RecordingObserver(path, flush_every=FLUSH_EVERY)]
    with pytest.raises(FloatingPointError, match="simulated failure"):
        episode.run(duration=DURATION, observers=observers)
    assert len(cap["t"]) == FAIL_AT + 1
    t, z = read_scalars(path, "opinion/z")
    assert len(t) == FAIL_AT  # exactly the steps before the failure
    np.testing.assert_allclose(t, cap["t"][:FAIL_AT], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(z, cap["z"][:FAIL_AT])
    assert _chunk_rows(path, "opinion/z") == [FLUSH_EVERY] * full + [rest]
    before = [s for s in cap.spikes if s[0] <= cap["t"][FAIL_AT - 1]]
    assert before, "a spike before the failure must be in the file"
    assert len([e for e in read_events(path) if "spike" in e[2]]) == len(before)
    assert_rrd_verifies(path)


def test_bad_input_leaves_no_file(tmp_path: Path) -> None:
    scene = Episode(load_scenario("head_on")).scene
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")  # a file where the folder should be
    for bad in (tmp_path / "run.txt", blocker / "run.rrd"):
        with pytest.raises(InputError, match=": path: ") as err:
            Recording(bad, scene)
        assert err.value.field == "path"
    (tmp_path / "taken.rrd").mkdir()
    with pytest.raises(InputError, match="directory"):
        Recording(tmp_path / "taken.rrd", scene)
    with pytest.raises(ValueError, match="differ in length"):  # inconsistent scene
        Recording(
            tmp_path / "new" / "run.rrd",
            types.SimpleNamespace(**{**vars(scene), "human_names": []}),
        )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not_a_folder", "taken.rrd"]
    rec = Recording(tmp_path / "late.rrd", scene)  # rejected after it was opened
    rec.discard()
    assert not (tmp_path / "late.rrd").exists()


def test_close_is_idempotent(tmp_path: Path) -> None:
    episode = Episode(load_scenario("head_on"))
    path = tmp_path / "one.rrd"
    rec = Recording(
        path, episode.scene, scenario="head_on", controller="snod", telemetry=OPINION_TELEMETRY
    )
    info = episode.step()
    out = info.output.report
    rec.log_step(info.t, episode.scene.data, (out.z, out.us, out.u, out.gain))
    rec.close()
    rec.close()
    with pytest.raises(RuntimeError):
        rec.log_step(info.t, episode.scene.data, (out.z, out.us, out.u, out.gain))
    with pytest.raises(RuntimeError):
        rec.log_event("spikes", info.t, 0, 1, info.positions[0])
    with pytest.raises(RuntimeError):
        rec.log_collision(info.t, 0, "human", "human0", [0.0, 0.0])
    t, z = read_scalars(path, "opinion/z")
    np.testing.assert_allclose(t, [info.t], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(z, [out.z])
    assert_rrd_verifies(path)


def test_collisions_are_marked(tmp_path: Path) -> None:
    run = record(tmp_path / "hit.rrd", "head_on", controller="goal", duration=None)
    events = sorted(run.capture.events, key=lambda e: (e.time, e.robot))
    assert events, "the goal controller must run into the human, or this test checks nothing"
    assert any(e.kind == "human" for e in events)
    counted = sum(sum(r["collisions"].values()) for r in run.result.metrics["robots"])
    assert counted == len(events)
    t, pos = read_column(run.path, "world/events/collisions", "Points3D:positions")
    np.testing.assert_allclose(t, [e.time for e in events], rtol=0, atol=1e-9)
    for p, e in zip(pos, events, strict=True):
        np.testing.assert_allclose(p[0], e.position, rtol=F32, atol=1e-7)
    logged = [e for e in read_events(run.path) if "collision" in e[2]]
    assert len(logged) == len(events)
    for (te, level, text), e in zip(logged, events, strict=True):
        assert level == "WARN"
        assert text == f"{e.robot}: collision with {e.kind} {e.other} at {e.time:.2f} s"
        assert abs(te - e.time) <= 1e-9


@pytest.mark.parametrize("control_period", [None, 0.01], ids=["scenario_rate", "100Hz"])
def test_thirty_second_three_robot_recording_stays_under_5_mb(
    tmp_path: Path, control_period: float | None
) -> None:
    # At the scenario's control rate and at 100 Hz, the densest rate earlier designs used.
    scenario = load_scenario("team_agree")
    if control_period is not None:
        physics = dataclasses.replace(scenario.physics, control_period=control_period)
        scenario = dataclasses.replace(scenario, physics=physics)
    episode = Episode(scenario)
    path = tmp_path / "long.rrd"
    result = record_episode(episode, path, duration=30.0)  # the default chunk size
    assert len(episode.scene.robot_names) == 3
    assert len(result.t) == round(30.0 / episode.dt)
    assert abs(result.t[-1] - 30.0) < 1e-9
    assert len(read_scalars(path, "opinion/z")[0]) == len(result.t)
    size = path.stat().st_size
    assert size < 5e6, f"{size / 1e6:.2f} MB"
