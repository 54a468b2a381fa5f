"""Interrupted runs: SIGINT and SIGTERM stop a run at the next control period, keep a valid
partial recording as `<stem>.interrupted.rrd`, print one line and exit 130 / 143; SIGKILL
cannot be caught, and leaves the earlier outputs as they were (docs/design.md, interrupted
runs). Real processes, real signals, recordings checked by `rerun rrd verify`."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import assert_rrd_verifies

from snod_mujoco.core.errors import Interrupted
from snod_mujoco.io import interrupt
from snod_mujoco.io.outputs import partial_path
from snod_mujoco.recording import read_scalars, record
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

# Long enough that the signal always arrives mid-run (about 10 s of wall time).
LONG = ["run", "team_agree", "--duration", "3600"]  # minutes of wall time: never over first


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _start(argv: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "snod_mujoco", *argv]
    return subprocess.Popen(
        cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )


def _wait_for_recording(folder: Path, proc: subprocess.Popen) -> None:
    """Until the run's temporary recording exists, then a second more: the run is in its loop.
    (The file stays empty until the run closes it: `recording/sink.py` holds the stream in
    memory, so its size says nothing; LONG lasts far longer than that second.)"""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if list(folder.glob(".a.rrd.*.partial.rrd")):
            time.sleep(1.0)  # well into the run
            assert proc.poll() is None, "the run ended before the signal: LONG is too short"
            return
        time.sleep(0.05)
    pytest.fail(f"the run did not start recording: {proc.poll()}")


@pytest.fixture()
def earlier(tmp_path: Path) -> tuple[Path, Path, str, str]:
    rrd, metrics = tmp_path / "a.rrd", tmp_path / "a.json"
    done = subprocess.run([sys.executable, "-m", "snod_mujoco", "run", "head_on", "--duration",
                           "1", "--save", str(rrd), "--metrics", str(metrics)],
                          capture_output=True, timeout=120)  # fmt: skip
    assert done.returncode in (0, 3), done.stderr
    return rrd, metrics, _digest(rrd), _digest(metrics)


@pytest.mark.parametrize(("how", "status"), [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_signal_stops_the_run_and_keeps_a_valid_partial_recording(
    tmp_path, earlier, how, status
) -> None:
    rrd, metrics, d_rrd, d_metrics = earlier
    proc = _start([*LONG, "--save", str(rrd), "--metrics", str(metrics)], tmp_path)
    _wait_for_recording(tmp_path, proc)
    proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=60)
    lines = err.strip().splitlines()
    kept = partial_path(rrd, "interrupted")
    assert proc.returncode == status and len(lines) == 1, (proc.returncode, lines)
    assert lines[0].startswith(f"interrupted: {how} at t=") and str(kept) in lines[0]
    assert_rrd_verifies(kept)
    t, _ = read_scalars(kept, "opinion/z")
    stopped = float(lines[0].split("t=")[1].split(" s")[0])
    assert len(t) > 0 and t[-1] == pytest.approx(stopped) and stopped < 900  # where it stopped
    assert _digest(rrd) == d_rrd and _digest(metrics) == d_metrics  # earlier files untouched
    assert not list(tmp_path.glob(".*"))  # no temporary file left


def test_sigkill_leaves_the_earlier_outputs_as_they_were(tmp_path, earlier) -> None:
    rrd, metrics, d_rrd, d_metrics = earlier
    proc = _start([*LONG, "--save", str(rrd), "--metrics", str(metrics)], tmp_path)
    _wait_for_recording(tmp_path, proc)
    proc.kill()
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert _digest(rrd) == d_rrd and _digest(metrics) == d_metrics
    assert_rrd_verifies(rrd)
    # What a kill leaves is the hidden temporary file beside them, never the path itself.
    assert [p.name.endswith(".partial.rrd") for p in tmp_path.glob(".*")] == [True]


def test_a_signal_during_compare_is_one_line(tmp_path) -> None:
    text = load_scenario("team_agree").source
    long = tmp_path / "long.toml"
    long.write_text(Path(text).read_text().replace("duration = ", "duration = 1800 # ", 1))
    for wait in (4.0, 8.0, 16.0):  # into the first of three runs of about 20 s each
        proc = _start(["compare", str(long)], tmp_path)
        time.sleep(wait)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
        if proc.returncode != -signal.SIGTERM:  # else: still importing on a slow machine
            break
    lines = [line for line in err.splitlines() if not line.startswith("compare")]  # progress
    assert proc.returncode == 143 and len(lines) == 1 and lines[0].startswith("interrupted: ")


class _SignalAt:
    """An observer that sends this process `signum` at the end of period `k`."""

    def __init__(self, k: int, signum: int) -> None:
        self.k, self.signum = k, signum

    def start(self, episode) -> None:
        pass

    def step(self, episode, info) -> None:
        if info.k == self.k:
            os.kill(os.getpid(), self.signum)

    def close(self, episode) -> None:
        pass


def test_the_loop_stops_at_the_next_control_period(tmp_path) -> None:
    path = tmp_path / "b.rrd"
    with interrupt.handling(), pytest.raises(Interrupted) as caught:
        record(Episode(load_scenario("head_on")), path, observers=[_SignalAt(4, signal.SIGTERM)])
    err = caught.value
    assert err.signum == signal.SIGTERM and err.exit_status == 143
    assert err.time == pytest.approx(0.5)  # periods 0..4 done: stopped before period 5
    assert err.partial == str(partial_path(path, "interrupted")) and not path.exists()
    t, _ = read_scalars(Path(err.partial), "opinion/z")
    assert len(t) == 5
    assert interrupt.pending() is None


def test_an_interrupted_video_leaves_the_earlier_video_as_it_was(tmp_path: Path) -> None:
    video = tmp_path / "a.gif"
    done = subprocess.run([sys.executable, "-m", "snod_mujoco", "run", "head_on", "--duration",
                           "0.5", "--no-record", "--video", str(video), "--video-size", "32x32"],
                          capture_output=True, timeout=120)  # fmt: skip
    assert done.returncode in (0, 3), done.stderr
    before = _digest(video)
    proc = _start([*LONG, "--no-record", "--video", "a.gif", "--video-size", "32x32"], tmp_path)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".a.gif.*.partial.gif")) and proc.poll() is None:
        assert time.monotonic() < deadline, "the run did not start its video"
        time.sleep(0.05)
    time.sleep(1.0)  # well into the run
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert _digest(video) == before  # the earlier video, untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.gif"]  # no temporary file left
