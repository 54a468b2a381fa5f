"""Starting Ray, the campaign and map runners' distributed backend (the `ray` extra).

Joining a cluster (`--address`) is bounded in time: Ray's own connection retries run in C++ for
minutes, deaf to SIGINT and SIGTERM, when nothing answers. So before `ray.init` joins, the
address is probed: a TCP connection (refused at once when nothing listens), then `ray.init` in
a child process that is killed after `connect_timeout` seconds. Only then does this process
join, so a campaign writes nothing before the cluster has answered.
"""

from __future__ import annotations

import logging
import socket
import subprocess
import sys
import time
from typing import Any

from snod_mujoco.errors import InputError, install_hint

CONNECT_TIMEOUT = 30.0  # [s] default bound on reaching a Ray cluster (`--connect-timeout`)
_PROBE = (
    "import logging, sys, ray\n"
    "ray.init(address=sys.argv[1], logging_level=logging.ERROR, log_to_driver=False)\n"
    "print('ok', flush=True)\n"
    "ray.shutdown()\n"
)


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


def probe(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Return once a Ray cluster answers at `address`, within `timeout` [s]; otherwise raise
    `InputError` (field `--address ADDR`): `no Ray cluster answered within N s`."""
    fail = InputError("", f"--address {address}", f"no Ray cluster answered within {timeout:g} s")
    start = time.monotonic()
    where = _host_port(address)
    if where is not None:
        try:
            socket.create_connection(where, timeout=timeout).close()
        except OSError:
            raise fail from None
    left = max(timeout - (time.monotonic() - start), 1.0)
    try:
        res = subprocess.run([sys.executable, "-c", _PROBE, address], capture_output=True,
                             text=True, timeout=left)  # fmt: skip
    except subprocess.TimeoutExpired:  # run() has killed the child
        raise fail from None
    if res.returncode != 0 or not res.stdout.startswith("ok"):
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
            ray.init(num_cpus=workers, include_dashboard=False,
                     _system_config={"worker_niceness": 0}, **quiet)  # fmt: skip
    return ray, started
