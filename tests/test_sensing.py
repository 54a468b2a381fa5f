"""Sensors and the oracle perception: own state, rho / eta / eta_h against hand-computed
geometry, estimates, sources."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from snod_mujoco.core.contracts import Observations
from snod_mujoco.core.readings import SensorReadings
from snod_mujoco.humans.scripts import ConstantVelocityWalker, WaypointWalker
from snod_mujoco.perception import make_perception
from snod_mujoco.perception.oracle import OracleParams
from snod_mujoco.scenario.load import RobotPlacement
from snod_mujoco.world.mocap import MoverDriver
from snod_mujoco.world.scene import build_scene
from snod_mujoco.world.sensors import Sensors
from snod_mujoco.world.stepping import Stepper

# Robot at (1, 2) facing +y: its left is -x.
ROBOT = RobotPlacement(start=(1.0, 2.0), heading=math.pi / 2, goal=(1.0, 8.0))


def oracle(scene, reads=None):
    """The scene's sensors read by an oracle perception: call it to observe (what the loop does
    each period)."""
    sensors = Sensors(scene)
    perception = make_perception(OracleParams(), sensors.known, reads)
    return lambda: perception.perceive(sensors.read())


def standing(*points):
    return [ConstantVelocityWalker(start=p, speed=0.0) for p in points]


def stepper(scene, humans):
    """A stepper moving these humans (no contacts: every step fine)."""
    return Stepper(scene, MoverDriver(scene, humans))


def advance(scene, stepper, n):
    """n physics steps, the humans posed before each (as the loop does), then the humans posed
    for the present step and a forward pass, so the sensors describe `data.time` itself."""
    d = scene.data
    stepper.step(n)
    pos, quat, idx = stepper.humans.rows(round(d.time / scene.timestep), 1)
    d.mocap_pos[idx], d.mocap_quat[idx] = pos[0], quat[0]
    mujoco.mj_forward(scene.model, d)


def test_rho_and_eta_match_hand_geometry():
    # Ahead 2 m; 1 m to the left; behind-right at world offset (2, -2).
    scene = build_scene("open", [ROBOT], standing((1.0, 4.0), (0.0, 2.0), (3.0, 0.0)))
    obs = oracle(scene)()
    # Robot frame of a robot facing +y: x_r = world dy, y_r = -world dx.
    np.testing.assert_allclose(obs.human_rel[0], [[2, 0], [0, 1], [-2, -2]], atol=1e-9)
    np.testing.assert_allclose(obs.rho[0], [2.0, 1.0, 2 * math.sqrt(2)], atol=1e-9)
    np.testing.assert_allclose(obs.eta[0], [0.0, math.pi / 2, -3 * math.pi / 4], atol=1e-9)
    # Surface distance of two vertical cylinders: centre distance - 0.2 m - 0.25 m.
    np.testing.assert_allclose(obs.rho_surface[0], np.asarray(obs.rho[0]) - 0.45, atol=1e-12)
    assert obs.position[0] == pytest.approx((1.0, 2.0), abs=1e-9)
    assert obs.heading[0] == pytest.approx(math.pi / 2, abs=1e-9)
    assert obs.speed[0] == pytest.approx(0.0, abs=1e-6)
    assert obs.yaw_rate[0] == pytest.approx(0, abs=1e-6)
    # Standing humans: no heading yet.
    assert not any(obs.human_heading_known[0])
    assert np.isnan(obs.eta_h[0]).all() and np.isnan(obs.human_heading[0]).all()


def test_eta_h_sign_convention_by_hand():
    humans = [
        # Walks straight at the robot: eta_h = 0.
        ConstantVelocityWalker(start=(1.0, 4.0), heading=-math.pi / 2, speed=1.0),
        # Robot is at bearing 0 from it (line angle 0); heading +0.5: veers left, eta_h = +0.5.
        ConstantVelocityWalker(start=(0.0, 2.0), heading=0.5, speed=1.0),
        # Line human->robot (-2, 2) has angle 3 pi / 4; heading pi: eta_h = +pi / 4.
        ConstantVelocityWalker(start=(3.0, 0.0), heading=math.pi, speed=1.0),
        # Mirror image of the second: veers right, eta_h = -0.5.
        ConstantVelocityWalker(start=(0.0, 2.0), heading=-0.5, speed=1.0),
    ]
    scene = build_scene("open", [ROBOT], humans)
    steps, sensing = stepper(scene, humans), oracle(scene)
    advance(scene, steps, 0)
    sensing()
    advance(scene, steps, 10)
    obs = sensing()
    t = scene.data.time
    rx, ry = obs.position[0]  # (1, 2) up to ~1e-5 m of settling on the soft contacts
    expected = []
    for s in humans:
        x, y, h = s.pose_at(t)
        expected.append(math.remainder(h - math.atan2(ry - y, rx - x), 2 * math.pi))
    eta_h = obs.eta_h[0]
    np.testing.assert_allclose(eta_h, expected, atol=1e-9)
    np.testing.assert_allclose(eta_h[:2], [0.0, 0.5], atol=0.02)  # 2 cm walked: ~unchanged
    assert eta_h[2] == pytest.approx(math.pi / 4, abs=0.02)
    assert eta_h[3] == pytest.approx(-0.5, abs=0.02)
    np.testing.assert_allclose(obs.human_heading[0], [-math.pi / 2, 0.5, math.pi, -0.5], atol=1e-9)
    assert all(obs.human_heading_known[0])
    # Velocity from successive sensed positions: exactly the scripted 1 m/s on a straight walk.
    np.testing.assert_allclose(np.hypot(*np.transpose(obs.human_velocity[0])), 1.0, atol=1e-9)


def test_heading_estimate_is_kept_when_the_human_stops():
    stop = WaypointWalker(start=(1.0, 4.0), waypoints=((1.6, 4.6),), speeds=(1.0,))
    scene = build_scene("open", [ROBOT], [stop])
    steps, sensing = stepper(scene, [stop]), oracle(scene)
    advance(scene, steps, 0)
    sensing()
    advance(scene, steps, 10)
    walking = sensing()
    assert walking.human_heading[0][0] == pytest.approx(math.pi / 4, abs=1e-9)
    advance(scene, steps, 1000)  # long stopped at the waypoint
    sensing()
    advance(scene, steps, 10)
    stopped = sensing()
    np.testing.assert_allclose(stopped.human_velocity[0], 0.0, atol=1e-12)
    assert stopped.human_heading_known[0][0]
    assert stopped.human_heading[0][0] == pytest.approx(math.pi / 4, abs=1e-9)


def test_other_robots_relative_geometry_and_self_entries():
    robots = [
        RobotPlacement(start=(0.0, 0.0), heading=0.0, goal=(1, 0)),
        RobotPlacement(start=(3.0, 4.0), heading=math.pi, goal=(1, 0)),
    ]
    scene = build_scene("open", robots, [])
    obs = oracle(scene)()
    np.testing.assert_allclose(obs.robot_rel[0][1], [3.0, 4.0], atol=1e-9)
    np.testing.assert_allclose(obs.robot_rel[1][0], [3.0, 4.0], atol=1e-9)  # rotated by pi
    assert obs.robot_dist[0][1] == pytest.approx(5.0)
    assert obs.robot_dist[1][0] == pytest.approx(5.0)
    assert obs.robot_bearing[0][1] == pytest.approx(math.atan2(4, 3))
    assert np.isnan(obs.robot_rel[0][0]).all() and np.isnan(obs.robot_dist[0][0])
    assert np.isnan(obs.robot_bearing[1][1])
    assert obs.human_rel == [[], []] and obs.rho == [[], []]


def test_observations_come_from_sensors_not_from_the_state():
    scene = build_scene("open", [ROBOT], standing((1.0, 4.0)))
    sensing = oracle(scene)
    before = sensing()
    scene.data.qpos[0] += 0.5  # move the robot in the state only
    scene.data.mocap_pos[0, 0] += 0.5
    same = sensing()
    np.testing.assert_array_equal(same.human_rel, before.human_rel)
    np.testing.assert_array_equal(same.position, before.position)
    mujoco.mj_forward(scene.model, scene.data)  # sensors recomputed: now it sees the move
    moved = sensing()
    assert moved.position[0][0] == pytest.approx(1.5)


def test_observations_are_rows_per_robot_and_immutable():
    scene = build_scene(
        "open",
        [ROBOT, RobotPlacement(start=(-1.0, 0.0), heading=0.4, goal=(0, 0))],
        standing((1.0, 4.0), (2.0, -1.0)),
    )
    batch = oracle(scene)()
    assert isinstance(batch, Observations)
    for name in ("position", "human_rel", "rho", "eta", "robot_rel", "robot_dist", "heading"):
        assert len(getattr(batch, name)) == 2  # one row per robot
    assert len(batch.human_position[0]) == 2 and len(batch.rho[0]) == 2  # per human
    with pytest.raises(AttributeError):
        batch.heading = np.zeros(2)  # immutable


def test_readings_are_the_sensors_values_uninterpreted():
    robots = [ROBOT, RobotPlacement(start=(-1.0, 0.0), heading=0.4, goal=(0, 0))]
    scene = build_scene("open", robots, standing((1.0, 4.0), (2.0, -1.0)))
    m, d = scene.model, scene.data
    readings = Sensors(scene).read()
    assert isinstance(readings, SensorReadings)

    def value(name):
        adr, dim = m.sensor_adr[m.sensor(name).id], m.sensor_dim[m.sensor(name).id]
        return d.sensordata[adr : adr + dim].tolist()

    for i in range(2):
        assert readings.robot_position[i] == tuple(value(f"robot{i}/pos")[:2])
        assert readings.robot_axis[i] == tuple(value(f"robot{i}/xaxis")[:2])
        assert readings.speed[i] == value(f"robot{i}/vel")[0]
        assert readings.yaw_rate[i] == value(f"robot{i}/gyro")[2]
    for j in range(2):
        assert readings.human_position[j] == tuple(value(f"human{j}/pos")[:2])
    assert readings.time == d.time
    # The axis of the heading pi/2 and 0.4 robots, straight from framexaxis.
    assert math.atan2(*reversed(readings.robot_axis[1])) == pytest.approx(0.4, abs=1e-9)
    known = Sensors(scene).known
    assert known.goal == [[1.0, 8.0], [0.0, 0.0]]
    assert known.robot_radius == [0.2, 0.2] and known.human_radius == [0.25, 0.25]
