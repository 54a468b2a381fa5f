"""`snod run --controller navground_*`: a peer run through `snod run`, with real navground runs and
real recordings read back. Its metrics are navground's (`run_peer`), its recording replays the
peer's trajectory in the MuJoCo scene, and without navground it is one error line, exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_rrd_verifies

from snod_mujoco import cli
from snod_mujoco.baselines import PEERS
from snod_mujoco.cli.run import FAILURE_STATUS
from snod_mujoco.recording import read_column, read_events, read_properties, read_scalars
from snod_mujoco.scenario.load import load_scenario

F32 = 1e-6  # Rerun stores poses as float32
# A process in which `import navground` fails, as in an install without the `navground` extra.
NO_NAVGROUND = "import sys; sys.modules['navground'] = None\n"
# A robot parked on its goal and a human walking straight through it: one collision, FAILURE.
PARKED = """\
world = "open"
duration = 6.0

[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [0.0, 0.0]

[[humans]]
type = "waypoints"
start = [-4.0, 0.0]
waypoints = [[6.0, 0.0]]
speeds = [1.5]
"""


def without_metrics_wall_time(metrics: dict) -> dict:
    return {k: v for k, v in json.loads(json.dumps(metrics)).items() if k != "wall_time"}


@pytest.fixture(scope="module")
def orca(tmp_path_factory: pytest.TempPathFactory):
    """`snod run head_on --controller navground_orca` with a recording and metrics, and the
    peer's own run of the same scenario."""
    pytest.importorskip("navground")
    from snod_mujoco.baselines.navground import simulate

    out = tmp_path_factory.mktemp("peer")
    rrd, metrics = out / "orca.rrd", out / "orca.json"
    argv = ["run", "head_on", "--controller", "navground_orca", "--save", str(rrd),
            "--metrics", str(metrics)]  # fmt: skip
    status = cli.main(argv)
    return status, rrd, json.loads(metrics.read_text()), simulate(load_scenario("head_on"),
                                                                  "navground_orca")  # fmt: skip


def test_the_metrics_file_is_the_peers_own_run(orca, capsys) -> None:
    status, _, written, run = orca
    assert without_metrics_wall_time(written) == without_metrics_wall_time(run.metrics)
    assert written["controller"] == "navground_orca" and written["planner"] == "ORCA"
    assert status == (0 if written["success"] else FAILURE_STATUS)


def test_the_table_prints_like_any_controllers(tmp_path, capsys, monkeypatch) -> None:
    pytest.importorskip("navground")
    monkeypatch.chdir(tmp_path)
    status = cli.main(["run", "head_on", "--controller", "navground_hl"])
    out = capsys.readouterr().out
    assert "head_on / navground_hl / seed 0: SUCCESS" in out and status == 0
    assert out.splitlines()[2].split()[:2] == ["robot0", "yes"]  # the per-robot row
    assert "navground's planners draw no noise" in out
    default = Path("runs") / "head_on_navground_hl_seed0.rrd"  # recorded by default
    assert f"replay:  rerun {default}" in out and (tmp_path / default).is_file()


def test_the_recording_replays_the_peers_trajectory(orca) -> None:
    _, rrd, _, run = orca
    assert_rrd_verifies(rrd)
    index = run.sample_steps[1:]  # one physics step before each period's end, as MuJoCo's
    period = load_scenario("head_on").physics.control_period
    t, tr = read_column(rrd, "world/robots/robot0/chassis", "Transform3D:translation")
    assert len(t) == len(run.commands) and len(t) > 100
    np.testing.assert_allclose(t, (np.arange(len(t)) + 1) * period, rtol=0, atol=1e-9)
    xy = np.array([r[0] for r in tr])[:, :2]
    np.testing.assert_allclose(xy, run.robots[index, 0], rtol=0, atol=F32 * 20)
    assert np.ptp(xy[:, 0]) > 10.0  # it crossed the floor
    _, q = read_column(rrd, "world/robots/robot0/chassis", "Transform3D:quaternion")
    yaw = [2 * np.arctan2(r[0][2], r[0][3]) for r in q]  # xyzw about +z
    np.testing.assert_allclose(np.unwrap(yaw), np.unwrap(run.headings[1:, 0]), atol=1e-5)
    _, human = read_column(rrd, "world/humans/human0/human", "Transform3D:translation")
    np.testing.assert_allclose(np.array([r[0] for r in human])[:, :2], run.humans[index, 0],
                               rtol=0, atol=F32 * 20)  # fmt: skip
    _, strips = read_column(rrd, "world/trajectories", "LineStrips3D:strips")
    segs = np.array([row[0] for row in strips])  # the robot's path, segment by segment
    np.testing.assert_allclose(segs[:, 1, :2], run.robots[index, 0], rtol=0, atol=F32 * 20)


def test_the_recording_has_clearance_and_commands_and_no_opinions(orca) -> None:
    _, rrd, written, run = orca
    _, clear = read_scalars(rrd, "clearance/human")
    assert np.min(clear) == written["robots"][0]["min_clearance_human"]  # the metric's minimum
    _, v = read_scalars(rrd, "command/v")
    np.testing.assert_array_equal(v[:, 0], run.commands[:, 0, 0])
    assert v.max() > 0.5
    for entity in ("opinion/z", "opinion/u_s", "attention/u", "attention/gain", "opinion/h"):
        _, values = read_scalars(rrd, entity)
        assert values.shape == v.shape and np.all(np.isnan(values)), entity  # gaps, not zeros
    props = read_properties(rrd)
    assert props["run"]["controller"] == "navground_orca" and props["run"]["scenario"] == "head_on"
    assert props["peer"]["planner"] == "ORCA" and "navground" in props["peer"]["simulator"]
    assert "opinion/z" in props["peer"]["empty_panels"]


def test_a_peers_collision_is_in_the_recording_and_the_status_is_failure(tmp_path) -> None:
    pytest.importorskip("navground")
    scenario = tmp_path / "parked.toml"
    scenario.write_text(PARKED)
    rrd, metrics = tmp_path / "p.rrd", tmp_path / "p.json"
    status = cli.main(["run", str(scenario), "--controller", "navground_hl", "--save", str(rrd),
                       "--metrics", str(metrics)])  # fmt: skip
    assert status == FAILURE_STATUS
    (robot,) = json.loads(metrics.read_text())["robots"]
    assert robot["collisions"]["human"] == 1
    lines = [text for _, level, text in read_events(rrd) if "collision" in text]
    assert len(lines) == 1 and "human0" in lines[0]
    t, _ = read_column(rrd, "world/events/collisions", "Points3D:positions")
    assert len(t) == 1 and t[0] == pytest.approx((4.0 - 0.45) / 1.5, abs=0.003)


@pytest.mark.parametrize("peer", tuple(PEERS))
def test_every_peer_is_a_controller_choice(peer, tmp_path, capsys) -> None:
    pytest.importorskip("navground")
    assert cli.main(["run", "empty", "--controller", peer, "--no-record",
                     "--duration", "0.5"]) == FAILURE_STATUS  # fmt: skip
    assert f"empty / {peer} / seed 0" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["head_on", "--controller", "navground_hl", "--video", "v.mp4"],
         "error: v.mp4: --video: navground_hl is a peer: it has no opinions to draw"),
    ],
)  # fmt: skip
def test_what_a_peer_cannot_do_is_one_line_and_exit_2(argv, message, tmp_path, capsys,
                                                      monkeypatch) -> None:  # fmt: skip
    pytest.importorskip("navground")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["run", *argv, "--metrics", "m.json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_without_navground_a_peer_is_one_line_naming_the_extra(tmp_path) -> None:
    code = NO_NAVGROUND + (
        "from snod_mujoco.cli import main\n"
        "raise SystemExit(main(['run', 'head_on', '--controller', 'navground_orca', "
        "'--metrics', 'm.json']))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)  # fmt: skip
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.startswith(
        "error: snod run: --controller: navground_orca: the navground "
        "extra is not installed: pip install 'snod-mujoco[navground]'"
    )
    assert res.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
