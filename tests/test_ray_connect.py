"""Reaching a Ray cluster (`parallel.cluster`, `--address`, `--connect-timeout`): an address
where nothing answers is one error line with status 2 within the timeout, before anything is
written; SIGTERM stops the probe at once and leaves no process behind; a real Ray instance
answers."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from snod_mujoco.core.errors import InputError
from snod_mujoco.parallel.cluster import probe

TINY = """\
family = "head_on"
samples = 2
[[variants]]
name = "snod"
controller = "snod"
"""


@pytest.fixture
def not_ray() -> Iterator[int]:
    """The port of a TCP server on 127.0.0.1 that accepts connections and never answers (as
    a firewall's tarpit or another service would): Ray's client waits on it."""
    server = socket.create_server(("127.0.0.1", 0))
    held: list[socket.socket] = []

    def accept() -> None:
        while True:
            try:
                held.append(server.accept()[0])
            except OSError:  # closed
                return

    threading.Thread(target=accept, daemon=True).start()
    yield server.getsockname()[1]
    server.close()
    for conn in held:
        conn.close()


def _snod(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    return subprocess.Popen([sys.executable, "-m", "snod_mujoco", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip


@pytest.mark.parametrize("command", ["campaign", "map"])
def test_an_address_with_nothing_listening_is_one_line_at_once(command, tmp_path) -> None:
    (tmp_path / "c.toml").write_text(TINY)
    target = ["c.toml"] if command == "campaign" else ["--grid", "4", "--t-end", "10"]
    start = time.monotonic()
    proc = _snod([command, *target, "--backend", "ray", "--address", "127.0.0.1:1",
                  "--out", "out", "--no-progress"], tmp_path)  # fmt: skip
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2, err
    assert err == "error: --address 127.0.0.1:1: no Ray cluster answered within 30 s\n"
    assert time.monotonic() - start < 20  # a refused connection: no waiting on the timeout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]  # no out/: nothing written


def test_a_listener_that_is_not_ray_times_out_as_asked(not_ray, tmp_path) -> None:
    (tmp_path / "c.toml").write_text(TINY)
    address = f"127.0.0.1:{not_ray}"
    start = time.monotonic()
    proc = _snod(["campaign", "c.toml", "--backend", "ray", "--address", address,
                  "--connect-timeout", "3", "--out", "out"], tmp_path)  # fmt: skip
    _, err = proc.communicate(timeout=60)
    took = time.monotonic() - start
    assert proc.returncode == 2
    assert err == f"error: --address {address}: no Ray cluster answered within 3 s\n"
    assert 3 <= took < 12, took  # the timeout, plus starting Python and loading the campaign
    assert not (tmp_path / "out").exists()


def test_sigterm_during_the_probe_stops_it_and_leaves_no_process(not_ray, tmp_path) -> None:
    psutil = pytest.importorskip("psutil")
    (tmp_path / "c.toml").write_text(TINY)
    proc = _snod(["campaign", "c.toml", "--backend", "ray", "--address", f"127.0.0.1:{not_ray}",
                  "--connect-timeout", "120", "--out", "out"], tmp_path)  # fmt: skip
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + 30
    while not parent.children() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # the probe's child is inside `import ray` or ray.init's retries now
    children = parent.children(recursive=True)
    assert children, "the probe's child process never started"
    start = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - start < 5
    assert proc.returncode == 143 and err == "interrupted: SIGTERM: nothing written\n", err
    _, alive = psutil.wait_procs(children, timeout=5)
    assert not alive, alive
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("flags", "words"),
    [
        (["--connect-timeout", "nan"], "--connect-timeout: nan must be a number of seconds > 0"),
        (["--connect-timeout", "0"], "--connect-timeout: 0 must be a number of seconds > 0"),
        (["--connect-timeout", "-5"], "--connect-timeout: -5 must be a number of seconds > 0"),
        (["--connect-timeout", "inf"], "--connect-timeout: inf must be a number of seconds"),
        (["--connect-timeout", "1e9"], "and <= 3600"),
    ],
)
@pytest.mark.parametrize("command", ["campaign", "map"])
def test_a_bad_connect_timeout_is_one_line(command, flags, words, tmp_path, capsys) -> None:
    from snod_mujoco import cli

    (tmp_path / "c.toml").write_text(TINY)
    target = [str(tmp_path / "c.toml")] if command == "campaign" else []
    argv = [command, *target, "--backend", "ray", "--address", "127.0.0.1:1", *flags]
    assert cli.main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err, err
    assert cli.main([command, *target, "--connect-timeout", "5"]) == 2
    assert "--connect-timeout: needs --address" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_probe_reaches_a_real_ray_instance() -> None:
    ray = pytest.importorskip("ray")
    import logging

    ray.init(num_cpus=1, include_dashboard=False, logging_level=logging.ERROR,
             log_to_driver=False)  # fmt: skip
    try:
        address = ray.get_runtime_context().gcs_address
        probe(address, 60)  # returns: the cluster answered
        with pytest.raises(InputError, match="no Ray cluster answered within 60 s"):
            probe("127.0.0.1:1", 60)
    finally:
        ray.shutdown()
