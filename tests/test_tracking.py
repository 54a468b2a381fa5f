"""The tracker (issue 22, item 2): constant-velocity Kalman tracks from noisy detections, with
gating and assignment, birth, confirmation, coasting through occlusions and death, against
ground truth that the tests draw themselves."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("filterpy")

from snod_mujoco.perception.tracking import Tracker, TrackerParams

DT = 0.1  # [s]: a 10 Hz scan


def _walk(t: np.ndarray, start, velocity) -> np.ndarray:
    return np.asarray(start, float) + np.outer(t, velocity)


def test_a_walker_is_confirmed_then_tracked_within_the_noise() -> None:
    rng = np.random.default_rng(0)
    t = np.arange(0, 8, DT)
    truth = _walk(t, (0.0, 0.0), (1.2, -0.4))
    tracker = Tracker(TrackerParams(position_noise=0.05))
    seen_at = None
    est_p, est_v = [], []
    for k, tk in enumerate(t):
        tracks = tracker.update(tk, truth[k] + rng.normal(0, 0.05, 2))
        if tracks and seen_at is None:
            seen_at = k
        if tracks:
            est_p.append(tracks[0].position)
            est_v.append(tracks[0].velocity)
    # Confirmed at its third detection (confirm_hits = 3), one track all along.
    assert seen_at == 2 and len({tr.id for tr in tracker.tracks}) == 1
    p_err = np.asarray(est_p)[20:] - truth[22:]
    v_err = np.asarray(est_v)[20:] - (1.2, -0.4)
    # After 2 s: position better than the detections' 5 cm, velocity within 0.15 m/s (RMS).
    assert np.sqrt((p_err**2).sum(axis=1).mean()) < 0.05
    assert np.sqrt((v_err**2).sum(axis=1).mean()) < 0.15


def test_two_walkers_crossing_keep_their_ids() -> None:
    rng = np.random.default_rng(1)
    t = np.arange(0, 6, DT)
    a = _walk(t, (-3.0, -3.0), (1.0, 1.0))  # an X: both at (0, 0) at t = 3 s
    b = _walk(t, (-3.0, 3.0), (1.0, -1.0))
    tracker = Tracker()
    ids_a, ids_b = set(), set()
    for k, tk in enumerate(t):
        z = np.stack([a[k], b[k]]) + rng.normal(0, 0.05, (2, 2))
        tracks = tracker.update(tk, z[::-1] if k % 2 else z)  # detections in any order
        if math.dist(a[k], b[k]) < 0.5:  # where they overlap, position cannot say who is who
            continue
        for tr in tracks:
            nearer_a = math.dist(tr.position, a[k]) < math.dist(tr.position, b[k])
            (ids_a if nearer_a else ids_b).add(tr.id)
    # Each walker was followed by one track, its own, before and after the crossing: the
    # velocities tell them apart where the positions cannot.
    assert len(ids_a) == 1 and len(ids_b) == 1 and ids_a != ids_b


def test_a_short_occlusion_is_coasted_and_a_long_one_ends_the_track() -> None:
    t = np.arange(0, 8, DT)
    truth = _walk(t, (0.0, 0.0), (1.0, 0.0))
    tracker = Tracker(TrackerParams(coast_time=1.0))
    hidden = (t >= 2.0) & (t < 2.6)  # 0.6 s behind a pillar
    gone = t >= 5.0  # then out of sight for good
    ids = []
    for k, tk in enumerate(t):
        z = [] if hidden[k] or gone[k] else [truth[k]]
        tracks = tracker.update(tk, z)
        ids.append([tr.id for tr in tracks])
        if hidden[k] and tracks:  # coasting on its prediction
            assert math.dist(tracks[0].position, truth[k]) < 0.1
    # Through the occlusion the same track; 1 s after the walker vanished, none.
    assert {i for row in ids[3:50] for i in row} == {0}
    assert ids[round(6.1 / DT)] == []


def test_a_stray_detection_never_becomes_a_track() -> None:
    tracker = Tracker()
    rng = np.random.default_rng(2)
    for k in range(50):
        z = rng.uniform(-5, 5, (1, 2))  # clutter: a new place every scan
        assert tracker.update(k * DT, z) == []


def test_the_gate_keeps_a_far_detection_from_a_track() -> None:
    tracker = Tracker()
    for k in range(5):
        tracker.update(k * DT, [(0.1 * k, 0.0)])
    (track,) = tracker.confirmed()
    tracker.update(5 * DT, [(3.0, 3.0)])  # 4 m from its prediction: a new, tentative track
    assert tracker.confirmed()[0].id == track.id and len(tracker.tracks) == 2


@pytest.mark.parametrize(
    ("field", "value"),
    [("position_noise", 0.0), ("gate_probability", 1.0), ("confirm_hits", 0), ("coast_time", -1)],
)
def test_bad_tracker_parameters_name_the_field(field: str, value: float) -> None:
    from snod_mujoco.core.errors import FieldError

    with pytest.raises(FieldError) as caught:
        TrackerParams(**{field: value})
    assert caught.value.field == field
