"""Peer baselines (`snod_mujoco.baselines`): navground's planners on our scenarios.

Real navground runs (no mocks): goals and collisions agree with the geometry of the recorded
trajectories, humans follow their scripts exactly, runs are deterministic, and a campaign runs a
peer variant on the same samples as one of our controllers. Skipped without navground.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco.baselines import PEERS, run_peer
from snod_mujoco.baselines.navground import PeerRun, geometry, simulate
from snod_mujoco.campaign import load_campaign, sample
from snod_mujoco.campaign.results import read_rows
from snod_mujoco.campaign.run import run_campaign
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.segments import edge_distances
from snod_mujoco.scenario.load import Scenario, load_scenario, parse_scenario

pytest.importorskip("navground")  # importing the package above needs no navground

ALL = tuple(PEERS)


def scenario(robots: list[dict], humans: list[dict], duration: float, world: str = "open"):
    """A scenario from plain tables, as a scenario file would give them."""
    doc = {"world": world, "duration": duration, "robots": robots, "humans": humans}
    return parse_scenario(doc, "test.toml", "test")


def walker(start: list[float], to: list[float], speed: float) -> dict:
    return {"type": "waypoints", "start": start, "waypoints": [to], "speeds": [speed]}


# A robot parked on its goal, and a human walking straight through it at 1.5 m/s.
PARKED = scenario([{"start": [0, 0], "heading": 0, "goal": [0, 0]}],
                  [walker([-4, 0], [6, 0], 1.5)], 8.0)  # fmt: skip
# A human standing on the robot's goal: reaching it would mean overlapping the human.
ON_GOAL = scenario([{"start": [0, 0], "heading": 0, "goal": [6, 0]}],
                   [{"type": "waypoints", "start": [6, 0]}], 15.0)  # fmt: skip


def head_on(index: int = 0) -> Scenario:
    return sample(load_campaign("head_on"), index).scenario


def geometric_onsets(scn: Scenario, run: PeerRun) -> np.ndarray:
    """Robot-human contact onsets per robot, recomputed from the recorded trajectory."""
    geo = geometry(scn)
    r_sum = geo.robot_radius[:, None] + geo.human_radius[None, :]
    d = run.robots[:-1, :, None, :] - run.humans[:-1, None, :, :]
    contact = np.hypot(d[..., 0], d[..., 1]) < r_sum  # (N, R, M)
    before = np.concatenate([np.zeros_like(contact[:1]), contact[:-1]])
    return np.count_nonzero(contact & ~before, axis=(0, 2))


@pytest.mark.parametrize("peer", ALL)
def test_a_head_on_sample_reaches_the_goal_and_collisions_match_the_geometry(peer) -> None:
    for scn in (head_on(), PARKED):
        run = simulate(scn, peer)
        counted = [r["collisions"]["human"] for r in run.metrics["robots"]]
        assert counted == geometric_onsets(scn, run).tolist()
    head = simulate(head_on(), peer).metrics
    (robot,) = head["robots"]
    assert robot["reached_goal"] and robot["time_to_goal"] < head["sim_time"]
    assert head["success"] == (not any(robot["collisions"].values()))
    assert head["simulator"].startswith("navground ") and head["planner"] == PEERS[peer].planner


def test_a_human_walking_into_a_parked_robot_is_one_collision_at_the_touching_step() -> None:
    run = simulate(PARKED, "navground_hl")
    (robot,) = run.metrics["robots"]
    assert robot["reached_goal"] and robot["path_length"] == 0.0  # it never moved
    assert robot["collisions"] == {"human": 1, "robot": 0, "wall": 0}
    assert not run.metrics["success"]
    # The human's centre is 0.45 m (0.2 + 0.25) from the robot's at t = (4 - 0.45) / 1.5 s.
    (event,) = run.events
    assert event.kind == "human" and event.other == "human0"
    assert event.time == pytest.approx((4.0 - 0.45) / 1.5, abs=0.002 + 1e-9)
    assert robot["max_overlap_human"] == pytest.approx(0.45, abs=0.002)


def test_a_human_standing_on_the_goal_means_no_success() -> None:
    metrics = run_peer(ON_GOAL, "navground_hl")
    (robot,) = metrics["robots"]
    assert not robot["reached_goal"] and robot["time_to_goal"] is None
    assert not metrics["success"]


def test_robots_that_start_overlapping_count_one_robot_collision_each() -> None:
    robots = [{"start": [0, 0], "heading": 0, "goal": [0, 0]},
              {"start": [0.3, 0], "heading": 0, "goal": [0.3, 0]}]  # fmt: skip
    run = simulate(scenario(robots, [], 1.0), "navground_orca")
    assert [r["collisions"]["robot"] for r in run.metrics["robots"]] == [1, 1]
    assert [e.robot for e in run.events] == ["robot0", "robot1"]
    assert np.hypot(*(run.robots[-1, 1] - run.robots[-1, 0])) >= 0.4  # navground separated them
    assert all(r["min_clearance_human"] is None for r in run.metrics["robots"])


def test_humans_follow_their_scripts_exactly() -> None:
    scn = sample(load_campaign("crowd"), 1).scenario  # several humans, polylines with corners
    run = simulate(scn, "navground_hl")
    period = scn.physics.control_period
    control_times = np.arange(len(run.perceived)) * period
    for j, human in enumerate(scn.humans):
        assert np.array_equal(run.humans[:, j], human.poses(run.t)[:, :2])
        # What the planners saw (navground stores float32).
        expected = human.poses(control_times)[:, :2]
        np.testing.assert_allclose(run.perceived[:, j], expected, rtol=0, atol=1e-5)
        ahead = human.poses(control_times + scn.physics.timestep)[:, :2]
        velocity = (ahead - expected) / scn.physics.timestep
        np.testing.assert_allclose(run.perceived_velocity[:, j], velocity, rtol=0, atol=1e-3)
        walking = np.hypot(*velocity.T) > 0
        assert walking.any() and np.hypot(*velocity[walking].T).max() <= human.max_speed + 1e-6


def test_two_runs_are_identical_apart_from_wall_time() -> None:
    scn = sample(load_campaign("crowd"), 0).scenario
    a, b = simulate(scn, "navground_hl"), simulate(scn, "navground_hl")
    assert np.array_equal(a.robots, b.robots)
    a.metrics.pop("wall_time"), b.metrics.pop("wall_time")
    assert json.dumps(a.metrics) == json.dumps(b.metrics)


def test_stop_at_goal_ends_the_run_when_every_robot_is_there() -> None:
    whole, early = simulate(head_on(), "navground_hl"), run_peer(head_on(), "navground_hl",
                                                                  stop_at_goal=True)  # fmt: skip
    t_goal = whole.metrics["robots"][0]["time_to_goal"]
    assert early["sim_time"] == pytest.approx(t_goal)
    assert early["robots"][0]["time_to_goal"] == t_goal
    assert early["steps"] < whole.metrics["steps"]


def test_bad_peers_and_worlds_are_input_errors() -> None:
    with pytest.raises(InputError, match="'rl' is not a peer") as err:
        simulate(head_on(), "rl")
    assert err.value.field == "controller"


WALLED = """
description = "a robot beside a corridor wall, a human walking at it in its lane"
world = "corridor"
duration = 20.0
[[robots]]
start = [-8.0, 1.5]
heading = 0.0
goal = [8.0, 1.5]
[[humans]]
type = "walker"
start = [4.0, 1.4]
heading = 3.1416
speed = 1.0
"""


@pytest.mark.parametrize("peer", ["navground_hl", "navground_orca"])
def test_the_peers_see_the_walls_as_line_obstacles(tmp_path, peer: str) -> None:
    """The corridor's walls go to navground as its walls: its robot never comes within its
    radius of one (measured here, from the recorded centres), and HL passes the human."""
    path = tmp_path / "walled.toml"
    path.write_text(WALLED)
    scenario = load_scenario(path)
    run = simulate(scenario, peer)
    gap = edge_distances(run.robots[:, 0], geometry(scenario).wall_edges)[0].min(axis=1) - 0.2
    assert gap.min() > -1e-3, gap.min()
    assert run.metrics["robots"][0]["collisions"]["wall"] == 0
    # Never touching a wall, never pinned; reported as for our robots in a walled world.
    assert run.metrics["robots"][0]["time_pinned"] == 0.0
    assert run.metrics["aggregate"]["time_pinned"] == 0.0
    if peer == "navground_hl":
        assert run.metrics["success"]


def test_a_peer_pushing_into_a_wall_is_pinned(tmp_path) -> None:
    """The judge's time_pinned counts the periods that end with a peer's disc on a wall while
    it commands motion: HL's real path in the corridor never; the same path moved onto the
    wall's face, every period while commanding 1 m/s and none while standing."""
    from snod_mujoco.baselines.judging import judge

    path = tmp_path / "walled.toml"
    path.write_text(WALLED)
    scenario = load_scenario(path)
    run = simulate(scenario, "navground_hl")
    geo = geometry(scenario)
    n = scenario.physics.substeps
    periods = len(run.commands)
    reached = np.zeros((periods, 1), dtype=bool)
    # The same recorded path judged with every period commanding 1 m/s, and with none: only
    # periods ending within the disc's radius of a wall could count, and this path has none.
    for speed in (1.0, 0.0):
        speeds = np.full((periods, 1), speed)
        out = judge(scenario, "navground_hl", geo, run.robots, run.humans, reached, [], n, speeds)
        assert out["robots"][0]["time_pinned"] == 0.0
    # Moved onto the wall's face (y = 2 - 0.1: the disc of radius 0.2 over it) for the whole
    # run: every period pinned while it commands motion, none while it stands.
    pressed = run.robots.copy()
    pressed[:, 0, 1] = 1.9
    for speed, expect in ((1.0, periods * scenario.physics.control_period), (0.0, 0.0)):
        speeds = np.full((periods, 1), speed)
        out = judge(scenario, "navground_hl", geo, pressed, run.humans, reached, [], n, speeds)
        assert out["robots"][0]["time_pinned"] == pytest.approx(expect)


def test_a_peer_robot_touching_a_wall_is_a_wall_contact_onset() -> None:
    """The judge finds robot-wall onsets from the recorded discs, as it does for humans."""
    from snod_mujoco.baselines.judging import _wall_onsets

    geo = geometry(load_scenario("corridor"))
    # A robot drifting toward the left wall's inner face (y = 2) and back: one onset, when its
    # centre first comes within its radius (0.2 m) of it.
    y = np.concatenate([np.linspace(1.505, 1.905, 41), np.linspace(1.905, 1.505, 41)])
    pre = np.stack([np.zeros_like(y), y], axis=-1)[:, None, :]
    events = []
    _wall_onsets(pre, geo, 0.002, ["robot0"], events)
    assert [(e.kind, e.robot) for e in events] == [("wall", "robot0")]
    assert events[0].time == pytest.approx(np.flatnonzero(y > 1.8)[0] * 0.002)


CAMPAIGN = """\
family = "head_on"
samples = 2
seed = 3

[base]
duration = 15.0

[[variants]]
name = "snod"
controller = "snod"

[[variants]]
name = "hl"
controller = "navground_hl"
{params}
"""


def test_a_campaign_runs_a_peer_on_the_same_samples(tmp_path: Path) -> None:
    path = tmp_path / "peers.toml"
    path.write_text(CAMPAIGN.format(params="params = { cruise_speed = 0.7 }"))
    campaign = load_campaign(path)
    folder = run_campaign(campaign, workers=1, out_dir=tmp_path / "out", progress=False)
    rows = read_rows(folder)
    assert [(r["sample"], r["variant"]) for r in rows] == [(0, "hl"), (0, "snod"),
                                                            (1, "hl"), (1, "snod")]  # fmt: skip
    assert all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    for peer_row, ours in (rows[0:2], rows[2:4]):
        params = {k: v for k, v in peer_row.items() if k.startswith("param.")}
        assert params and params == {k: v for k, v in ours.items() if k.startswith("param.")}
        assert peer_row["controller"] == "navground_hl" and ours["controller"] == "snod"
        assert peer_row["simulator"].startswith("navground") and ours["simulator"] is None
        # The row depends only on (file, sample, variant): the same run outside the campaign.
        drawn = campaign.variant("hl").apply(sample(campaign, peer_row["sample"]).scenario)
        assert drawn.controller_params.task.cruise_speed == 0.7
        again = run_peer(drawn, "navground_hl")
        stored = json.loads(peer_row["metrics_json"])
        stored.pop("wall_time"), again.pop("wall_time")
        assert stored == json.loads(json.dumps(again))
    assert (folder / "summary.json").is_file()


@pytest.mark.parametrize(
    ("params", "field", "message"),
    [
        ("params = { k_z = 3.0 }", "variants[1].params.k_z", "uses only cruise_speed"),
        ("sweep = { Ku = [1.0] }", "variants[1].sweep.Ku", "uses only cruise_speed"),
    ],
)
def test_a_peer_variant_takes_only_the_parameters_a_peer_reads(tmp_path, params, field,
                                                               message) -> None:  # fmt: skip
    path = tmp_path / "bad.toml"
    path.write_text(CAMPAIGN.format(params=params))
    with pytest.raises(InputError, match=message) as err:
        load_campaign(path)
    assert err.value.field == field


def test_an_unknown_variant_controller_lists_ours_and_the_peers(tmp_path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(CAMPAIGN.format(params="").replace("navground_hl", "navground_xyz"))
    with pytest.raises(InputError) as err:
        load_campaign(path)
    assert err.value.field == "variants[1].controller"
    assert "snod, nod, goal" in err.value.what and all(p in err.value.what for p in PEERS)
