"""What the robot saw, in the recording (issue 22, item 7): under the sensed perception a
recording carries each robot's scan, the obstacles it found and its tracks with their
uncertainty, and marks each human seen or hidden; read back with Rerun's own reader. An oracle
recording carries none of it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco.recording.observer import RecordingObserver
from snod_mujoco.recording.reader import entity_paths, read_column
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

SCENE = """
description = "recording of what the robot saw"
world = "corridor"
duration = 3.0

[perception]
type = "{perception}"

[[robots]]
start = [-6.0, 0.0]
heading = 0.0
goal = [6.0, 0.0]

# Seen: 2 m ahead, walking away.
[[humans]]
type = "walker"
start = [-4.0, 0.0]
heading = 0.0
speed = 0.9

# Hidden behind the first one all along: 1.5 m behind it, at its speed.
[[humans]]
type = "walker"
start = [-2.5, 0.0]
heading = 0.0
speed = 0.9
"""


@pytest.fixture(scope="module")
def sensed_recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Episode]:
    folder = tmp_path_factory.mktemp("perceived")
    scenario = folder / "scene.toml"
    scenario.write_text(SCENE.format(perception="sensed"))
    ep = Episode(load_scenario(scenario), "goal")
    path = folder / "sensed.rrd"
    ep.run(observers=[RecordingObserver(path)])
    return path, ep


def test_the_scan_obstacles_and_tracks_are_recorded(sensed_recording) -> None:
    path, _ = sensed_recording
    base = "world/perceived/robot0"
    assert {f"{base}/scan", f"{base}/obstacles", f"{base}/tracks"} <= entity_paths(path)
    t, scans = read_column(path, f"{base}/scan", "Points3D:positions")
    assert len(t) == 30  # every period (10 Hz scans, 10 Hz control)
    for row in scans:  # the returns lie on the walls (|y| = 2) or on the seen human
        xy = np.array(row)[:, :2]
        on_wall = np.abs(np.abs(xy[:, 1]) - 2.0) < 0.05
        assert on_wall.mean() > 0.8 and len(xy) > 100
    _, strips = read_column(path, f"{base}/obstacles", "LineStrips3D:strips")
    last = [np.array(s) for s in strips[-1]]
    assert last and all(abs(abs(s[0][1]) - 2.0) < 0.06 for s in last)
    t, tracks = read_column(path, f"{base}/tracks", "Points3D:positions")
    _, radii = read_column(path, f"{base}/tracks", "Points3D:radii")
    # From the 3rd scan on, one track: the seen human, never the hidden one.
    assert all(len(row) == 1 for row in tracks[3:])
    for ti, row in zip(t[3:], tracks[3:], strict=True):
        assert math.dist(row[0][:2], (-4.0 + 0.9 * ti, 0.0)) < 0.1
    assert 0.05 <= radii[-1][0] < 0.2  # 2 sigma: a few cm, drawn at least 5 cm


def test_seen_and_hidden_humans_are_marked_apart(sensed_recording) -> None:
    path, _ = sensed_recording
    _, seen = read_column(path, "world/perceived/humans/seen", "Points3D:positions")
    _, hidden = read_column(path, "world/perceived/humans/hidden", "Points3D:positions")
    # Every period: the first human seen, the one behind it hidden, each marked over its head.
    assert all(len(row) == 1 for row in seen) and all(len(row) == 1 for row in hidden)
    assert all(row[0][0] < h[0][0] for row, h in zip(seen, hidden, strict=True))


def _time_range_overrides(path: Path) -> dict[str, list]:
    """{overridden entity: its VisibleTimeRanges} of the recording's blueprint."""
    from rerun.chunk import RrdReader

    reader, out = RrdReader(str(path)), {}
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            _, _, entity = chunk.entity_path.partition("/ViewContents/overrides/")
            batch = chunk.to_record_batch()
            if entity and "VisibleTimeRanges:ranges" in batch.schema.names:
                out[entity.removesuffix("/visualizers")] = batch.column(
                    "VisibleTimeRanges:ranges"
                ).to_pylist()[-1]
    return out


def test_the_3d_view_draws_them_as_they_are_now(sensed_recording) -> None:
    path, _ = sensed_recording
    overrides = _time_range_overrides(path)
    logged = {e for e in entity_paths(path) if e.startswith("world/perceived/")}
    assert logged and set(overrides) == logged
    for ranges in overrides.values():  # the last 50 ms only: one sample of a 0.1 s period
        assert len(ranges) == 1 and ranges[0]["range"] == {"start": -50_000_000, "end": 0}


def test_an_oracle_recording_has_none_of_it(tmp_path: Path) -> None:
    scenario = tmp_path / "scene.toml"
    scenario.write_text(SCENE.format(perception="oracle"))
    path = tmp_path / "oracle.rrd"
    Episode(load_scenario(scenario), "goal").run(observers=[RecordingObserver(path)])
    assert not any(e.startswith("world/perceived") for e in entity_paths(path))
