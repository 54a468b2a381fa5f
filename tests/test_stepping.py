"""Coarse stepping (one MuJoCo call per control period when nothing is near) changes nothing."""

from __future__ import annotations

import numpy as np
import pytest

from snod_mujoco.actuation import Actuation
from snod_mujoco.config import load_scenario
from snod_mujoco.contacts import ContactMonitor
from snod_mujoco.control import OpinionController
from snod_mujoco.humans import HumanDriver
from snod_mujoco.sensing import Sensing
from snod_mujoco.sim import make_scene

ROBOTS_HEAD_ON = """
description = "two goal-only robots drive into each other"
world = "open"
duration = 6.0
[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [6.0, 0.0]
[[robots]]
start = [4.0, 0.05]
heading = 3.1416
goal = [-2.0, 0.0]
"""


@pytest.fixture(scope="module")
def robots_head_on(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("sc") / "robots_head_on.toml"
    path.write_text(ROBOTS_HEAD_ON)
    return str(path)


def closed_loop(name: str, controller: str, coarse: bool) -> tuple[np.ndarray, list, int]:
    """qpos, sensor readings and mocap poses after every control period, the collision events,
    and how many there were."""
    sc = load_scenario(name)
    scene = make_scene(sc)
    d = scene.data
    humans, sensing = HumanDriver(scene), Sensing(scene)
    actuation, contacts = Actuation(scene), ContactMonitor(scene)
    ctrl = OpinionController(
        controller, sc.controller_params, sc.network, scene.goals, sc.physics.control_period
    )
    qpos, events = [], []
    for k in range(round(sc.duration / sc.physics.control_period)):
        out = ctrl.step(k * sc.physics.control_period, sensing.observe_batch(d))
        actuation.apply(d, out.v, out.omega)
        events += scene.step(sc.physics.substeps, humans, contacts, coarse=coarse)
        qpos.append(
            np.concatenate([d.qpos, d.sensordata, d.mocap_pos.ravel(), d.mocap_quat.ravel()])
        )
    return np.array(qpos), events, len(events)


@pytest.mark.parametrize(
    ("name", "controller"), [("team_agree", "goal"), ("corridor", "nod"), ("sharp_turn", "snod")]
)
def test_coarse_stepping_is_bit_identical_to_stepping_one_by_one(name: str, controller: str):
    q_fine, ev_fine, _ = closed_loop(name, controller, coarse=False)
    q_coarse, ev_coarse, _ = closed_loop(name, controller, coarse=True)
    assert np.array_equal(q_fine, q_coarse)
    assert [(e.time, e.robot, e.kind, e.other) for e in ev_fine] == [
        (e.time, e.robot, e.kind, e.other) for e in ev_coarse
    ]


def test_robot_robot_contacts_are_timed_the_same(robots_head_on: str) -> None:
    q_fine, ev_fine, _ = closed_loop(robots_head_on, "goal", coarse=False)
    q_coarse, ev_coarse, _ = closed_loop(robots_head_on, "goal", coarse=True)
    assert {e.kind for e in ev_fine} == {"robot"}
    assert np.array_equal(q_fine, q_coarse)
    assert [(e.time, e.robot) for e in ev_fine] == [(e.time, e.robot) for e in ev_coarse]


def test_the_equivalence_cases_contain_human_and_wall_contacts() -> None:
    """So the comparisons above can fail."""
    kinds = {e.kind for e in closed_loop("team_agree", "goal", True)[1]}
    kinds |= {e.kind for e in closed_loop("corridor", "nod", True)[1]}
    assert {"human", "wall"} <= kinds
