"""(v, omega) -> wheel speeds: kinematics, clipping, and tracking under MuJoCo physics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import yaw_of

from snod_mujoco.perception import make_perception
from snod_mujoco.perception.oracle import OracleParams
from snod_mujoco.scenario.load import RobotPlacement
from snod_mujoco.world.actuation import Actuation
from snod_mujoco.world.scene import build_scene
from snod_mujoco.world.sensors import Sensors


def one_robot(heading: float = 0.3):
    return build_scene("open", [RobotPlacement(start=(0.0, 0.0), heading=heading, goal=(5, 0))])


def test_wheel_speeds_by_hand():
    act = Actuation(one_robot())
    # r = 0.05 m, W = 0.34 m: left = (0.5 - 1.0 * 0.17) / 0.05, right = (0.5 + 0.17) / 0.05.
    np.testing.assert_allclose(act.wheel_speeds([0.5], [1.0]), [[6.6, 13.4]], rtol=1e-12)
    np.testing.assert_allclose(act.wheel_speeds([-0.3], [0.0]), [[-6.0, -6.0]], rtol=1e-12)


def test_clipping_scales_both_wheels_and_keeps_the_curvature():
    act = Actuation(one_robot())
    lim = act.limit[0, 0]
    for v, w in [(3.0, 0.0), (2.0, 1.5), (0.0, 20.0), (-2.5, -1.0)]:
        wheels = act.wheel_speeds([v], [w])[0]
        assert np.abs(wheels).max() == pytest.approx(lim)  # saturated wheel at the limit
        left, right = wheels
        v_out = 0.5 * (left + right) * act.wheel_radius
        w_out = (right - left) * act.wheel_radius / act.track_width
        assert v_out * w == pytest.approx(w_out * v, abs=1e-12)  # same omega / v: same path
    within = act.wheel_speeds([0.4], [0.5])  # within limits: untouched
    np.testing.assert_allclose(within, [[(0.4 - 0.085) / 0.05, (0.4 + 0.085) / 0.05]])


def test_write_writes_only_ctrl_and_rejects_nan():
    scene = one_robot()
    d = scene.data
    act = Actuation(scene)
    qpos = d.qpos.copy()
    act.write(np.array([0.5]), np.array([1.0]))
    np.testing.assert_array_equal(d.ctrl[scene.actuator_ids[0]], act.wheel_speeds([0.5], [1.0])[0])
    np.testing.assert_allclose(d.ctrl[scene.actuator_ids[0]], [6.6, 13.4], rtol=1e-12)
    np.testing.assert_array_equal(d.qpos, qpos)
    with pytest.raises(ValueError, match="non-finite"):
        act.write(np.array([np.nan]), np.array([0.0]))
    with pytest.raises(ValueError, match="shape"):
        act.write(np.array([0.5, 0.5]), np.array([0.0, 0.0]))


def steady_state(v: float, omega: float, heading: float = 0.3):
    """Drive 3 s at (v, omega); average the true body rates over the last second."""
    scene = one_robot(heading)
    m, d = scene.model, scene.data
    Actuation(scene).write([v], [omega])
    mujoco.mj_step(m, d, nstep=1000)  # 2 s: well past the ~15 ms servo transient
    speeds, yaw_rates = [], []
    for _ in range(500):
        mujoco.mj_step(m, d)
        yaw = yaw_of(d.qpos[3:7])
        speeds.append(d.qvel[0] * np.cos(yaw) + d.qvel[1] * np.sin(yaw))  # forward [m/s]
        yaw_rates.append(d.qvel[5])  # free-joint angular velocity is in the world frame
    return scene, float(np.mean(speeds)), float(np.mean(yaw_rates))


@pytest.mark.parametrize(("v", "omega"), [(0.5, 0.0), (1.0, 0.0), (0.5, 1.0), (0.3, -2.0)])
def test_commanded_velocity_is_tracked_within_5_percent(v, omega):
    """The issue's bar (5 %); the model does better (~1 %: ~0.5 % from contact sinkage)."""
    scene, speed, yaw_rate = steady_state(v, omega)
    assert speed == pytest.approx(v, rel=0.05)
    assert yaw_rate == pytest.approx(omega, rel=0.05, abs=1e-3)
    readings = Sensors(scene).read()
    assert readings.speed[0] == pytest.approx(v, rel=0.05)
    assert readings.yaw_rate[0] == pytest.approx(omega, rel=0.05, abs=1e-3)


def test_straight_line_stays_straight():
    scene, _, _ = steady_state(0.8, 0.0, heading=0.3)
    d = scene.data
    assert yaw_of(d.qpos[3:7]) == pytest.approx(0.3, abs=1e-3)  # heading held [rad]
    direction = np.array([np.cos(0.3), np.sin(0.3)])
    lateral = d.qpos[:2] - direction * (d.qpos[:2] @ direction)
    assert np.linalg.norm(lateral) < 1e-3  # [m] after 2.4 m of travel


def test_circle_radius_and_sensed_heading():
    scene, _, _ = steady_state(0.5, 1.0)
    m, d = scene.model, scene.data
    sensors = Sensors(scene)
    obs = make_perception(OracleParams(), sensors.known).perceive(sensors.read())
    # Sensors are evaluated at the start of mj_step, like xquat: same instant, same heading.
    body = scene.robot_body_ids[0]
    assert obs.heading[0] == pytest.approx(yaw_of(d.xquat[body]), abs=1e-9)
    np.testing.assert_allclose(obs.position[0], d.xpos[body][:2], atol=1e-12)
    # Over one more lap the path is a circle of radius v / omega = 0.5 m (within 5 %).
    xy = []
    for _ in range(int(2 * np.pi / 1.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        xy.append(d.qpos[:2].copy())
    xy = np.array(xy)
    centre = xy.mean(axis=0)
    radius = np.linalg.norm(xy - centre, axis=1)
    assert radius.mean() == pytest.approx(0.5, rel=0.05)
    assert radius.std() < 0.01
