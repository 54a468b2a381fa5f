"""Scripted human movers: closed-form poses, speeds, turn-rate limit, mocap writing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import yaw_of
from hypothesis import given, settings
from hypothesis import strategies as st

from snod_mujoco.humans import mover_class, mover_names
from snod_mujoco.humans.base import is_scripted
from snod_mujoco.humans.scripts import ConstantVelocityWalker, WaypointWalker
from snod_mujoco.world.mocap import MoverDriver
from snod_mujoco.world.scene import build_scene
from snod_mujoco.world.stepping import Stepper

L_WALK = WaypointWalker(start=(0.0, 0.0), waypoints=((2.0, 0.0), (2.0, 2.0)), speeds=(1.0, 0.5),
                        delay=1.0)  # fmt: skip


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def test_waypoint_walker_positions_by_hand():
    # Stands until t=1, reaches (2, 0) at t=3 (2 m at 1 m/s), (2, 2) at t=7 (2 m at 0.5 m/s).
    cases = {0.0: (0, 0), 1.0: (0, 0), 2.0: (1, 0), 3.0: (2, 0), 5.0: (2, 1), 7.0: (2, 2)}
    for t, (x, y) in cases.items():
        px, py, _ = L_WALK.pose_at(t)
        assert (px, py) == pytest.approx((x, y), abs=1e-12), t
    assert L_WALK.pose_at(100.0)[:2] == pytest.approx((2.0, 2.0))  # stays at the end
    assert L_WALK.pose_at(-1.0) == L_WALK.pose_at(0.0)


def test_waypoint_walker_heading_turns_at_the_rate_limit():
    rate = L_WALK.turn_rate
    assert L_WALK.pose_at(2.0)[2] == pytest.approx(0.0)  # faces the first segment
    # At the corner (t=3) it starts turning 90 degrees left at `rate`, done after (pi/2)/rate.
    t_turn = (math.pi / 2) / rate
    assert L_WALK.pose_at(3.0 + t_turn / 2)[2] == pytest.approx(math.pi / 4)
    assert L_WALK.pose_at(3.0 + t_turn)[2] == pytest.approx(math.pi / 2)
    assert L_WALK.pose_at(6.0)[2] == pytest.approx(math.pi / 2)


def test_waypoint_segment_speeds_are_the_scripted_ones():
    t = np.linspace(0, 8, 8001)
    p = L_WALK.poses(t)[:, :2]
    speed = np.hypot(*np.diff(p, axis=0).T) / np.diff(t)
    mid = 0.5 * (t[1:] + t[:-1])
    # Away from the breakpoints the finite-difference speed is exact (piecewise linear path).
    np.testing.assert_allclose(speed[(mid > 1.01) & (mid < 2.99)], 1.0, atol=1e-9)
    np.testing.assert_allclose(speed[(mid > 3.01) & (mid < 6.99)], 0.5, atol=1e-9)
    np.testing.assert_allclose(speed[mid > 7.01], 0.0, atol=1e-9)


def test_constant_velocity_walker_with_a_timed_turn():
    w = ConstantVelocityWalker(start=(0.0, 0.0), heading=0.0, speed=1.2, delay=0.5,
                               turns=((2.0, math.pi / 2),), turn_rate=3.0)  # fmt: skip
    assert w.pose_at(0.5) == pytest.approx((0.0, 0.0, 0.0))
    assert w.pose_at(2.0) == pytest.approx((1.8, 0.0, 0.0))  # 1.5 s at 1.2 m/s
    # A 90 degree turn at 3 rad/s is a quarter circle of radius 1.2 / 3 = 0.4 m.
    t_end = 2.0 + (math.pi / 2) / 3.0
    assert w.pose_at(t_end) == pytest.approx((2.2, 0.4, math.pi / 2))
    assert w.pose_at(t_end + 1.0) == pytest.approx((2.2, 1.6, math.pi / 2))
    # The turn goes the short way: -100 degrees from heading 0 turns right (clockwise).
    right = ConstantVelocityWalker(start=(0, 0), speed=1.0, turns=((1.0, -1.745),))
    assert right.pose_at(1.1)[2] < 0


def test_turn_interrupted_by_the_next_turn():
    w = ConstantVelocityWalker(start=(0, 0), heading=0.0, speed=1.0, turn_rate=1.0,
                               turns=((1.0, 3.0), (1.5, 0.0)))  # fmt: skip
    assert w.pose_at(1.5)[2] == pytest.approx(0.5)  # only half a radian turned by then
    assert w.pose_at(2.0)[2] == pytest.approx(0.0)  # and back after another 0.5 s


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (WaypointWalker, dict(start=(0, 0), waypoints=((1, 0),), speeds=()), "speeds"),
        (WaypointWalker, dict(start=(0, 0), waypoints=((1, 0),), speeds=(0.0,)), "speeds"),
        (WaypointWalker, dict(start=(0, 0), delay=-1.0), "delay"),
        (WaypointWalker, dict(start=(0, 0, 0)), "start"),
        (ConstantVelocityWalker, dict(start=(0, 0), speed=-1.0), "speed"),
        (ConstantVelocityWalker, dict(start=(0, 0), turns=((2.0, 0), (1.0, 1))), "turn"),
        (ConstantVelocityWalker, dict(start=(0, 0), turn_rate=0.0), "turn_rate"),
        (ConstantVelocityWalker, dict(start=(0, 0), heading=math.nan), "heading"),
    ],
)
def test_invalid_scripts_are_rejected(cls, kwargs, match):
    with pytest.raises(ValueError, match=match):
        cls(**kwargs)


def test_scripts_accept_lists_as_parsed_from_toml():
    w = WaypointWalker(start=[0, 0], waypoints=[[1, 0]], speeds=[1])
    assert w.waypoints == ((1.0, 0.0),) and w.speeds == (1.0,)
    assert w == WaypointWalker(start=(0.0, 0.0), waypoints=((1.0, 0.0),), speeds=(1.0,))
    c = ConstantVelocityWalker(start=[0, 0], turns=[[1, 2]])
    assert c.turns == ((1.0, 2.0),)


turn_lists = st.lists(st.tuples(st.floats(0.1, 3.0), st.floats(-math.pi, math.pi)), max_size=4).map(
    lambda ts: tuple(sorted({round(t, 3): h for t, h in ts}.items()))
)


@settings(max_examples=40, deadline=None)
@given(
    heading=st.floats(-math.pi, math.pi),
    speed=st.floats(0.0, 2.0),
    delay=st.floats(0.0, 1.0),
    rate=st.floats(0.5, 6.0),
    turns=turn_lists,
)
def test_walker_path_is_continuous_with_bounded_speed_and_turn_rate(
    heading, speed, delay, rate, turns
):
    w = ConstantVelocityWalker(start=(1.0, -2.0), heading=heading, speed=speed, delay=delay,
                               turns=turns, turn_rate=rate)  # fmt: skip
    dt = 1e-3
    t = np.arange(0.0, 5.0, dt)
    p = w.poses(t)
    step = np.hypot(*np.diff(p[:, :2], axis=0).T)
    assert step.max() <= speed * dt * (1 + 1e-9) + 1e-12  # never faster than `speed`
    assert np.all(step[t[1:] <= delay] < 1e-12)  # standing during the delay
    dpsi = np.abs(wrap(np.diff(p[:, 2])))
    assert dpsi.max() <= rate * dt * (1 + 1e-9) + 1e-12  # heading rate limited
    np.testing.assert_allclose(w.pose_at(1.234), w.poses(np.array([1.234]))[0], atol=0)


@settings(max_examples=40, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=1, max_size=4),
    speed=st.floats(0.2, 2.0),
)
def test_waypoint_walker_visits_every_waypoint_in_order(pts, speed):
    w = WaypointWalker(start=(0.0, 0.0), waypoints=pts, speeds=[speed] * len(pts))
    t_k = 0.0
    prev = (0.0, 0.0)
    for p in pts:
        t_k += math.dist(prev, p) / speed
        assert w.pose_at(t_k)[:2] == pytest.approx(p, abs=1e-9)
        prev = p


def test_driver_writes_the_scripted_pose_every_step_across_chunks():
    scripts = [L_WALK, ConstantVelocityWalker(start=(3, 3), heading=1.0, turns=((0.3, -1.0),))]
    scene = build_scene("open", [], scripts, timestep=0.002)
    driver = MoverDriver(scene, scripts, chunk_steps=64)  # small chunks: refills on the way
    stepper, d = Stepper(scene, driver), scene.data
    assert driver.scripted and driver.max_speed == pytest.approx(1.0)
    for _ in range(1000):
        stepper.step(1)
        t = d.time - scene.timestep  # the step's start time, for which the pose was written
        for j, s in enumerate(scripts):
            x, y, h = s.pose_at(t)
            mid = scene.human_mocap_ids[j]
            np.testing.assert_allclose(d.mocap_pos[mid], [x, y, 0.0], atol=1e-12)
            assert yaw_of(d.mocap_quat[mid]) == pytest.approx(h, abs=1e-9)


def test_driver_rejects_a_wrong_number_of_movers():
    scene = build_scene("open", [], [L_WALK])
    with pytest.raises(ValueError, match="movers"):
        MoverDriver(scene, [])


def test_the_shipped_scripts_are_registered_mover_types_and_their_own_movers():
    assert mover_names()[:2] == ("waypoints", "walker")
    assert mover_class("waypoints") is WaypointWalker
    assert mover_class("walker") is ConstantVelocityWalker
    assert L_WALK.mover() is L_WALK and is_scripted(L_WALK)
    assert L_WALK.start_pose() == L_WALK.pose_at(0.0)
    assert L_WALK.step(3.5, None) == L_WALK.pose_at(3.5)  # type: ignore[arg-type]
