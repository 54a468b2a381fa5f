"""Running a frequency map: the grid's batches on local processes or on Ray.

    fmap = frequency_map(MapSpec(n_u0=500, n_b=500), workers=2)    # -> FrequencyMap

A task is one batch, (spec, start, stop): plain data, rebuilt into grid points by the worker
(`grid.integrate_points`). Backends follow the campaign runner (`campaign/run.py`): a local
`ProcessPoolExecutor` (spawn; workers = 1 runs in this process) or Ray (a local instance with
`num_cpus = workers`, or the cluster at `address`; extra `ray`). A batch's result depends on
its points only, so both backends, any worker count and any batch size give the same map.
Progress (points done, rate, time left) goes to stderr through `campaign.progress.Progress`.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from snod_mujoco.campaign.cluster import CONNECT_TIMEOUT, check_timeout, ray_session
from snod_mujoco.campaign.progress import Progress
from snod_mujoco.core.errors import InputError
from snod_mujoco.maps.grid import MapSpec, integrate_points
from snod_mujoco.model.threshold import Onset, onset_threshold

__all__ = ["BACKENDS", "FrequencyMap", "frequency_map", "run_batch"]

BACKENDS = ("local", "ray")
START_METHOD = "spawn"  # as the campaign runner: no fork of a process that holds threads
MIN_BATCH = 256  # grid points: below this numpy's per-call cost dominates a step

Batch = tuple[int, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class FrequencyMap:
    """A finished map: the grid, the spikes of every point and the analytic threshold.

    u0 (n_u0,), b (n_b,); spikes, frequency [1/s], t_first, t_last [s]: (n_u0, n_b) (see
    `grid.PointResult`); onset: `Onset` over u0 (the analytic b*(u0) and its kind);
    wall_time: seconds the integration took [s] (nan when read back from a file).
    """

    spec: MapSpec
    u0: np.ndarray
    b: np.ndarray
    spikes: np.ndarray
    frequency: np.ndarray
    t_first: np.ndarray
    t_last: np.ndarray
    onset: Onset
    wall_time: float = float("nan")

    def numeric_onset(self) -> np.ndarray:
        """Per u0, the smallest grid b at which the agent spikes periodically (>= 2 spikes
        after the transient); nan where no grid b does. Shape (n_u0,)."""
        spiking = self.spikes >= 2
        first = np.argmax(spiking, axis=1)
        return np.where(spiking.any(axis=1), self.b[first], np.nan)


class _PointProgress(Progress):
    """`Progress` counting grid points instead of episodes."""

    def line(self) -> str:
        return super().line().replace("episodes", "points")


def run_batch(spec: MapSpec, start: int, stop: int) -> Batch:
    """Integrate grid points start..stop; returns (start, stop, spikes, frequency, t_first,
    t_last) as arrays of stop - start elements."""
    r = integrate_points(*spec.points(start, stop), spec)
    return (start, stop, r.spikes, r.frequency, r.t_first, r.t_last)


Sink = Callable[[Batch], None]


def _run_local(spec: MapSpec, batches: Sequence[tuple[int, int]], workers: int, sink: Sink) -> None:
    if workers == 1:
        for start, stop in batches:
            sink(run_batch(spec, start, stop))
        return
    context = multiprocessing.get_context(START_METHOD)
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(run_batch, spec, start, stop) for start, stop in batches]
        try:
            for future in as_completed(futures):
                sink(future.result())
        except BaseException:
            for future in futures:
                future.cancel()
            raise


def _run_ray(ray: Any, spec: MapSpec, batches: Sequence[tuple[int, int]], sink: Sink) -> None:
    """The batches as Ray tasks on the instance `cluster.ray_session` started or joined."""
    pending: list = []
    try:
        remote = ray.remote(max_retries=1)(run_batch)
        spec_ref = ray.put(spec)
        pending = [remote.remote(spec_ref, start, stop) for start, stop in batches]
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=1.0)
            for ref in done:
                sink(ray.get(ref))
    finally:
        # Only the tasks still running (an error or an interrupt): force-cancelling finished
        # ones crashes Ray's core worker now and then ("Tried to complete task that was not
        # pending"), which took the whole process down with exit status 1.
        with contextlib.suppress(Exception):
            for ref in pending:
                ray.cancel(ref, force=True)


def frequency_map(
    spec: MapSpec,
    *,
    workers: int = 1,
    backend: str = "local",
    address: str | None = None,
    progress: bool = True,
    connect_timeout: float = CONNECT_TIMEOUT,
) -> FrequencyMap:
    """Integrate every point of `spec`'s grid and return the map.

    Args:
        spec: the grid and the integration settings.
        workers: processes (local) or CPUs of the local Ray instance.
        backend: "local" (a process pool) or "ray".
        address: the Ray cluster to join (default: start a local instance).
        progress: show progress on stderr.
        connect_timeout: how long `address` may take to answer [s] (`cluster.probe`).

    Raises:
        InputError: a bad backend or worker count, or Ray missing (field `backend`); no Ray
            cluster answered at `address` (field `--address ADDR`).
    """
    if backend not in BACKENDS:
        raise InputError("frequency_map", "backend", f"{backend!r} is not one of local, ray")
    if not (isinstance(workers, int) and workers >= 1):
        raise InputError("frequency_map", "workers", f"{workers!r} must be an integer >= 1")
    check_timeout(connect_timeout, "frequency_map", "connect_timeout")
    n = spec.size
    spikes = np.zeros(n, dtype=np.int64)
    freq = np.zeros(n)
    t_first = np.full(n, np.nan)
    t_last = np.full(n, np.nan)
    bar = _PointProgress(n, enabled=progress, label="map")

    def sink(batch: Batch) -> None:
        start, stop, s, f, t0, t1 = batch
        spikes[start:stop], freq[start:stop] = s, f
        t_first[start:stop], t_last[start:stop] = t0, t1
        bar.update(stop - start)

    # Small grids: smaller batches, so that every worker gets some (results do not change).
    per_worker = max(MIN_BATCH, math.ceil(n / (4 * workers))) if workers > 1 else spec.chunk
    batches = spec.replace(chunk=min(spec.chunk, per_worker)).chunks()
    session = (ray_session(workers, address, connect_timeout) if backend == "ray"
               else contextlib.nullcontext())  # fmt: skip
    t = time.perf_counter()  # the wall time includes starting Ray, as it always did
    with session as ray:  # before the first point: a cluster that does not answer is an error
        bar.start()
        try:
            if backend == "ray":
                _run_ray(ray, spec, batches, sink)
            else:
                _run_local(spec, batches, workers, sink)
        finally:
            bar.close()
    wall = time.perf_counter() - t
    u0, b = spec.axes()
    shape = (spec.n_u0, spec.n_b)
    onset = onset_threshold(u0, spec.params, spec.a)
    return FrequencyMap(
        spec, u0, b, spikes.reshape(shape), freq.reshape(shape), t_first.reshape(shape),
        t_last.reshape(shape), onset, wall,
    )  # fmt: skip
