"""Coarse stepping (one MuJoCo call per control period when nothing is near) changes nothing,
and a reset episode runs exactly like a freshly built one."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from snod_mujoco.control import controller_class
from snod_mujoco.humans.scripts import WaypointWalker
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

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

# A robot that does not see the corridor's walls (its perception's wall range is 1 mm) turns
# into the wall beside it and pushes along it: wall contacts, every step of them stepped fine.
BLIND_INTO_WALL = """
description = "a robot blind to walls turns into one"
world = "corridor"
duration = 8.0
[perception]
wall_range = 0.001
[[robots]]
start = [-8.0, 1.6]
heading = 0.7854
goal = [8.0, 1.0]
[[humans]]
type = "walker"
start = [2.0, 1.0]
heading = 3.1416
speed = 1.0
"""


@pytest.fixture(scope="module")
def blind_into_wall(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("sc") / "blind_into_wall.toml"
    path.write_text(BLIND_INTO_WALL)
    return str(path)


@pytest.fixture(scope="module")
def robots_head_on(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("sc") / "robots_head_on.toml"
    path.write_text(ROBOTS_HEAD_ON)
    return str(path)


class StateLog:
    """Observer: qpos, sensor readings and mocap poses after every control period."""

    def start(self, episode: Episode) -> None:
        self.rows: list[np.ndarray] = []

    def step(self, episode: Episode, info: object) -> None:
        d = episode.scene.data
        self.rows.append(
            np.concatenate([d.qpos, d.sensordata, d.mocap_pos.ravel(), d.mocap_quat.ravel()])
        )

    def close(self, episode: Episode) -> None:
        pass


def closed_loop(episode: Episode, coarse: bool) -> tuple[np.ndarray, list]:
    """The state after every control period, and the collision events."""
    episode.stepper.coarse = coarse
    log = StateLog()
    result = episode.run(observers=[log])
    return np.array(log.rows), [(e.time, e.robot, e.kind, e.other) for e in result.events]


@pytest.mark.parametrize(
    ("name", "controller"),
    [
        ("team_agree", "goal"),
        ("corridor", "nod"),
        ("blind_into_wall", "nod"),
        ("sharp_turn", "snod"),
        ("sharp_turn", "nod"),
    ],
)
def test_coarse_stepping_is_bit_identical_to_stepping_one_by_one(
    name: str, controller: str, blind_into_wall: str
) -> None:
    episode = Episode(
        load_scenario(blind_into_wall if name == "blind_into_wall" else name), controller
    )
    q_fine, ev_fine = closed_loop(episode, coarse=False)
    q_coarse, ev_coarse = closed_loop(episode, coarse=True)
    assert np.array_equal(q_fine, q_coarse)
    assert ev_fine == ev_coarse


def test_robot_robot_contacts_are_timed_the_same(robots_head_on: str) -> None:
    episode = Episode(load_scenario(robots_head_on), "goal")
    q_fine, ev_fine = closed_loop(episode, coarse=False)
    q_coarse, ev_coarse = closed_loop(episode, coarse=True)
    assert {e[2] for e in ev_fine} == {"robot"}
    assert np.array_equal(q_fine, q_coarse)
    assert ev_fine == ev_coarse


def test_the_equivalence_cases_contain_human_and_wall_contacts(blind_into_wall: str) -> None:
    """So the comparisons above can fail."""
    kinds = {e[2] for e in closed_loop(Episode(load_scenario("sharp_turn"), "nod"), True)[1]}
    kinds |= {e[2] for e in closed_loop(Episode(load_scenario(blind_into_wall), "nod"), True)[1]}
    assert {"human", "wall"} <= kinds


class ReactiveWalker(WaypointWalker):
    """A walker that declares its pose unknown in advance (as a mover reacting to robots would)."""

    scripted = False


def test_a_mover_that_is_not_scripted_is_stepped_fine_and_gives_the_same_run() -> None:
    sc = load_scenario("sharp_turn")
    reactive = tuple(ReactiveWalker(**init_fields(h)) for h in sc.humans)
    episode = Episode(dataclasses.replace(sc, humans=reactive), "snod")
    assert not episode.humans.scripted
    calls = []
    coarse = episode.stepper._step_coarse
    episode.stepper._step_coarse = lambda n: calls.append(n) or coarse(n)  # type: ignore[method-assign]
    q_reactive, ev_reactive = closed_loop(episode, coarse=True)
    assert calls == []  # never coarse
    q_scripted, ev_scripted = closed_loop(Episode(sc, "snod"), coarse=True)
    assert np.array_equal(q_reactive, q_scripted) and ev_reactive == ev_scripted


def init_fields(obj: object) -> dict:
    """The init fields of a dataclass instance."""
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}


@pytest.mark.parametrize(("name", "controller"), [("team_disagree", "snod"), ("corridor", "nod")])
def test_a_reset_episode_runs_bit_identically_to_a_new_one(name: str, controller: str) -> None:
    sc = load_scenario(name)
    used = Episode(sc, controller)
    used.run(seed=5, duration=7.3)  # leave it mid-encounter, with state everywhere
    q_used, ev_used = closed_loop(used, coarse=True)
    q_new, ev_new = closed_loop(Episode(sc, controller), coarse=True)
    assert len(q_new) == round(sc.duration / sc.physics.control_period)
    assert np.array_equal(q_used, q_new) and ev_used == ev_new


def test_reset_restarts_noise_from_the_seed() -> None:
    sc = load_scenario("head_on")
    params = sc.controller_params.with_component("opinion", noise=0.3)
    noisy = dataclasses.replace(sc, controller_params=params)
    episode = Episode(noisy, "snod")
    a = episode.run(seed=11, duration=8.0)
    b = episode.run(seed=12, duration=8.0)
    c = episode.run(seed=11, duration=8.0)
    assert np.array_equal(a.z, c.z) and not np.array_equal(a.z, b.z)


def test_a_loaded_episode_runs_like_a_new_one() -> None:
    """Controller variants of one sample reuse the world; another world gets a new episode."""
    sc = load_scenario("team_disagree")
    params = sc.controller_params.with_own(controller_class("snod"), Kus=16.0)
    params = params.with_own(controller_class("nod"), Ku=0.6)
    variant = dataclasses.replace(sc, controller="nod", controller_params=params, seed=4)
    episode = Episode(sc)
    episode.run(duration=5.0)
    loaded = episode.load(variant)
    assert loaded is episode and loaded.controller_name == "nod"
    q_loaded, ev_loaded = closed_loop(loaded, coarse=True)
    q_new, ev_new = closed_loop(Episode(variant), coarse=True)
    assert np.array_equal(q_loaded, q_new) and ev_loaded == ev_new
    other = load_scenario("corridor")
    assert episode.load(other) is not episode
    assert episode.load(sc, "goal").controller_name == "goal"
