"""Social-navigation metrics on real runs with hand-computed geometry: clearance over every
physics step, horizontal overlap, proxemic-zone times, time to collision, path length ratio and
SPL, jerk, decision latency (docs/design.md, metrics)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco import cli
from snod_mujoco.scenario.load import load_scenario, scenario_names
from snod_mujoco.sim import Episode
from snod_mujoco.sim.metrics import mean_jerk, path_to_goal, time_to_collision

R_SUM = 0.2 + 0.25  # chassis + human radius: centre distance at touching [m]
H = 0.002  # physics step [s]
SOCIAL = ("min_clearance_human_step", "max_overlap_human", "time_in_intimate_zone",
          "time_in_personal_zone", "min_time_to_collision", "path_length_to_goal",
          "path_length_ratio", "spl", "mean_jerk", "first_risk_time",
          "decision_latency")  # fmt: skip

# A goal-only robot whose goal is its start: `reached` at the first period, so it stands still.
# The robot stays put: no attention (it never dodges) and no speed law, so that every metric
# below is the geometry of a walker passing a fixed disc.
PARKED = """
world = "open"
duration = {duration}
controller = "goal"
[controller_params]
att_gain = 0.0
speed_horizon = 0.0
[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [0.0, 0.0]
"""


def scenario(tmp_path: Path, text: str, name: str = "case"):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return load_scenario(str(path))


def walker(y: float, speed: float, x: float = 5.0, extra: str = "") -> str:
    return (f'[[humans]]\ntype = "walker"\nstart = [{x}, {y}]\nheading = 3.141592653589793\n'
            f"speed = {speed}\n{extra}")  # fmt: skip


def run_both(sc):
    """Metrics and logged step counts with coarse stepping, then with every period fine."""
    episode = Episode(sc)
    coarse = episode.run()
    coarse_steps = episode.proximity.summary().steps
    episode.stepper.coarse = False
    fine = episode.run()
    assert episode.proximity.summary().steps == fine.metrics["steps"]  # every step logged
    assert np.array_equal(coarse.positions, fine.positions)  # near stepping changes nothing
    assert 0 < coarse_steps < fine.metrics["steps"]
    return coarse, fine, coarse_steps


def test_clearance_and_zone_times_of_a_walker_passing_a_parked_robot(tmp_path: Path) -> None:
    e, v = 0.7, 1.2  # lateral offset of the walker's line [m], its speed [m/s]
    sc = scenario(tmp_path, PARKED.format(duration=7.0) + walker(e, v))
    coarse, fine, logged = run_both(sc)
    r, f = coarse.metrics["robots"][0], fine.metrics["robots"][0]
    assert r["collisions"]["human"] == 0
    assert r["min_clearance_human_step"] == pytest.approx(e - R_SUM, abs=1e-3)
    # Exact below 1.2 m: the coarse run measures the very steps the all-fine run does ...
    for key in ("min_clearance_human_step", "time_in_intimate_zone", "time_in_personal_zone"):
        assert r[key] == f[key], key
    assert logged < coarse.metrics["steps"] / 2  # ... while stepping most periods coarse
    assert r["min_clearance_human_step"] <= r["min_clearance_human"]
    # Inside a zone while the centre distance is below zone + radii: a chord of the circle.
    for key, zone in (("time_in_intimate_zone", 0.45), ("time_in_personal_zone", 1.2)):
        chord = 2.0 * math.sqrt((zone + R_SUM) ** 2 - e**2) / v
        assert r[key] == pytest.approx(chord, abs=H + 1e-6), key
    assert r["max_overlap_human"] == 0.0
    assert r["path_length_ratio"] is None  # the goal is the start: no shortest path


def test_a_walker_through_a_parked_robot_is_a_collision_with_negative_clearance(
    tmp_path: Path,
) -> None:
    e, v = 0.15, 1.0
    sc = scenario(tmp_path, PARKED.format(duration=7.0) + walker(e, v))
    coarse, fine, _ = run_both(sc)
    r = coarse.metrics["robots"][0]
    assert r["collisions"]["human"] == 1
    assert r["min_clearance_human_step"] <= 0.0
    # The overlap of the two discs at their closest (centre distance e), not MuJoCo's
    # penetration depth, which saturates at the chassis height.
    assert r["max_overlap_human"] == pytest.approx(R_SUM - e, abs=1e-3)
    assert r["min_clearance_human"] > -0.14  # the control-rate MuJoCo distance, as before
    assert r["min_time_to_collision"] == 0.0  # overlapping
    chord = 2.0 * math.sqrt((0.45 + R_SUM) ** 2 - e**2) / v
    assert r["time_in_intimate_zone"] == pytest.approx(chord, abs=H + 1e-6)
    assert {k: r[k] for k in SOCIAL} == {k: fine.metrics["robots"][0][k] for k in SOCIAL}


def test_every_shipped_collision_comes_with_clearance_at_most_zero() -> None:
    hits = 0
    for name in scenario_names():
        # Goal-only driving forward only (no backing off): it walks into more humans.
        sc = load_scenario(name)
        sc = dataclasses.replace(
            sc, controller_params=sc.controller_params.with_component("speed", reverse_factor=0.0)
        )
        for r in Episode(sc, "goal").run().metrics["robots"]:
            if r["collisions"]["human"]:
                hits += 1
                assert r["min_clearance_human_step"] <= 0.0 < r["max_overlap_human"], name
    assert hits >= 5


def test_straight_drive_to_the_goal_has_path_ratio_and_spl_one(tmp_path: Path) -> None:
    text = PARKED.replace("goal = [0.0, 0.0]", "goal = [6.0, 0.0]").format(duration=10.0)
    result = Episode(scenario(tmp_path, text)).run()
    r = result.metrics["robots"][0]
    assert r["reached_goal"] and result.metrics["success"]
    assert r["path_length_ratio"] == pytest.approx(1.0, abs=1e-3)
    assert r["spl"] == pytest.approx(1.0, abs=1e-3)
    assert r["path_length_to_goal"] == pytest.approx(6.0 - 0.3, abs=6e-3)  # to the goal disc
    assert r["path_length"] > r["path_length_to_goal"]  # the stop overshoots into the disc
    # Nobody around: no clearance, zone time, time to collision or risk.
    assert r["min_clearance_human_step"] is None and r["min_time_to_collision"] is None
    assert r["time_in_personal_zone"] == 0.0 and r["max_overlap_human"] == 0.0
    assert r["first_risk_time"] is None and r["decision_latency"] is None
    agg = result.metrics["aggregate"]
    assert agg["spl"] == r["spl"] and agg["path_length_ratio"] == r["path_length_ratio"]


def test_time_to_collision_of_a_head_on_walker_is_gap_over_closing_speed(tmp_path: Path) -> None:
    # Head-on at 1 m/s toward the parked robot, then an instant turn away at t = 0.1 s: the
    # first period's extrapolation is the only one that collides.
    x0, v = 4.0, 1.0
    turn = "turns = [[0.1, 1.5707963267948966]]\nturn_rate = 100.0\n"
    sc = scenario(tmp_path, PARKED.format(duration=2.0) + walker(0.0, v, x=x0, extra=turn))
    result = Episode(sc).run()
    # Positions are sampled one physics step before the period end, at tau = 0.1 - H; the
    # robot creeps forward by a fraction of a millimetre while it settles on its wheels.
    tau, creep = 0.1 - H, result.positions[0, 0, 0]
    gap = x0 - v * tau - creep - R_SUM
    closing = v + creep / tau
    assert result.metrics["robots"][0]["min_time_to_collision"] == pytest.approx(gap / closing)


def test_time_to_collision_by_hand() -> None:
    p, w = np.array([[5.0 + R_SUM, 0.0]]), np.array([[-1.8, 0.0]])  # robot 0.8, human 1 m/s
    assert time_to_collision(p, w, R_SUM)[0] == pytest.approx(5.0 / 1.8)
    e, d = 0.3, 3.0  # offset head-on: touching once (d - v t)^2 + e^2 = R^2
    t = time_to_collision([d, e], [-1.0, 0.0], R_SUM)
    assert t == pytest.approx(d - math.sqrt(R_SUM**2 - e**2))
    assert time_to_collision([d, 0.5], [-1.0, 0.0], R_SUM) == math.inf  # passes by
    assert time_to_collision([d, 0.0], [1.0, 0.0], R_SUM) == math.inf  # moving apart
    assert time_to_collision([d, 0.0], [0.0, 0.0], R_SUM) == math.inf  # both still
    assert time_to_collision([0.2, 0.0], [1.0, 0.0], R_SUM) == 0.0  # overlapping


def test_path_to_goal_interpolates_the_crossing_of_the_goal_disc() -> None:
    p = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0], [6.0, 4.0]])
    # Enters the 0.5 m disc around (3, 4.2) on the second segment, at (3, 3.7).
    assert path_to_goal(p, (3.0, 4.2), 0.5) == pytest.approx(3.0 + 3.7)
    assert path_to_goal(p, (9.0, 9.0), 0.5) is None
    assert path_to_goal(p, (0.1, 0.0), 0.5) == 0.0


def test_jerk_by_hand_and_on_straight_and_turning_drives(tmp_path: Path) -> None:
    dt, radius, omega = 0.1, 2.0, 0.4
    t = np.arange(100) * dt
    circle = radius * np.stack([np.cos(omega * t), np.sin(omega * t)], axis=-1)
    np.testing.assert_allclose(mean_jerk(circle, dt), radius * omega**3, rtol=1e-3)
    line = np.stack([0.8 * t, 0.1 + 0 * t], axis=-1)
    np.testing.assert_allclose(mean_jerk(line, dt), 0.0, atol=1e-9)

    def drive(goal: str, name: str):
        text = PARKED.replace("goal = [0.0, 0.0]", f"goal = {goal}").format(duration=9.0)
        return Episode(scenario(tmp_path, text, name)).run()

    straight, turning = drive("[6.0, 0.0]", "straight"), drive("[0.0, 5.0]", "turning")
    cruise = (straight.t > 1.0) & (straight.t < 4.0)  # constant speed, straight
    assert mean_jerk(straight.positions[cruise, 0], dt).max() < 1e-6
    turn = (turning.t > 1.0) & (turning.t < 2.0)  # turning toward the goal on the left
    assert mean_jerk(turning.positions[turn, 0], dt).mean() > 0.2
    for res in (straight, turning):
        r = res.metrics["robots"][0]
        # Windows of four period ends that close by the time to goal.
        j = mean_jerk(res.positions[:, 0], dt)[res.t[3:] <= r["time_to_goal"] + 1e-9]
        assert r["mean_jerk"] == pytest.approx(j.mean(), rel=1e-12)
    assert turning.metrics["robots"][0]["mean_jerk"] > straight.metrics["robots"][0]["mean_jerk"]


@pytest.mark.parametrize("name", ["sharp_turn", "team_disagree"])
def test_decision_latency_is_first_spike_after_first_risk(name: str) -> None:
    sc = load_scenario(name)
    p = sc.controller_params.inputs
    result = Episode(sc, "snod").run()
    # At risk: the riskiest mover's risk reaches 1 / (1 + 2^att_power) (a collision course
    # 2 att_time away), u = u0 + att_gain * risk.
    risk = p.u0 + p.att_gain / (1.0 + 2.0**p.att_power)
    for i, r in enumerate(result.metrics["robots"]):
        at_risk = np.flatnonzero(result.u[:, i] >= risk)
        assert len(at_risk), r["name"]
        t_risk = result.t[at_risk[0]]
        spike = min(s for s in r["spikes"]["times"] if s >= t_risk)
        assert r["first_risk_time"] == t_risk
        assert r["decision_latency"] == pytest.approx(spike - t_risk, abs=1e-12)
        assert 0.0 <= r["decision_latency"] < sc.duration
    goal = Episode(sc, "goal").run().metrics["robots"]
    assert all(g["decision_latency"] is None for g in goal)  # it never decides
    assert any(g["first_risk_time"] is not None for g in goal)


def test_aggregate_over_a_team() -> None:
    sc = load_scenario("team_agree")  # goal-only, forward only: it walks into the humans
    sc = dataclasses.replace(
        sc, controller_params=sc.controller_params.with_component("speed", reverse_factor=0.0)
    )
    m = Episode(sc, "goal").run().metrics
    robots, agg = m["robots"], m["aggregate"]
    assert agg["min_clearance_human_step"] == min(r["min_clearance_human_step"] for r in robots)
    assert agg["max_overlap_human"] == max(r["max_overlap_human"] for r in robots) > 0
    assert agg["time_in_personal_zone"] == pytest.approx(
        sum(r["time_in_personal_zone"] for r in robots)
    )
    assert agg["min_time_to_collision"] == 0.0
    assert agg["spl"] == pytest.approx(np.mean([r["spl"] for r in robots]))
    assert agg["decision_latency"] is None  # goal-only never spikes


def test_snod_run_metrics_file_has_the_new_fields(tmp_path: Path) -> None:
    out = tmp_path / "m.json"
    assert cli.main(["run", "head_on", "--no-record", "--metrics", str(out)]) == 0
    m = json.loads(out.read_text())
    json.dumps(m, allow_nan=False)  # null, never inf or NaN
    r = m["robots"][0]
    assert set(SOCIAL) <= set(r) and set(m["aggregate"]) <= set(r)
    assert 0.0 < r["min_clearance_human_step"] <= r["min_clearance_human"]
    assert r["time_in_personal_zone"] > 0.0 and r["time_in_intimate_zone"] == 0.0
    assert r["decision_latency"] >= 0.0 and 0.0 < r["spl"] <= 1.0
    assert r["path_length_ratio"] >= 1.0 and r["min_time_to_collision"] > 0.0
