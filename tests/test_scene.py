"""Scene assembly: prefixes, start poses, goal markers, cached ids, stability, determinism."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import unnamed, warning_count, yaw_of

from snod_mujoco.core.errors import SimulationError
from snod_mujoco.humans.scripts import ConstantVelocityWalker, WaypointWalker
from snod_mujoco.scenario.load import RobotPlacement
from snod_mujoco.world.actuation import Actuation
from snod_mujoco.world.contacts import ContactMonitor
from snod_mujoco.world.mocap import MoverDriver
from snod_mujoco.world.scene import build_scene
from snod_mujoco.world.stepping import Stepper
from snod_mujoco.world.worlds import world_names

PLACEMENTS = [
    RobotPlacement(start=(-3.0, -1.0), heading=0.3, goal=(3.0, -1.0)),
    RobotPlacement(start=(-3.0, 0.5), heading=-0.2, goal=(3.0, 0.5)),
    RobotPlacement(start=(2.0, 1.2), heading=2.5, goal=(-3.0, 1.0)),
]
SCRIPTS = [
    ConstantVelocityWalker(start=(4.0, 0.0), heading=np.pi, speed=1.2, turns=((1.0, 2.0),)),
    WaypointWalker(start=(0.0, -1.8), waypoints=((1.0, -1.0), (0.0, 1.5)), speeds=(1.0, 0.8)),
]


def three_by_two(world: str = "open"):
    return build_scene(world, PLACEMENTS, SCRIPTS, timestep=0.002)


@pytest.mark.parametrize("world", world_names())
def test_scene_compiles_and_survives_random_wheels_with_humans(world):
    scene = three_by_two(world)
    m, d = scene.model, scene.data
    stepper = Stepper(scene, MoverDriver(scene, SCRIPTS))
    rng = np.random.default_rng(1)
    for _ in range(100):  # 2 s: random wheel commands every 20 ms, humans walking
        d.ctrl[:] = rng.uniform(*m.actuator_ctrlrange.T)
        stepper.step(10)  # no contacts watched: the humans posed before every step
        stepper.check_finite()
    assert warning_count(d) == 0
    # No robot left the floor: axle height stays at the wheel radius (5 cm; 1 cm of slack
    # covers pitching on the caster under random accelerations).
    z = d.qpos[scene.robot_qpos[:, 0] + 2]
    assert np.all(np.abs(z - 0.05) < 0.01)


def test_names_are_prefixed_and_ids_point_at_them():
    scene = three_by_two()
    m = scene.model
    assert scene.robot_names == ["robot0", "robot1", "robot2"]
    assert scene.human_names == ["human0", "human1"]
    for i, name in enumerate(scene.robot_names):
        assert m.body(int(scene.robot_body_ids[i])).name == f"{name}/chassis"
        assert m.geom(int(scene.chassis_geom_ids[i])).name == f"{name}/chassis"
        left, right = scene.actuator_ids[i]
        assert m.actuator(int(left)).name == f"{name}/left_wheel"
        assert m.actuator(int(right)).name == f"{name}/right_wheel"
        assert m.sensor_adr[m.sensor(f"{name}/pos").id] == scene.robot_pos_adr[i]
    for j, name in enumerate(scene.human_names):
        assert m.body(int(scene.human_body_ids[j])).name == f"{name}/human"
        assert m.body_mocapid[scene.human_body_ids[j]] == scene.human_mocap_ids[j]
    assert unnamed(m) == []  # every element of the assembled scene is named
    assert scene.wheel_radius == pytest.approx(0.05)
    assert scene.track_width == pytest.approx(0.34)
    assert scene.robot_radius == pytest.approx(0.2) and scene.human_radius == pytest.approx(0.25)


def test_start_poses_goals_and_human_start():
    scene = three_by_two()
    m, d = scene.model, scene.data
    for i, p in enumerate(PLACEMENTS):
        qa = scene.robot_qpos[i, 0]
        np.testing.assert_allclose(d.qpos[qa : qa + 2], p.start, atol=1e-12)
        assert yaw_of(d.qpos[qa + 3 : qa + 7]) == pytest.approx(p.heading, abs=1e-12)
        site = m.site(f"robot{i}/goal")
        np.testing.assert_allclose(d.site_xpos[site.id][:2], p.goal, atol=1e-12)
        assert m.site_group[site.id] == 2  # visual only
    np.testing.assert_allclose(scene.goals, [p.goal for p in PLACEMENTS])
    for j, script in enumerate(SCRIPTS):
        x, y, yaw = script.pose_at(0.0)
        mid = scene.human_mocap_ids[j]
        np.testing.assert_allclose(d.mocap_pos[mid], [x, y, 0.0], atol=1e-12)
        assert yaw_of(d.mocap_quat[mid]) == pytest.approx(yaw, abs=1e-12)


def test_corridor_has_two_walls_and_open_world_none():
    assert len(three_by_two("corridor").wall_geom_ids) == 2
    assert len(three_by_two("open").wall_geom_ids) == 0


def test_unknown_world_and_bad_timestep_are_rejected():
    with pytest.raises(ValueError, match="unknown world"):
        build_scene("moon", PLACEMENTS, [])
    with pytest.raises(ValueError, match="timestep"):
        build_scene("open", PLACEMENTS, [], timestep=0.0)


def test_placements_are_validated_and_normalised():
    p = RobotPlacement(start=[1, 2], heading=0, goal=[3, 4])
    assert p.start == (1.0, 2.0) and p.goal == (3.0, 4.0) and p.heading == 0.0
    with pytest.raises(ValueError, match="start"):
        RobotPlacement(start=(0.0, np.nan), heading=0.0, goal=(1.0, 1.0))
    with pytest.raises(ValueError, match="goal"):
        RobotPlacement(start=(0.0, 0.0), heading=0.0, goal=(1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="heading"):
        RobotPlacement(start=(0.0, 0.0), heading=np.inf, goal=(1.0, 1.0))


def test_timestep_is_applied_and_empty_scene_steps():
    scene = build_scene("open", [], [], timestep=0.005)
    assert scene.model.opt.timestep == 0.005
    assert Stepper(scene).step(10) == []
    assert scene.data.time == pytest.approx(0.05)


def test_check_finite_names_the_robot_with_a_nan():
    scene = three_by_two()
    stepper = Stepper(scene)
    stepper.check_finite()  # a healthy scene passes
    scene.data.qvel[scene.robot_dofs[1, 0] + 2] = np.nan
    with pytest.raises(SimulationError) as err:
        stepper.check_finite(1.25)
    assert err.value.robot == "robot1" and err.value.time == 1.25


def test_check_finite_reports_a_mujoco_warning_and_its_robot():
    """MuJoCo resets a NaN state itself and raises a warning: that must not pass silently."""
    scene = three_by_two()
    stepper = Stepper(scene)
    scene.data.qvel[scene.robot_dofs[2, 0]] = np.nan
    mujoco.mj_step(scene.model, scene.data)
    assert np.isfinite(scene.data.qvel).all()  # reset by MuJoCo ...
    with pytest.raises(SimulationError, match="BADQVEL") as err:
        stepper.check_finite()  # ... but reported
    assert err.value.robot == "robot2"


def run_ten_seconds() -> np.ndarray:
    scene = three_by_two()
    stepper = Stepper(scene, MoverDriver(scene, SCRIPTS), ContactMonitor(scene))
    act = Actuation(scene)
    rng = np.random.default_rng(7)
    for _ in range(500):  # 10 s at 50 Hz control
        act.write(rng.uniform(-0.5, 1.0, 3), rng.uniform(-2, 2, 3))
        stepper.step(10)
    return scene.data.qpos.copy()


def test_same_scene_and_commands_give_bit_identical_qpos_after_10_s():
    a, b = run_ten_seconds(), run_ten_seconds()
    assert np.array_equal(a, b)  # bit-identical, not approximately equal
    assert not np.array_equal(a, three_by_two().data.qpos)  # and it did move


def test_step_without_humans_matches_plain_mj_step():
    a, b = three_by_two(), three_by_two()
    a.data.ctrl[:] = b.data.ctrl[:] = 5.0
    Stepper(a).step(200)
    mujoco.mj_step(b.model, b.data, nstep=200)
    assert np.array_equal(a.data.qpos, b.data.qpos)
