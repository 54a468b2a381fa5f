"""A mover that reacts to the robots, added from this one file (the mover type, its registration
and the scenario): it walks its line and stands still while a robot is within 1 m. It runs in a
real closed loop with coarse stepping on, is stepped every physics step (it has no fast path),
and gives the same run with every period stepped fine."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from snod_mujoco import humans
from snod_mujoco.core.errors import InputError
from snod_mujoco.humans.base import Pose, WorldView
from snod_mujoco.recording.framing import planned_region
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.scenario.reference import reference
from snod_mujoco.sim import Episode


@dataclass(frozen=True)
class StopNearRobot:
    """Walks from `start` along `heading` at `speed`; stands still while any robot's centre is
    within `stop_within` of its own."""

    name: ClassVar[str] = "stop_near_robot"
    rank: ClassVar[int] = 50
    summary: ClassVar[str] = "A toy: it stands still while a robot is within `stop_within`."
    field_doc: ClassVar[dict[str, tuple[str, str]]] = {
        "start": ("m", "(x, y) at t = 0"),
        "heading": ("rad", "walking direction"),
        "speed": ("m/s", "walking speed"),
        "stop_within": ("m", "stands while a robot's centre is this close"),
    }

    start: tuple[float, float]
    heading: float = 0.0
    speed: float = 1.0
    stop_within: float = 1.0

    def start_pose(self) -> Pose:
        return (self.start[0], self.start[1], self.heading)

    def mover(self) -> Stopper:
        return Stopper(self)


class Stopper:
    """The run-time mover: its position, and a count of the steps it was asked for."""

    def __init__(self, spec: StopNearRobot) -> None:
        self.spec = spec
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.x, self.y = self.spec.start
        self.t, self.calls = 0.0, 0

    def step(self, t: float, view: WorldView) -> Pose:
        self.calls += 1
        dt, self.t = t - self.t, t
        gaps = np.hypot(*(view.robots.position - (self.x, self.y)).T)
        if not np.any(gaps < self.spec.stop_within):
            self.x += self.spec.speed * dt * math.cos(self.spec.heading)
            self.y += self.spec.speed * dt * math.sin(self.spec.heading)
        return (self.x, self.y, self.spec.heading)


# A goal-only robot drives along y = 0 and overtakes the toy, which walks the same way, slower, on
# a line 0.8 m to its left (0.35 m from the chassis); a scripted walker walks far away (a scene
# that mixes both kinds of mover).
SCENARIO = """
world = "open"
duration = 12.0
controller = "goal"
[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [8.0, 0.0]
[[humans]]
type = "stop_near_robot"
start = [2.0, 0.8]
heading = 0.0
speed = 0.3
[[humans]]
type = "walker"
start = [-6.0, 5.0]
heading = 0.0
speed = 1.0
"""


@pytest.fixture
def stop_near_robot(monkeypatch: pytest.MonkeyPatch) -> type:
    """The toy registered as a mover type for this test only (a copy of the registry)."""
    humans.mover_names()  # the shipped types first
    monkeypatch.setattr(humans._TYPES, "_types", dict(humans._TYPES._types))
    return humans.register(StopNearRobot)


@pytest.fixture
def scenario_file(tmp_path: Path, stop_near_robot: type) -> str:
    path = tmp_path / "stop_near_robot.toml"
    path.write_text(SCENARIO)
    return str(path)


class Log:
    """Observer: the robot's and the toy's centres, and the whole state, after every period."""

    def start(self, episode: Episode) -> None:
        self.robot, self.toy, self.state = [], [], []

    def step(self, episode: Episode, info: object) -> None:
        d = episode.scene.data
        self.robot.append(d.qpos[:2].copy())
        self.toy.append(d.mocap_pos[episode.scene.human_mocap_ids[0], :2].copy())
        self.state.append(np.concatenate([d.qpos, d.mocap_pos.ravel(), d.mocap_quat.ravel()]))

    def close(self, episode: Episode) -> None:
        pass


def run(episode: Episode, coarse: bool) -> tuple[Log, dict]:
    episode.stepper.coarse = coarse
    log = Log()
    result = episode.run(observers=[log])
    metrics = {k: v for k, v in result.metrics.items() if k not in ("wall_time", "provenance")}
    return log, metrics


def test_the_toy_stops_while_the_robot_is_near_and_walks_again(scenario_file: str) -> None:
    episode = Episode(load_scenario(scenario_file))
    toy = episode.humans.movers[0]
    assert isinstance(toy, Stopper) and not episode.humans.scripted
    log, _ = run(episode, coarse=True)
    assert toy.calls == episode.steps  # stepped before every physics step, none skipped
    robot, xy = np.array(log.robot), np.array(log.toy)
    gap = np.hypot(*(robot - xy).T)
    moved = np.hypot(*np.diff(xy, axis=0).T) > 0
    # The robot drives straight on (y = 0, x growing), at most 2.6 mm per physics step: within
    # 0.99 m of the standing toy at both ends of a period, it was within 1 m at the start of each
    # step between (the distance to a point is largest at the ends of a straight stretch), so the
    # toy stood the whole period; beyond 1.01 m at its end, the toy took the period's last step.
    near = (gap[:-1] < 0.99) & (gap[1:] < 0.99)
    stops = np.flatnonzero(near)
    np.testing.assert_allclose(robot[:, 1], 0.0, atol=1e-9)
    assert np.all(np.diff(robot[: stops[-1] + 2, 0]) > 0)  # (until it parks at its goal)
    assert len(stops) >= 10  # a second at least
    assert not moved[near].any()
    assert moved[gap[1:] > 1.01].all()
    assert moved[: stops[0]].all() and moved[stops[-1] + 3 :].all()  # walks before and after
    assert xy[-1, 0] > xy[stops[0], 0] + 1.0  # and goes on along its line
    np.testing.assert_allclose(xy[:, 1], 0.8)


def test_fine_and_coarse_stepping_agree_on_the_toy(scenario_file: str) -> None:
    episode = Episode(load_scenario(scenario_file))
    coarse, coarse_metrics = run(episode, coarse=True)
    fine, fine_metrics = run(episode, coarse=False)
    assert np.array_equal(np.array(coarse.state), np.array(fine.state))
    assert coarse_metrics == fine_metrics
    # A new episode, and the reset one, give the same run (the mover is reset with the scene).
    again, _ = run(Episode(load_scenario(scenario_file)), coarse=True)
    assert np.array_equal(np.array(again.state), np.array(coarse.state))


def test_the_scripted_walker_beside_it_keeps_its_script(scenario_file: str) -> None:
    sc = load_scenario(scenario_file)
    episode = Episode(sc)
    walker = sc.humans[1]
    log = Log()
    walked = []
    log.step = lambda ep, info: walked.append(ep.scene.data.mocap_pos[1, :2].copy())  # type: ignore[method-assign]
    result = episode.run(observers=[log])
    # Posed for the last physics step of every period, at its start time (on the step grid).
    t = (np.arange(1, len(result.t) + 1) * sc.physics.substeps - 1) * sc.physics.timestep
    np.testing.assert_array_equal(np.array(walked), walker.poses(t)[:, :2])


def test_the_toy_is_found_by_the_loader_the_reference_and_refused_by_the_peers(
    scenario_file: str, tmp_path: Path
) -> None:
    sc = load_scenario(scenario_file)
    assert isinstance(sc.humans[0], StopNearRobot) and sc.humans[0].speed == 0.3
    text = reference()
    assert '## Humans, `type = "stop_near_robot"`' in text
    assert "| `stop_within` | number | m | `1.0` |" in text
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO.replace("speed = 0.3", "speed = 0.3\nwait = 1.0"))
    with pytest.raises(InputError, match=r"humans\[0\]\.wait: unknown field \(valid: heading"):
        load_scenario(str(bad))
    from snod_mujoco.baselines.navground import simulate

    with pytest.raises(InputError, match=r"humans\[0\]\.type: .* only scripted movers"):
        simulate(sc, "navground_hl")
    # Framing before the run knows only where the toy starts; the walker's whole walk.
    episode = Episode(sc)
    region = planned_region(episode.scene, sc.duration, episode.humans.movers)
    assert region.contains(np.array([6.0, 0.8]))
