"""Recordings read back with rerun's own reader: layout, per-step values, events, faults, size.

The scene is a small real MuJoCo model built here (three wheeled robots, two mocap humans, a floor
and a wall, named with the project's prefixes) driven by a real closed loop: S-NOD opinions from
`dynamics.rk4_step` steer the wheels through velocity actuators, and `dynamics.SpikeDetector`
marks the spike onsets, so the recording is checked against values produced during the run.
"""

from __future__ import annotations

import types
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import assert_rrd_verifies
from rerun.chunk import RrdReader

from snod_mujoco.dynamics import SpikeDetector, rk4_step
from snod_mujoco.errors import InputError
from snod_mujoco.recording import (
    Recording,
    entity_paths,
    read_column,
    read_events,
    read_scalars,
    robot_color,
)

PHYSICS_DT = 0.002  # [s]
SUBSTEPS = 10  # control at 50 Hz over 500 Hz physics, as DESIGN.md sec. 7 advises

ROBOT = """
  <body name="robot{i}/base" pos="0 {y} 0.06">
    <freejoint name="robot{i}/root"/>
    <geom name="robot{i}/chassis" type="box" size="0.15 0.1 0.03" mass="2" group="2"
          contype="0" conaffinity="0"/>
    <geom name="robot{i}/chassis_collision" type="box" size="0.15 0.1 0.03" group="3"/>
    <geom name="robot{i}/caster" type="sphere" size="0.03" pos="-0.12 0 -0.03" friction="0 0 0"/>
    <body name="robot{i}/left_wheel" pos="0.05 0.12 -0.01">
      <joint name="robot{i}/left" type="hinge" axis="0 1 0"/>
      <geom name="robot{i}/left_tyre" type="cylinder" size="0.05 0.015"
            quat="0.7071068 0.7071068 0 0" rgba="0.1 0.1 0.1 1"/>
    </body>
    <body name="robot{i}/right_wheel" pos="0.05 -0.12 -0.01">
      <joint name="robot{i}/right" type="hinge" axis="0 1 0"/>
      <geom name="robot{i}/right_tyre" type="cylinder" size="0.05 0.015"
            quat="0.7071068 0.7071068 0 0" rgba="0.1 0.1 0.1 1"/>
    </body>
  </body>"""
HUMAN = """
  <body name="human{j}/body" mocap="true" pos="6 {y} 0">
    <geom name="human{j}/torso" type="capsule" size="0.2 0.5" pos="0 0 1.0"
          contype="0" conaffinity="0"/>
    <geom name="human{j}/head" type="sphere" size="0.12" pos="0 0 1.8"
          contype="0" conaffinity="0"/>
  </body>"""


def make_scene(n_robots: int = 3, n_humans: int = 2) -> types.SimpleNamespace:
    """The stand-in for scene.py's object: a compiled model, its data and the cached ids."""
    bodies = "".join(ROBOT.format(i=i, y=1.5 * (i - 1)) for i in range(n_robots))
    bodies += "".join(HUMAN.format(j=j, y=2.0 * j - 1.0) for j in range(n_humans))
    motors = "".join(
        f'<velocity name="robot{i}/{s}_motor" joint="robot{i}/{s}" kv="0.5" ctrlrange="-20 20"/>'
        for i in range(n_robots)
        for s in ("left", "right")
    )
    xml = f"""<mujoco>
  <option timestep="{PHYSICS_DT}" integrator="implicitfast"/>
  <worldbody>
    <geom name="floor" type="plane" size="10 5 0.1" rgba="0.8 0.8 0.8 1"/>
    <geom name="wall_north" type="box" size="10 0.1 0.5" pos="0 5 0.5"/>{bodies}
  </worldbody>
  <actuator>{motors}</actuator>
</mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)

    def body(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

    return types.SimpleNamespace(
        model=model,
        data=data,
        robot_names=[f"robot{i}" for i in range(n_robots)],
        robot_body_ids=np.array([body(f"robot{i}/base") for i in range(n_robots)]),
        human_names=[f"human{j}" for j in range(n_humans)],
        human_body_ids=np.array([body(f"human{j}/body") for j in range(n_humans)]),
        goals=np.array([[8.0, 1.5 * (i - 1)] for i in range(n_robots)]),
    )


def run_loop(
    path: Path,
    steps: int,
    *,
    flush_every: int = 64,
    fail_at: int | None = None,
    substeps: int = SUBSTEPS,
) -> dict:
    """Closed loop: humans -> wheels -> mj_step x substeps -> S-NOD -> record.

    Three robots with mutually antagonistic coupling; robot 0 gets evidence b > 0 early and
    b < 0 later, so spikes happen in both directions. Returns what the loop produced.
    """
    scene = make_scene()
    m, d = scene.model, scene.data
    n = len(scene.robot_names)
    A = np.eye(n) - 0.1 * (1.0 - np.eye(n))
    Ku, u0 = 2.3, 1.1
    z, us = np.zeros(n), np.zeros(n)
    detector = SpikeDetector(n)
    out: dict = {"t": [], "z": [], "us": [], "u": [], "gain": [], "xpos": [], "spikes": []}
    human_velocity = np.array([-0.8, 0.0, 0.0])  # [m/s] humans walk towards the robots
    ctrl_dt = PHYSICS_DT * substeps
    rec = Recording(path, scene, flush_every=flush_every, scenario="test", controller="snod")
    try:
        for k in range(steps):
            if k == fail_at:
                raise FloatingPointError("simulated failure midway")
            # Wheel speeds from (v, omega): omega follows the opinion (left > 0 turns left).
            omega = 1.5 * z
            v = 0.6  # [m/s]
            track, radius = 0.24, 0.05  # [m]
            d.ctrl[0::2] = (v - 0.5 * track * omega) / radius
            d.ctrl[1::2] = (v + 0.5 * track * omega) / radius
            d.mocap_pos[:] += human_velocity * ctrl_dt
            for _ in range(substeps):
                mujoco.mj_step(m, d)
            t = d.time
            b = np.zeros(n)
            b[0] = 0.3 if 0.5 <= t < 3.0 else (-0.3 if 4.5 <= t < 7.0 else 0.0)
            u = np.full(n, u0)
            z, us = rk4_step(z, us, ctrl_dt, A=A, u=u, Ku=Ku, Kus=16.0, tau_z=0.2, tau_us=2.0, b=b)
            gain = u - us + Ku * z**2
            rec.log_step(t, d, z, us, u, gain)
            for i in np.flatnonzero(onsets := detector.update(t, z)):
                xy = d.xpos[scene.robot_body_ids[i], :2]
                rec.log_spike(t, int(i), int(onsets[i]), xy)
                out["spikes"].append((t, int(i), int(onsets[i]), xy.copy()))
            for key, val in (("t", t), ("z", z), ("us", us), ("u", u), ("gain", gain)):
                out[key].append(np.copy(val))
            out["xpos"].append(d.xpos.copy())
    finally:
        rec.close()
    out = {k: (np.array(v) if k != "spikes" else v) for k, v in out.items()}
    out["scene"] = scene
    return out


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """One 8 s recorded run (400 control steps, not a multiple of the 64-step chunks)."""
    path = tmp_path_factory.mktemp("rec") / "run.rrd"
    produced = run_loop(path, 400)
    return path, produced


def test_entity_paths_exist(run: tuple[Path, dict]) -> None:
    path, _ = run
    paths = entity_paths(path)
    expected = {"world/env/floor", "world/env/wall_north", "world/goals", "events/log"}
    for r in ("robot0", "robot1", "robot2"):
        expected |= {
            f"world/robots/{r}/base",
            f"world/robots/{r}/left_wheel",
            f"opinion/spikes/{r}",
        }
    expected |= {"opinion/z", "opinion/u_s", "attention/u", "attention/gain"}
    for h in ("human0", "human1"):
        expected |= {f"world/humans/{h}/body"}
    expected.add("world/trajectories")
    assert expected <= paths, expected - paths
    # The collision-only geom (group 3) is hidden behind the visual one, as in MuJoCo's viewer.
    assert "world/robots/robot0/base/chassis_collision" not in paths


def test_series_have_one_row_per_control_step_equal_to_the_controller(
    run: tuple[Path, dict],
) -> None:
    path, produced = run
    for entity, key in (
        ("opinion/z", "z"),
        ("opinion/u_s", "us"),
        ("attention/u", "u"),
        ("attention/gain", "gain"),
    ):
        t, v = read_scalars(path, entity)
        assert len(t) == len(produced["t"]) == 400
        assert v.shape == (400, 3)  # one series per robot
        # sim_time is stored in integer nanoseconds: 0.5 ns rounding at most.
        np.testing.assert_allclose(t, produced["t"], rtol=0, atol=1e-9)
        # Scalars are float64 in the file: the values must come back bit-identical.
        np.testing.assert_array_equal(v, produced[key])


def test_buffers_reach_the_file_in_chunks_of_flush_every(run: tuple[Path, dict]) -> None:
    path, _ = run
    rows = [
        chunk.num_rows
        for chunk in RrdReader(str(path)).stream()
        if chunk.entity_path == "/opinion/z" and not chunk.is_static
    ]
    assert rows == [64] * 6 + [16]  # 400 steps: six full chunks, the rest written by close()


def test_identical_runs_record_identical_data(tmp_path: Path) -> None:
    a, b = tmp_path / "a.rrd", tmp_path / "b.rrd"
    run_loop(a, 80)
    run_loop(b, 80)
    for entity in ("opinion/z", "attention/gain"):
        ta, va = read_scalars(a, entity)
        tb, vb = read_scalars(b, entity)
        np.testing.assert_array_equal(ta, tb)
        np.testing.assert_array_equal(va, vb)
    _, pa = read_column(a, "world/robots/robot1/left_wheel", "Transform3D:quaternion")
    _, pb = read_column(b, "world/robots/robot1/left_wheel", "Transform3D:quaternion")
    assert pa == pb


def test_spike_events_match_the_spike_counts(run: tuple[Path, dict]) -> None:
    path, produced = run
    spikes = produced["spikes"]
    ups = [s for s in spikes if s[2] > 0]
    downs = [s for s in spikes if s[2] < 0]
    assert ups and downs, "the run must spike both ways, or this test checks nothing"
    events = [e for e in read_events(path) if "spike" in e[2]]
    assert len(events) == len(spikes)
    for (t, level, text), (ts, i, direction, _) in zip(events, sorted(spikes), strict=True):
        word = "up" if direction > 0 else "down"
        assert text.startswith(f"robot{i}: spike {word}")
        assert text.endswith(f"at {ts:.2f} s")
        assert level == "INFO"
        assert abs(t - ts) <= 1e-9
    for i in range(3):
        mine = [s for s in spikes if s[1] == i]
        t3, pos = read_column(path, f"world/events/spikes/robot{i}", "Points3D:positions")
        assert len(t3) == len(mine)
        for p, s in zip(pos, mine, strict=True):  # marker sits on the path where it decided
            np.testing.assert_allclose(p[0][:2], s[3], atol=1e-6)  # float32 positions
        tz, zval = read_scalars(path, f"opinion/spikes/robot{i}")
        assert len(tz) == len(mine)
        assert all(abs(zv) > 0.5 for zv in zval[:, 0])  # dots on z beyond the onset threshold


def test_static_geometry_has_one_entry_per_robot_and_human(run: tuple[Path, dict]) -> None:
    path, produced = run
    scene = produced["scene"]
    robots, humans = set(), set()
    static_geoms: dict[str, int] = {}
    for chunk in RrdReader(str(path)).stream():
        parts = chunk.entity_path.strip("/").split("/")
        if parts[:2] == ["world", "robots"]:
            robots.add(parts[2])
        if parts[:2] == ["world", "humans"]:
            humans.add(parts[2])
        if chunk.is_static and parts[0] == "world" and len(parts) == 5:
            static_geoms[parts[2]] = static_geoms.get(parts[2], 0) + 1
    assert robots == set(scene.robot_names)
    assert humans == set(scene.human_names)
    # Per robot: chassis, caster and two tyres; per human: torso and head.
    assert static_geoms == {"robot0": 4, "robot1": 4, "robot2": 4, "human0": 2, "human1": 2}
    chassis = _static_rows(path, "world/robots/robot1/base/chassis")
    rgba = chassis["Boxes3D:colors"][0][0]
    assert [(rgba >> s) & 0xFF for s in (24, 16, 8)] == list(robot_color(1))
    # Only the chassis is tinted; the caster keeps the model's default grey-blue.
    caster = _static_rows(path, "world/robots/robot1/base/caster")["Ellipsoids3D:colors"][0][0]
    assert [(caster >> s) & 0xFF for s in (24, 16, 8)] != list(robot_color(1))


def _static_rows(path: Path, entity: str) -> dict:
    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path == "/" + entity and chunk.is_static:
            return chunk.to_record_batch().to_pydict()
    raise AssertionError(f"no static chunk for {entity}")


def test_geoms_are_placed_as_in_mujoco(run: tuple[Path, dict]) -> None:
    path, _ = run
    # MuJoCo capsule: centre 1.0 m up, half-length 0.5 m; rerun's capsule starts at one end.
    torso = _static_rows(path, "world/humans/human0/body/torso")
    np.testing.assert_allclose(torso["Capsules3D:translations"][0][0], [0, 0, 0.5], atol=1e-6)
    np.testing.assert_allclose(torso["Capsules3D:lengths"][0][0], 1.0, atol=1e-6)
    # Floor: world frame, 10 x 5 m half-extents, top face at z = 0.
    floor = _static_rows(path, "world/env/floor")
    half = floor["Boxes3D:half_sizes"][0][0]
    centre = floor["Boxes3D:centers"][0][0]
    np.testing.assert_allclose(half[:2], [10, 5], atol=1e-6)
    assert abs(centre[2] + half[2]) < 1e-6


def test_body_poses_and_paths_follow_the_simulation(run: tuple[Path, dict]) -> None:
    path, produced = run
    scene = produced["scene"]
    xpos = produced["xpos"]
    for i, b in enumerate(scene.robot_body_ids):
        t, tr = read_column(path, f"world/robots/robot{i}/base", "Transform3D:translation")
        assert len(t) == 400
        # Translations are float32 in rerun: ~1e-7 relative at a few metres.
        np.testing.assert_allclose(np.array([r[0] for r in tr]), xpos[:, b], atol=1e-5)
        _, strips = read_column(path, "world/trajectories", "LineStrips3D:strips")
        assert all(len(row) == 5 for row in strips)  # 3 robots and 2 humans per step
        segs = np.array([row[i] for row in strips])  # robot i's segments (steps, 2, 3)
        np.testing.assert_allclose(segs[:, 1, :2], xpos[:, b, :2], atol=1e-5)
        # Each segment starts where the previous one ended, across chunk boundaries too.
        np.testing.assert_array_equal(segs[1:, 0], segs[:-1, 1])
    assert np.ptp(xpos[:, scene.robot_body_ids[0], 0]) > 1.0  # the robots did drive


def test_rerun_verify_accepts_the_file_and_the_blueprint_is_embedded(
    run: tuple[Path, dict],
) -> None:
    path, _ = run
    assert_rrd_verifies(path)
    assert RrdReader(str(path)).blueprints(), "the default blueprint must travel with the file"


def test_error_midway_leaves_a_valid_recording_of_what_was_simulated(tmp_path: Path) -> None:
    path = tmp_path / "fail.rrd"
    with pytest.raises(FloatingPointError):
        run_loop(path, 400, flush_every=64, fail_at=150)
    t, _ = read_scalars(path, "opinion/z")
    assert len(t) == 150  # two full chunks plus the 22 steps still buffered at the failure
    assert_rrd_verifies(path)


def test_bad_input_leaves_no_file(tmp_path: Path) -> None:
    scene = make_scene(1, 1)
    with pytest.raises(InputError, match="--save"):
        Recording(tmp_path / "run.txt", scene)
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    with pytest.raises(InputError, match="--save"):
        Recording(blocker / "run.rrd", scene)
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


def test_close_is_idempotent_and_collisions_are_marked(tmp_path: Path) -> None:
    scene = make_scene(2, 1)
    path = tmp_path / "hit.rrd"
    rec = Recording(path, scene)
    zero = np.zeros(2)
    rec.log_step(0.02, scene.data, zero, zero, zero, zero)
    rec.log_collision(0.02, 1, "human", "human0/body", [1.0, 2.0])
    rec.close()
    rec.close()
    with pytest.raises(RuntimeError):
        rec.log_step(0.04, scene.data, zero, zero, zero, zero)
    t, pos = read_column(path, "world/events/collisions", "Points3D:positions")
    np.testing.assert_allclose(t, [0.02], atol=1e-9)
    np.testing.assert_allclose(pos[0][0][:2], [1.0, 2.0], atol=1e-6)
    (event,) = read_events(path)
    assert event[1] == "WARN"
    assert event[2] == "robot1: collision with human human0/body at 0.02 s"


def test_thirty_second_three_robot_recording_stays_under_5_mb(tmp_path: Path) -> None:
    # 100 Hz control (the top of DESIGN.md's 50-100 Hz range) is the largest recording.
    path = tmp_path / "long.rrd"
    produced = run_loop(path, 3000, flush_every=500, substeps=5)
    assert abs(produced["t"][-1] - 30.0) < 1e-6
    size = path.stat().st_size
    assert size < 5 * 1024 * 1024, f"{size / 2**20:.2f} MiB"
