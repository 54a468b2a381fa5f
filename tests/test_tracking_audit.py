"""The tracking audit (issue 22, item 2 and 6): the sensed perception's tracks against the
ground truth, in the metrics of every run under it; and the audit's own arithmetic on records
built by hand, where every number is known."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from snod_mujoco.perception.sensed import SensedParams
from snod_mujoco.perception.tracking import TrackerParams
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.sim.tracking_audit import MATCH_RADIUS, TrackingRecord, audit


def _sensed(name: str, **tracking: float) -> Episode:
    params = SensedParams(tracking=TrackerParams(**tracking))
    return Episode(dataclasses.replace(load_scenario(name), perception=params), "snod")


@pytest.mark.parametrize("name", ["head_on", "crossing", "team_agree"])
def test_shipped_scenarios_are_tracked_within_the_sensors_noise(name: str) -> None:
    metrics = _sensed(name).run().metrics
    for robot in metrics["robots"]:
        tr = robot["tracking"]
        # A scan's 1 cm noise and the detector's few cm: well inside 6 cm.
        assert tr["position_rmse"] < 0.06 and tr["velocity_rmse"] < 0.2
        assert tr["track_breaks"] == 0 and tr["missed"] == 0 and tr["false_track_share"] == 0.0
        # Confirmed after 3 scans at 10 Hz: at least 0.2 s after first sight, and soon after.
        assert 0.2 - 1e-9 <= tr["confirm_delay_mean"] <= tr["confirm_delay_max"] < 1.0
        assert tr["first_sight"] is not None and tr["sight_to_decision"] > 0.0
    assert metrics["aggregate"]["tracking"]["track_breaks"] == 0


def test_a_slower_confirmation_shows_in_the_delay() -> None:
    fast = _sensed("head_on").run().metrics["robots"][0]["tracking"]
    slow = _sensed("head_on", confirm_hits=8).run().metrics["robots"][0]["tracking"]
    assert slow["confirm_delay_mean"] - fast["confirm_delay_mean"] == pytest.approx(0.5, abs=0.11)


def test_an_oracle_run_has_no_tracking_fields() -> None:
    metrics = Episode(load_scenario("head_on")).run(duration=2.0).metrics
    assert "tracking" not in metrics["robots"][0] and "tracking" not in metrics["aggregate"]


def _record(tracks_per_period, truth, visible) -> TrackingRecord:
    rec = TrackingRecord()
    for k, (rows, where, seen) in enumerate(zip(tracks_per_period, truth, visible, strict=True)):
        rec.times.append(0.1 * k)
        rec.truth.append(np.asarray(where, dtype=float).reshape(-1, 2))
        rec.visible.append(np.asarray([seen], dtype=bool))
        rec.tracks.append([rows])
    return rec


def test_the_audit_counts_breaks_ghosts_delays_and_misses() -> None:
    # Two people standing at (0, 0) and (5, 0); both visible from period 1; a third at (9, 9)
    # visible from period 2 and never tracked.
    truth = [[(0, 0), (5, 0), (9, 9)]] * 6
    visible = [[0, 0, 0], [1, 1, 0], [1, 1, 1], [1, 1, 1], [1, 1, 1], [1, 1, 1]]
    off = 0.3  # each track this far off its person, standing still: errors known
    tracks = [
        [],
        [],
        [(0, off, 0, 0, 0)],  # person 0 confirmed at 0.2 s: 0.1 s after first sight
        [(0, off, 0, 0, 0), (1, 5 + off, 0, 0, 0)],  # person 1 at 0.3 s: 0.2 s after
        [(2, off, 0, 0, 0), (1, 5 + off, 0, 0, 0), (3, 2.5, 0, 0, 0)],  # 0 re-tracked; a ghost
        [(2, off, 0, 0, 0), (1, 5 + off, 0, 0, 0)],
    ]
    (row,) = audit(_record(tracks, truth, visible), [[0.05, 0.45]])
    assert row["position_rmse"] == pytest.approx(off)
    assert row["velocity_rmse"] == pytest.approx(0.0)
    assert row["track_breaks"] == 1  # person 0: track 0, then track 2
    assert row["confirm_delay_mean"] == pytest.approx(0.15) and row["confirm_delay_max"] == (
        pytest.approx(0.2)
    )
    assert row["missed"] == 1
    assert row["false_track_share"] == pytest.approx(1 / 8)  # the ghost, 2.5 m from anyone
    assert MATCH_RADIUS < 2.5
    assert row["first_sight"] == pytest.approx(0.1)
    assert row["sight_to_decision"] == pytest.approx(0.35)  # the decision at 0.45 s


def test_an_audit_of_nothing_seen_is_empty_not_an_error() -> None:
    (row,) = audit(_record([[], []], [[(0, 0)]] * 2, [[0], [0]]), [[]])
    assert row["position_rmse"] is None and row["first_sight"] is None
    assert row["sight_to_decision"] is None and row["missed"] == 0
