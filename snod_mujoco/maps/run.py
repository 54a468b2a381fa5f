"""Running a frequency map: the grid's batches on local processes or on Ray.

    fmap = frequency_map(MapSpec(n_u0=500, n_b=500), workers=2)    # -> FrequencyMap

A task is one batch, (spec, start, stop): plain data, rebuilt into grid points by the worker
(`grid.integrate_points`). The batches run in `parallel.loop`, as a campaign's tasks do: a local
`ProcessPoolExecutor` (spawn; workers = 1 runs in this process) or Ray (a local instance with
`num_cpus = workers`, or the cluster at `address`; extra `ray`). A map fails fast (`RETRY`): a
batch that raises ends it; only a batch whose worker died runs again. A batch's result depends
on its points only, so both backends, any worker count and any batch size give the same map.
Progress (points done, rate, time left) goes to stderr through `parallel.progress.Progress`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from snod_mujoco.maps.grid import MapSpec, integrate_points
from snod_mujoco.model.threshold import Onset, onset_threshold
from snod_mujoco.parallel.cluster import CONNECT_TIMEOUT
from snod_mujoco.parallel.loop import BACKENDS, Retry, check_pool, open_pool
from snod_mujoco.parallel.progress import Progress

__all__ = ["BACKENDS", "FrequencyMap", "frequency_map", "run_batch"]

MIN_BATCH = 256  # grid points: below this numpy's per-call cost dominates a step
# A batch that raises ends the map (it would raise again: the same points, the same numbers);
# one whose worker died runs once more, on a new pool or by Ray's `max_retries`.
RETRY = Retry(attempts=2)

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


def run_batch(spec: MapSpec, start: int, stop: int) -> Batch:
    """Integrate grid points start..stop; returns (start, stop, spikes, frequency, t_first,
    t_last) as arrays of stop - start elements."""
    r = integrate_points(*spec.points(start, stop), spec)
    return (start, stop, r.spikes, r.frequency, r.t_first, r.t_last)


def _batch(task: tuple[MapSpec, int, int]) -> Batch:
    """`run_batch` of one task, (spec, start, stop): what the pool's workers run."""
    return run_batch(*task)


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
    check_pool("frequency_map", backend, workers, connect_timeout)
    n = spec.size
    spikes = np.zeros(n, dtype=np.int64)
    freq = np.zeros(n)
    t_first = np.full(n, np.nan)
    t_last = np.full(n, np.nan)
    bar = Progress(n, enabled=progress, label="map", unit="points")

    def sink(task: tuple[MapSpec, int, int], batch: Batch) -> None:
        start, stop, s, f, t0, t1 = batch
        spikes[start:stop], freq[start:stop] = s, f
        t_first[start:stop], t_last[start:stop] = t0, t1
        bar.update(stop - start)

    # Small grids: smaller batches, so that every worker gets some (results do not change).
    per_worker = max(MIN_BATCH, math.ceil(n / (4 * workers))) if workers > 1 else spec.chunk
    batches = spec.replace(chunk=min(spec.chunk, per_worker)).chunks()
    tasks = [(spec, start, stop) for start, stop in batches]
    t = time.perf_counter()  # the wall time includes starting Ray, as it always did
    # Before the first point: a cluster that does not answer is an error.
    with open_pool(backend, workers, address, connect_timeout) as pool:
        bar.start()
        try:
            pool.run(_batch, tasks, sink, RETRY)
        finally:
            bar.close()
    wall = time.perf_counter() - t
    u0, b = spec.axes()
    shape = (spec.n_u0, spec.n_b)
    onset = onset_threshold(u0, spec.params, spec.a)
    return FrequencyMap(
        spec,
        u0,
        b,
        spikes.reshape(shape),
        freq.reshape(shape),
        t_first.reshape(shape),
        t_last.reshape(shape),
        onset,
        wall,
    )
