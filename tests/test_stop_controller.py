"""Controllers that are not opinion controllers, each added from this one file (issue 21, item 8):
their recordings and metrics say what they report and nothing else.

- `stop_demo`: stops while a human is within `stop_distance` (1.5 m) of it, else drives straight
  at its goal. No opinion: its recording has no opinion or attention panels (a plot of when it
  stood, its stops as events), its metrics no decision fields, its campaign row no spike
  columns, and `[expect.stop_demo]` may not ask for turns.
- `choice_demo`: a made-up opinion over three options per robot, recorded with no edit to
  `recording/`: one line per robot and option.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_rrd_verifies

from snod_mujoco import control
from snod_mujoco.campaign.store import metrics_columns
from snod_mujoco.core.contracts import Command, ControlOutput, Event, Series, TelemetrySpec
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.geometry import wrap_angle
from snod_mujoco.recording import entity_paths, read_blueprint, read_events, read_scalars, record
from snod_mujoco.scenario.load import load_scenario, parse_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.sim.metrics import summary_table


@dataclass(frozen=True)
class StopParams:
    """The stopping controller's own parameter."""

    stop_distance: float = param(
        1.5, gt=0, unit="m", doc="stand still while a human's centre is this close"
    )

    def __post_init__(self) -> None:
        check_ranges(self)


class StopController:
    """Drive straight at the goal (the shared heading gain, the task's cruise speed); stand
    still while a human is within `stop_distance`, and at the goal (the task says arrived)."""

    name = "stop_demo"
    summary = "demo: stop while a human is within 1.5 m, else drive to the goal"
    rank = 60
    Params = StopParams
    uses = ("steering", "task")
    attention = None  # no attention: the task never puts it on alert
    telemetry = TelemetrySpec(
        series=(
            Series("stopped", "stop/stopped", "Standing for a human (1) or not (0)", column=1),
        ),
        events=(Event("stops", "stop", ((1, "for a human"),)),),
    )

    def __init__(self, params, network, goals, dt) -> None:
        self.own = params.own(type(self))
        self.k_theta, self.cruise = params.steering.k_theta, params.task.cruise_speed
        self.goals = np.asarray(goals, dtype=float).reshape(-1, 2).tolist()
        self.report = self.telemetry.Report

    def reset(self, seed: int) -> None:
        self.stopped = [False] * len(self.goals)

    def step(self, t, obs, task) -> ControlOutput:
        v, omega, stopped, onsets = self.drive(obs, task)
        return ControlOutput(Command(v, omega), self.report(stopped, onsets))

    def drive(self, obs, task) -> tuple[list[float], list[float], list[float], list[int]]:
        """v [m/s], omega [rad/s], standing (0 / 1) and stop onsets of every robot."""
        n, arrived = len(self.goals), task.status.arrived
        v, omega, stopped, onsets = [0.0] * n, [0.0] * n, [0.0] * n, [0] * n
        for i in range(n):
            near = any(rho < self.own.stop_distance for rho in obs.rho[i])
            onsets[i] = int(near and not self.stopped[i])
            self.stopped[i] = near
            stopped[i] = float(near)
            if near or arrived[i]:
                continue
            (x, y), (gx, gy) = obs.position[i], self.goals[i]
            omega[i] = -self.k_theta * wrap_angle(obs.heading[i] - math.atan2(gy - y, gx - x))
            v[i] = self.cruise
        return v, omega, stopped, onsets


class ChoiceController(StopController):
    """A stand-in for a multi-option opinion: three option weights per robot, drifting with
    time, recorded as one vector series; it drives as `stop_demo` does."""

    name = "choice_demo"
    summary = "demo: an opinion over three options (recorded only)"
    rank = 61
    telemetry = TelemetrySpec(
        series=(Series("z", "choice/z", "Opinion over three options", options=3),),
    )

    def step(self, t, obs, task) -> ControlOutput:
        v, omega, _, _ = self.drive(obs, task)
        z = [[math.sin(t + i), math.cos(t + i), 0.1 * i] for i in range(len(self.goals))]
        return ControlOutput(Command(v, omega), self.report(z))


@pytest.fixture(scope="module")
def registered():
    """Both controllers registered as a user's module would register them, and removed again."""
    for cls in (StopController, ChoiceController):
        control.register(cls)
    yield
    for cls in (StopController, ChoiceController):
        control._REGISTRY.pop(cls.name)


@pytest.fixture(scope="module")
def stop_run(registered, tmp_path_factory):
    path = tmp_path_factory.mktemp("stop") / "stop.rrd"
    result = record(Episode(load_scenario("head_on"), "stop_demo"), path, duration=12.0)
    return path, result


def test_a_controller_without_opinion_has_no_decision_fields(stop_run) -> None:
    _, result = stop_run
    metrics = result.metrics
    for r in metrics["robots"]:
        assert "spikes" not in r and "decision_latency" not in r and "first_risk_time" not in r
        assert "min_clearance_human" in r and "spl" in r  # the rest is every controller's
    assert "decision_latency" not in metrics["aggregate"]
    assert result.z is None and result.us is None and result.u is None  # no faked history
    assert summary_table(metrics).splitlines()[2].split()[-2:] == ["-", "-"]  # up / down
    row = metrics_columns(metrics)
    assert row["spikes_up"] is row["spikes_down"] is row["first_spike_time"] is None


def test_its_recording_has_no_opinion_panels(stop_run) -> None:
    path, result = stop_run
    assert_rrd_verifies(path)
    paths = entity_paths(path)
    assert not {p for p in paths if p.startswith(("opinion/", "attention/"))}, paths
    assert {"clearance/human", "command/v", "command/omega", "stop/stopped"} <= paths
    views = set(read_blueprint(path))
    assert not [v for v in views if "Opinion" in v or "Attention" in v], views
    assert {"Clearance to the nearest human [m]", "Standing for a human (1) or not (0)"} <= views
    _, stopped = read_scalars(path, "stop/stopped")
    assert stopped.shape == (len(result.t), 1) and stopped.max() == 1.0  # the human came near
    stops = [text for _, _, text in read_events(path) if ": stop for a human at" in text]
    assert stops and "world/events/stops/robot0" in paths


def test_expect_may_not_ask_it_for_turns(registered) -> None:
    doc = {
        "world": "open",
        "duration": 5.0,
        "robots": [{"start": [0.0, 0.0], "heading": 0.0, "goal": [3.0, 0.0]}],
        "expect": {"stop_demo": {"turns": ["L"]}},
    }
    with pytest.raises(InputError, match="reports no decision events") as err:
        parse_scenario(doc, "s.toml", "s")
    assert err.value.field == "expect.stop_demo.turns"
    doc["expect"] = {"stop_demo": {"success": True}}
    assert parse_scenario(doc, "s.toml", "s").expect["stop_demo"].success


def test_a_three_option_opinion_records_without_an_edit_to_the_recording(
    registered, tmp_path: Path
) -> None:
    path = tmp_path / "choice.rrd"
    result = record(Episode(load_scenario("team_agree"), "choice_demo"), path, duration=2.0)
    assert_rrd_verifies(path)
    t, z = read_scalars(path, "choice/z")
    assert z.shape == (len(result.t), 3 * 3)  # robot-major: robot i's options at 3 i ... 3 i + 2
    start = t - 0.1  # recorded at the period's end, computed at its start (control period 0.1 s)
    expected = np.column_stack([np.sin(start), np.cos(start), 0 * t])
    np.testing.assert_allclose(z[:, :3], expected, rtol=0, atol=1e-8)  # sim_time in ns
    assert "Opinion over three options" in read_blueprint(path)
    assert "spikes" not in result.metrics["robots"][0]
