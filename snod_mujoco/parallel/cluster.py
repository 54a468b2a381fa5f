"""Starting Ray, the distributed backend of `parallel.loop` (the `ray` extra).

Joining a cluster (`--address`) is bounded in time: Ray's own connection retries run in C++ for
minutes, deaf to SIGINT and SIGTERM, when nothing answers. So before `ray.init` joins, the
address is probed: a TCP connection (refused at once when nothing listens), then `ray.init` in
a child process that is killed after `connect_timeout` seconds (`--connect-timeout`, default
`CONNECT_TIMEOUT`; it also covers the child's start and `import ray`, 1-3 s). The child runs in
its own process group, killed whole when the probe ends early (a timeout, SIGINT, SIGTERM), and
an alarm ends it by itself after the timeout should this process die first (SIGKILL), so no
probe outlives its command. Only then does this process join; the runners start Ray
(`ray_session`, through `loop.open_pool`) before they write anything, so a campaign writes
nothing before the cluster has answered.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from typing import Any

from snod_mujoco.core.errors import InputError, install_hint
from snod_mujoco.core.limits import MAX_CONNECT_TIMEOUT

CONNECT_TIMEOUT = 30.0  # [s] default bound on reaching a Ray cluster (`--connect-timeout`)
# The child: SIGALRM's default action ends it even inside Ray's C++ retries (argv: address,
# whole seconds before the alarm).
_PROBE = (
    "import logging, signal, sys\n"
    "signal.alarm(int(sys.argv[2]))\n"
    "import ray\n"
    "ray.init(address=sys.argv[1], logging_level=logging.ERROR, log_to_driver=False)\n"
    "print('ok', flush=True)\n"
    "ray.shutdown()\n"
)


def check_timeout(value: object, file: str, field: str) -> float:
    """A connection timeout [s] as a float; InputError (naming `file`, `field`) unless it is a
    finite number > 0 and at most `limits.MAX_CONNECT_TIMEOUT`."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(file, field, f"expected a number of seconds, got {value!r}")
    if not (math.isfinite(value) and 0 < value <= MAX_CONNECT_TIMEOUT):
        raise InputError(
            file, field, f"{value:g} must be a number of seconds > 0 and <= {MAX_CONNECT_TIMEOUT:g}"
        )
    return float(value)


def _host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of a `HOST:PORT` or `ray://HOST:PORT` address; None for Ray's own words
    (`auto`, `local`), which name no socket."""
    if address in ("auto", "local"):
        return None
    rest = address.split("://", 1)[1] if "://" in address else address
    host, sep, port = rest.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError("", f"--address {address}", "is not HOST:PORT (or ray://HOST:PORT)")
    return host.strip("[]"), int(port)


def _end(child: subprocess.Popen) -> None:
    """Kill the probe's process group (the child and anything it started) and reap the child."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(child.pid, signal.SIGKILL)
    child.wait()


def probe(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Return once a Ray cluster answers at `address`, within `timeout` [s]; otherwise raise
    `InputError` (field `--address ADDR`): `no Ray cluster answered within N s`. SIGINT and
    SIGTERM (as `KeyboardInterrupt`) stop it at any point, the child process killed."""
    timeout = check_timeout(timeout, "", "connect_timeout")
    fail = InputError("", f"--address {address}", f"no Ray cluster answered within {timeout:g} s")
    start = time.monotonic()
    where = _host_port(address)
    if where is not None:
        try:
            socket.create_connection(where, timeout=timeout).close()
        except socket.gaierror as err:
            raise InputError(
                "", f"--address {address}", f"cannot resolve {where[0]!r}: {err.strerror or err}"
            ) from None
        except OSError:
            raise fail from None
    left = max(timeout - (time.monotonic() - start), 1.0)
    command = [sys.executable, "-c", _PROBE, address, str(math.ceil(left) + 1)]
    child = subprocess.Popen(
        command,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        start_new_session=True,
    )
    try:
        out, _ = child.communicate(timeout=left)
    except subprocess.TimeoutExpired:
        _end(child)
        raise fail from None
    except BaseException:  # SIGINT, SIGTERM (errors.Interrupted): no probe left behind
        _end(child)
        raise
    if child.returncode != 0 or not out.startswith("ok"):
        raise fail


def start_ray(
    workers: int, address: str | None, connect_timeout: float = CONNECT_TIMEOUT
) -> tuple[Any, bool]:
    """Ray, initialised on a local instance of `workers` CPUs or joined to the cluster at
    `address` (probed first: `probe`) unless it already is; returns (the ray module, whether
    this call started it, so the caller shuts it down). InputError (field `backend`) when Ray is
    not installed, (field `--address ADDR`) when no cluster answers within `connect_timeout`."""
    try:
        import ray
    except ImportError:
        raise InputError(
            "ray", "backend", f"install the 'ray' extra: {install_hint('ray')}"
        ) from None
    started = not ray.is_initialized()
    if started:
        quiet = {"logging_level": logging.ERROR, "log_to_driver": False}
        if address:
            probe(address, connect_timeout)
            ray.init(address=address, **quiet)
        else:  # Ray nices its workers to 15: on a shared machine they would starve
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                _system_config={"worker_niceness": 0},
                **quiet,
            )
    return ray, started


@contextlib.contextmanager
def ray_session(
    workers: int, address: str | None, connect_timeout: float = CONNECT_TIMEOUT
) -> Iterator[Any]:
    """`start_ray` for the block (the ray module), shut down after it if this call started it.
    The runners enter it before they write anything."""
    ray, started = start_ray(workers, address, connect_timeout)
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()
