"""Collisions from MuJoCo contacts: onset events, timing, stability; and the clearance gaps."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from conftest import warning_count

from snod_mujoco.humans.scripts import ConstantVelocityWalker, WaypointWalker
from snod_mujoco.scenario.load import RobotPlacement
from snod_mujoco.world.actuation import Actuation
from snod_mujoco.world.contacts import ContactMonitor
from snod_mujoco.world.gaps import Gaps
from snod_mujoco.world.mocap import MoverDriver
from snod_mujoco.world.scene import build_scene
from snod_mujoco.world.stepping import Stepper

STANDING_ROBOT = RobotPlacement(start=(0.0, 0.0), heading=0.0, goal=(5.0, 0.0))
TOUCH = 0.2 + 0.25  # centre distance at which chassis and human touch [m]
A_MAX = 2 * 0.6 / 0.05 / 6.6  # torque-limited acceleration: 2 wheels x 0.6 N m / r / m [m/s^2]


def run(scene, seconds, v=None, omega=None, humans=()):
    contacts = ContactMonitor(scene)
    stepper = Stepper(scene, MoverDriver(scene, humans), contacts)
    if v is not None:
        Actuation(scene).write(v, omega)
    clearance = []
    for _ in range(round(seconds / scene.timestep / 10)):
        stepper.step(10)
        stepper.check_finite()
        clearance.append(stepper.gaps.human_clearance())
    return contacts, np.array(clearance)


def test_human_walking_into_a_standing_robot_is_one_event_at_touching():
    # From x = 3 toward the robot at 1 m/s after 0.1 s: touches when its centre is at 0.45 m.
    walker = ConstantVelocityWalker(start=(3.0, 0.0), heading=math.pi, speed=1.0, delay=0.1)
    scene = build_scene("open", [STANDING_ROBOT], [walker])
    qpos0 = scene.data.qpos.copy()
    contacts, _ = run(scene, 4.0, humans=[walker])
    assert len(contacts.events) == 1
    ev = contacts.events[0]
    assert (ev.robot, ev.kind, ev.other) == ("robot0", "human", "human0")
    assert (ev.geom1, ev.geom2) == ("robot0/chassis", "human0/body")
    t_touch = 0.1 + (3.0 - TOUCH - qpos0[0]) / 1.0
    # The first step whose geometry overlaps: at most one physics step after touching.
    assert t_touch - 1e-9 <= ev.time <= t_touch + scene.timestep
    assert ev.position[0] == pytest.approx(0.2, abs=0.01)  # on the chassis front
    assert contacts.counts.tolist() == [[1, 0, 0]]
    # The human walked right through: no force, the robot neither moved nor took off.
    d = scene.data
    assert np.linalg.norm(d.qpos[:2] - qpos0[:2]) < 1e-3
    assert abs(d.qpos[2] - qpos0[2]) < 1e-3 and np.abs(d.qvel).max() < 1e-2
    assert warning_count(d) == 0


def test_robot_driving_through_a_standing_human_is_one_event_and_unimpeded():
    robot = RobotPlacement(start=(-2.0, 0.0), heading=0.0, goal=(5.0, 0.0))
    standing = ConstantVelocityWalker(start=(0.0, 0.0), speed=0.0)
    scene = build_scene("open", [robot], [standing])
    contacts, _ = run(scene, 5.0, v=[0.6], omega=[0.0], humans=[standing])
    assert [(e.kind, e.other) for e in contacts.events] == [("human", "human0")]
    d = scene.data
    # Contact without force: the robot keeps its commanded speed and course through the human.
    assert d.qvel[0] == pytest.approx(0.6, rel=0.02) and abs(d.qpos[1]) < 1e-3
    assert warning_count(d) == 0


def test_human_passing_at_0_3_m_is_no_event_and_its_clearance_is_measured():
    y = TOUCH + 0.3  # lateral offset for 0.3 m surface clearance
    walker = ConstantVelocityWalker(start=(3.0, y), heading=math.pi, speed=1.0)
    scene = build_scene("open", [STANDING_ROBOT], [walker])
    contacts, clearance = run(scene, 6.0, humans=[walker])
    assert contacts.events == []
    # Sampled every 2 cm of walking: the sampled minimum is within 0.1 mm of the true one.
    assert clearance.min() == pytest.approx(0.3, abs=0.01)
    assert clearance.min() >= 0.3 - 1e-3  # never below the true clearance (up to 1 mm)


def test_clearance_far_and_near_agree_with_mujoco_and_without_humans():
    walker = ConstantVelocityWalker(start=(6.0, 0.3), heading=math.pi, speed=1.0)
    scene = build_scene("open", [STANDING_ROBOT], [walker])
    stepper = Stepper(scene, MoverDriver(scene, [walker]), ContactMonitor(scene))
    m, d = scene.model, scene.data
    g1, g2 = int(scene.chassis_geom_ids[0]), int(scene.human_geom_ids[0])
    for _ in range(250):  # 5 s: from 5.5 m to 0.5 m of clearance, across exact_within
        stepper.step(10)
        reported = stepper.gaps.human_clearance(exact_within=1.0)[0]
        exact = mujoco.mj_geomDistance(m, d, g1, g2, 10.0, None)
        # Far pairs use the upright-cylinder closed form: equal to MuJoCo's to 1 mm.
        assert reported == pytest.approx(exact, abs=1e-3)
    none = build_scene("open", [STANDING_ROBOT], [])
    assert Gaps(none).human_clearance().tolist() == [math.inf]


def test_leaving_and_touching_again_is_a_second_event():
    # Through the robot and out the other side (0.9 m of overlap), then back through it.
    walker = WaypointWalker(start=(2.0, 0.0), waypoints=((-2.0, 0.0), (2.0, 0.0)),
                            speeds=(1.0, 1.0))  # fmt: skip
    scene = build_scene("open", [STANDING_ROBOT], [walker])
    contacts, _ = run(scene, 8.0, humans=[walker])
    assert [e.kind for e in contacts.events] == ["human", "human"]
    t1, t2 = (e.time for e in contacts.events)
    assert t1 == pytest.approx(2.0 - TOUCH, abs=0.003)
    assert t2 == pytest.approx(4.0 + 2.0 - TOUCH, abs=0.003)


def test_head_on_robots_give_one_event_each_even_while_pushing():
    robots = [
        RobotPlacement(start=(-1.0, 0.0), heading=0.0, goal=(5, 0)),
        RobotPlacement(start=(1.0, 0.0), heading=math.pi, goal=(-5, 0)),
    ]
    scene = build_scene("open", robots, [])
    contacts, _ = run(scene, 3.0, v=[0.5, 0.5], omega=[0.0, 0.0])  # they keep pushing
    kinds = sorted((e.robot, e.kind, e.other) for e in contacts.events)
    assert kinds == [("robot0", "robot", "robot1"), ("robot1", "robot", "robot0")]
    # They meet when the gap of 2 m - 0.4 m closes at 2 x 0.5 m/s, plus the time lost
    # spinning up at the ~3.6 m/s^2 torque limit (v / 2a); 0.05 s covers the servo lag.
    assert contacts.events[0].time == pytest.approx(1.6 / 1.0 + 0.5 / (2 * A_MAX), abs=0.05)
    assert contacts.counts.tolist() == [[0, 1, 0], [0, 1, 0]]
    d = scene.data
    assert np.all(np.abs(d.qpos[scene.robot_qpos[:, 0] + 2] - 0.05) < 0.01)  # still on the floor
    assert warning_count(d) == 0


def test_robot_driving_into_a_corridor_wall_is_one_wall_event():
    robot = RobotPlacement(start=(0.0, 0.0), heading=math.pi / 2, goal=(0, 5))
    scene = build_scene("corridor", [robot], [])
    contacts, _ = run(scene, 4.0, v=[0.8], omega=[0.0])  # 1.8 m to the wall, keeps pushing
    assert [(e.kind, e.other) for e in contacts.events] == [("wall", "wall_left")]
    assert contacts.events[0].time == pytest.approx(1.8 / 0.8 + 0.8 / (2 * A_MAX), abs=0.05)
    d = scene.data
    assert d.qpos[1] < 2.0 - 0.2 + 0.01  # stopped by the wall, not through it [m]
    assert warning_count(d) == 0


def test_no_contact_means_no_scan_and_reset_clears_state():
    walker = ConstantVelocityWalker(start=(3.0, 0.0), heading=math.pi, speed=1.0)
    scene = build_scene("open", [STANDING_ROBOT], [walker])
    contacts, _ = run(scene, 3.0, humans=[walker])
    assert len(contacts.events) == 1
    contacts.reset()
    assert contacts.events == [] and contacts.counts.sum() == 0
    # Still overlapping after reset: the ongoing contact is reported again as a new onset.
    assert len(contacts.update()) == 1


def test_touch_sensor_counts_only_chassis_contacts():
    scene = build_scene("open", [STANDING_ROBOT], [])
    mujoco.mj_step(scene.model, scene.data, nstep=100)
    assert scene.data.ncon >= 3  # wheels and caster on the floor ...
    assert scene.data.sensordata[scene.robot_touch_adr[0]] == 0  # ... are not collisions
