"""Starting Ray, the campaign and map runners' distributed backend (the `ray` extra)."""

from __future__ import annotations

import logging
from typing import Any

from snod_mujoco.errors import InputError, install_hint


def start_ray(workers: int, address: str | None) -> tuple[Any, bool]:
    """Ray, initialised on a local instance of `workers` CPUs or joined to the cluster at
    `address` unless it already is; returns (the ray module, whether this call started it, so
    the caller shuts it down). InputError (field `backend`) when Ray is not installed."""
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
            ray.init(address=address, **quiet)
        else:  # Ray nices its workers to 15: on a shared machine they would starve
            ray.init(num_cpus=workers, include_dashboard=False,
                     _system_config={"worker_niceness": 0}, **quiet)  # fmt: skip
    return ray, started
