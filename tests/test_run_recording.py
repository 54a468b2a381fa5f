"""A real `snod run` recording read back with Rerun's reader: it holds what the run produced."""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest
import rerun as rr
import rerun.blueprint as rrb
from conftest import assert_rrd_verifies

import snod_mujoco
from snod_mujoco import cli
from snod_mujoco.control import controller_class
from snod_mujoco.recording import (
    entity_paths,
    read_blueprint,
    read_column,
    read_events,
    read_properties,
    read_scalars,
    record,
)
from snod_mujoco.recording.framing import MARGIN, NEAR
from snod_mujoco.recording.layout import TAN_HALF_FOV, VIEW_ASPECT
from snod_mujoco.recording.styling import LEGEND_WIDTH
from snod_mujoco.scenario.load import load_scenario, parse_scenario
from snod_mujoco.sim import Episode


@pytest.fixture(scope="module")
def team_run(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("rec") / "team.rrd"
    result = record(Episode(load_scenario("team_disagree")), path)
    return path, result


@pytest.fixture(scope="module")
def agree_run(tmp_path_factory: pytest.TempPathFactory):
    path = tmp_path_factory.mktemp("rec") / "agree.rrd"
    result = record(Episode(load_scenario("team_agree")), path)
    return path, result


def _xy_over_time(path: Path, entity: str) -> np.ndarray:
    """An agent's recorded positions (K, 3) [m], from its root body's transforms."""
    _, rows = read_column(path, entity, "Transform3D:translation")
    return np.array([r[0] for r in rows], dtype=float)


def _in_view(points: np.ndarray, view: dict) -> np.ndarray:
    """Which points (N, 3) [m] the 3D view's camera sees: inside its frustum (vertical field of
    view 55 degrees, VIEW_ASPECT wide), from the eye controls read back from the blueprint."""
    eye = np.array(view["EyeControls3D:position"][0], dtype=float)
    target = np.array(view["EyeControls3D:look_target"][0], dtype=float)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, view["EyeControls3D:eye_up"][0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = points - eye
    depth = rel @ forward
    return (
        (depth > 0)
        & (np.abs(rel @ right) <= TAN_HALF_FOV * VIEW_ASPECT * depth)
        & (np.abs(rel @ up) <= TAN_HALF_FOV * depth)
    )


@pytest.mark.parametrize("which", ["agree_run", "team_run"])
def test_the_scene_view_frames_the_robots_not_the_humans_far_walks(which, request) -> None:
    path, result = request.getfixturevalue(which)
    view = read_blueprint(path)["Scene (paths and events up to the time cursor)"]
    robots = [_xy_over_time(path, f"world/robots/robot{i}/chassis") for i in range(3)]
    humans = [_xy_over_time(path, f"world/humans/human{j}/human") for j in range(2)]
    for xyz in robots:  # every robot at every control period (and at the start)
        assert len(xyz) == len(result.t) and _in_view(xyz, view).all()
    # The view is as wide as the robots' extent (paths and goals) plus the padding, however far
    # the humans walk: the walkers reach x = -31 m, and are out of view there.
    goals = np.array([r.goal for r in load_scenario("team_agree").robots])
    pts = np.concatenate([*(r[:, :2] for r in robots), goals])
    half_extent = 0.5 * np.ptp(pts, axis=0).max()
    eye = np.array(view["EyeControls3D:position"][0])
    target = np.array(view["EyeControls3D:look_target"][0])
    seen_half_width = np.linalg.norm(target - eye) * TAN_HALF_FOV * VIEW_ASPECT
    assert half_extent < seen_half_width <= half_extent + NEAR + MARGIN
    walked = np.concatenate(humans)
    assert walked[:, 0].min() < -25.0 and not _in_view(walked, view).all()


def test_the_clearance_plot_shows_0_to_3_m_and_legends_cover_no_curve(agree_run) -> None:
    path, result = agree_run
    views = read_blueprint(path)
    t, clearance = read_scalars(path, "clearance/human")
    clear = views["Clearance to the nearest human [m]"]
    lo, hi = clear["ScalarAxis:range"][0]
    minimum = min(r["min_clearance_human"] for r in result.metrics["robots"])
    assert lo <= 0.0 < minimum < 1.0 < hi == 3.0  # the 1 m minima are a third of the plot
    assert np.nanmax(clearance) > 10.0  # the viewer's own range would have gone past 10 m
    # A legend on the top plot of each column only; its corner, about LEGEND_WIDTH of the plot
    # wide and as high as its entries, holds no sample of the plotted series.
    shown = {name for name, v in views.items() if v.get("PlotLegend:visible") == [True]}
    assert shown == {
        "Opinion z (left > 0, right < 0), dots: spikes",
        clear["ViewBlueprint:display_name"][0],
    }
    for name, entity in (("Opinion z (left > 0, right < 0), dots: spikes", "opinion/z"),
                         ("Clearance to the nearest human [m]", "clearance/human")):  # fmt: skip
        corner = rrb.components.Corner2D(views[name]["PlotLegend:corner"][0]).name
        t, y = read_scalars(path, entity)
        y_lo, y_hi = views[name].get("ScalarAxis:range", [[np.nanmin(y), np.nanmax(y)]])[0]
        late = t >= t[-1] - LEGEND_WIDTH * (t[-1] - t[0])
        cols = late if corner.startswith("Right") else t <= t[0] + LEGEND_WIDTH * (t[-1] - t[0])
        band = 0.25 * (y_hi - y_lo)  # three entries: at least a quarter of the plot's height
        rows = y[cols]
        near_edge = rows >= y_hi - band if corner.endswith("Top") else rows <= y_lo + band
        inside = near_edge & (rows >= y_lo) & (rows <= y_hi)
        assert not inside.any(), (name, corner)


def test_series_equal_the_controller_values_one_row_per_control_step(team_run) -> None:
    path, result = team_run
    for entity, values in (("opinion/z", result.z), ("opinion/u_s", result.us),
                           ("attention/u", result.u)):  # fmt: skip
        t, v = read_scalars(path, entity)
        assert len(t) == len(result.t)  # one row per control step
        np.testing.assert_allclose(t, result.t, atol=1e-9)  # stored as integer ns
        assert v.shape == values.shape == (len(result.t), 3)  # a series per robot
        assert np.array_equal(v, values), entity


def test_properties_hold_the_seed_every_parameter_and_the_versions(team_run) -> None:
    path, result = team_run
    props = read_properties(path)
    scenario = load_scenario("team_disagree")
    run_props = props["run"]
    assert run_props["seed"] == result.metrics["seed"] == 0 and run_props["seed_matters"] is False
    assert run_props["controller"] == "snod" and run_props["duration"] == scenario.duration
    assert run_props["snod_mujoco_version"] == snod_mujoco.__version__
    assert run_props["mujoco_version"] == mujoco.__version__
    assert run_props["rerun_sdk_version"] == rr.__version__
    # Every parameter of the controller that ran, by its [controller_params] name.
    assert props["controller_params"] == scenario.controller_params.table(controller_class("snod"))
    assert {"Ku", "Kus", "k_z", "u0", "goal_tolerance"} <= set(props["controller_params"])
    for name, params in (("network", scenario.network), ("physics", scenario.physics)):
        assert props[name] == {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    # The resolved scenario, robots and humans included, is the scenario that ran.
    toml = props["scenario"]["toml"]
    assert parse_scenario(tomllib.loads(toml), scenario.source, scenario.name) == scenario


def test_clearance_and_commands_are_plotted_per_robot(team_run) -> None:
    path, result = team_run
    _, clear = read_scalars(path, "clearance/human")
    assert clear.shape == (len(result.t), 3)
    for i, r in enumerate(result.metrics["robots"]):  # the metric is the series' minimum
        assert np.min(clear[:, i]) == r["min_clearance_human"]
    _, v = read_scalars(path, "command/v")
    _, omega = read_scalars(path, "command/omega")
    params = load_scenario("team_disagree").controller_params
    law, cruise = params.speed, params.task.cruise_speed
    slowest = -law.reverse_factor * cruise  # backing off from a human [m/s]
    assert v.min() >= slowest - 1e-12 and v.max() <= law.top_speed + 1e-12 and v.max() > 0.5
    assert np.abs(omega).max() > 0.5  # the robots steer around the humans
    _, h = read_scalars(path, "opinion/h")
    assert "h" in controller_class("snod").telemetry.keys  # reported: plotted as it is
    assert h.shape == clear.shape and np.all(np.isfinite(h))


def test_spike_events_match_the_metrics(team_run) -> None:
    path, result = team_run
    texts = [text for _, _, text in read_events(path)]
    for r in result.metrics["robots"]:
        ups = [s for s in texts if s.startswith(f"{r['name']}: spike up")]
        downs = [s for s in texts if s.startswith(f"{r['name']}: spike down")]
        assert (len(ups), len(downs)) == (r["spikes"]["up"], r["spikes"]["down"])
    assert sum(r["spikes"]["up"] + r["spikes"]["down"] for r in result.metrics["robots"]) > 0


def test_static_geometry_has_one_entry_per_robot_and_human(team_run) -> None:
    path, _ = team_run
    paths = entity_paths(path)
    robots = {p.split("/")[2] for p in paths if p.startswith("world/robots/")}
    humans = {p.split("/")[2] for p in paths if p.startswith("world/humans/")}
    assert robots == {"robot0", "robot1", "robot2"}
    assert humans == {"human0", "human1"}


def test_collisions_are_recorded_as_events(tmp_path: Path) -> None:
    path = tmp_path / "goal.rrd"
    result = record(Episode(load_scenario("head_on"), "goal"), path)
    n = sum(r["collisions"]["human"] for r in result.metrics["robots"])
    assert n > 0
    collisions = [e for e in read_events(path) if "collision" in e[2]]
    assert len(collisions) == n
    assert "world/events/collisions" in entity_paths(path)


def test_default_snod_run_writes_a_valid_recording(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["run", "--metrics", "m.json"]) == 0
    rrd = tmp_path / "runs" / "sharp_turn_snod_seed0.rrd"
    assert rrd.is_file()
    assert_rrd_verifies(rrd)
    m = json.loads((tmp_path / "m.json").read_text())
    t, _ = read_scalars(rrd, "opinion/z")
    assert len(t) == round(m["sim_time"] / load_scenario("sharp_turn").physics.control_period)


def test_a_30_s_three_robot_recording_stays_under_5_mb(tmp_path: Path) -> None:
    path = tmp_path / "team.rrd"
    record(Episode(load_scenario("team_agree")), path, duration=30.0, stop_at_goal=False)
    assert path.stat().st_size < 5e6


def test_no_record_writes_no_file(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["run", "head_on", "--no-record"]) == 0
    assert not (tmp_path / "runs").exists()


BLOW_UP = """
description = "opinion noise so large that the opinions overflow"
world = "open"
duration = 10.0
[controller_params]
noise = 1e200
[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [8.0, 0.0]
"""


def test_numerical_blow_up_names_time_and_robot_and_keeps_the_recording(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = tmp_path / "blow_up.toml"
    scenario.write_text(BLOW_UP)
    rrd, metrics = tmp_path / "b.rrd", tmp_path / "b.json"
    code = cli.main(["run", str(scenario), "--save", str(rrd), "--metrics", str(metrics)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1
    assert err[0].startswith("error: simulation failed: t=0.200 s") and "robot0" in err[0]
    assert not metrics.exists()  # no metrics for a run that did not finish
    # What was simulated is a valid recording, kept under a name that says so (an earlier
    # recording at the requested path would be left as it was: tests/test_hostile_outputs.py).
    failed = tmp_path / "b.failed.rrd"
    assert not rrd.exists() and f"(recording of the run so far: {failed})" in err[0]
    assert_rrd_verifies(failed)
