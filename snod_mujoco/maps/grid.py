"""The frequency-map kernel: many single-agent S-NOD trajectories as one batched RK4 loop.

A `MapSpec` is plain data (a grid of (u0, b), the model constants, the integration settings),
so that a worker process or a Ray task rebuilds its share from it and an index range. Point i
of the grid is (u0[i // n_b], b[i % n_b]): u0-major, the order of every output.

`integrate_points` steps a state of shape (B,) -- one element per grid point -- with
`model.integrate.rk4_step` (the project's one RK4 step; one numpy step for all B points) and
counts spikes on the fly, so nothing of the trajectory is stored: a spike is an upward
crossing of `z_on` by z, counted once and re-armed when z falls below `z_off` (the
`model.spikes` rule), only after `t_transient`. Its time is interpolated linearly within
the step. The frequency [1/s] is (n - 1) / (t_last - t_first) over the n >= 2 spikes after
the transient (the inverse mean period), 0 when there are fewer.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from snod_mujoco.model.integrate import rk4_step
from snod_mujoco.model.params import SnodParams

__all__ = ["CDC2025", "MapSpec", "PointResult", "integrate_points"]

# The CDC-2025 two-parameter map (Belaustegui, Franci, Leonard; public notebook): eps = 1/20,
# d = a = 1, Ku (their k) = 3, Kus (their k_s) = 22; tau_z = 1 s so tau_us = 20 s.
CDC2025 = SnodParams(Ku=3.0, Kus=22.0, d=1.0, tau_z=1.0, tau_us=20.0)


@dataclass(frozen=True)
class MapSpec:
    """A (u0, b) grid and how to integrate it; every field plain data.

    u0_range, b_range: closed ranges of the basal attention and the input (dimensionless);
    n_u0, n_b: grid points along each (np.linspace). params: the model constants (floats),
    a: self-reinforcement. t_end: integration time [s]; dt: RK4 step [s] (t_end a whole
    multiple); t_transient: spikes before it are not counted [s] (None: t_end / 3).
    z0, us0: initial state of every point. z_on, z_off: spike threshold and re-arm level.
    chunk: grid points per batch (memory: about 20 arrays of `chunk` floats; 8192, about
    1.3 MB, was the fastest of 1024..32768 on a 2-core machine).
    """

    u0_range: tuple[float, float] = (0.7, 1.1)
    b_range: tuple[float, float] = (0.0, 0.1)
    n_u0: int = 500
    n_b: int = 500
    params: SnodParams = CDC2025
    a: float = 1.0
    t_end: float = 600.0
    dt: float = 0.1
    t_transient: float | None = None
    z0: float = 0.01
    us0: float = 0.0
    z_on: float = 0.5
    z_off: float = 0.25
    chunk: int = 8192

    def __post_init__(self) -> None:
        for name in ("n_u0", "n_b", "chunk"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"MapSpec: {name} must be an integer >= 1, got {value!r}")
        n_steps = round(self.t_end / self.dt)
        if self.dt <= 0 or n_steps < 1 or abs(n_steps * self.dt - self.t_end) > 1e-9 * self.t_end:
            raise ValueError(f"MapSpec: t_end={self.t_end} must be a positive multiple of dt")
        if not 0.0 <= self.transient < self.t_end:
            raise ValueError(f"MapSpec: t_transient={self.t_transient} must be in [0, t_end)")
        if not 0.0 <= self.z_off < self.z_on:
            raise ValueError("MapSpec: need 0 <= z_off < z_on")
        if self.params.shape != ():
            raise ValueError("MapSpec: params must be floats (the grid is u0 and b)")

    @property
    def transient(self) -> float:
        """The transient [s] (t_transient, or t_end / 3)."""
        return self.t_end / 3.0 if self.t_transient is None else float(self.t_transient)

    @property
    def size(self) -> int:
        """Number of grid points, n_u0 * n_b."""
        return self.n_u0 * self.n_b

    @property
    def n_steps(self) -> int:
        """RK4 steps per trajectory."""
        return round(self.t_end / self.dt)

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid's u0 values (n_u0,) and b values (n_b,)."""
        return np.linspace(*self.u0_range, self.n_u0), np.linspace(*self.b_range, self.n_b)

    def points(self, start: int = 0, stop: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """u0 and b of grid points start..stop (u0-major order), each (stop - start,)."""
        stop = self.size if stop is None else stop
        i = np.arange(start, stop)
        u0, b = self.axes()
        return u0[i // self.n_b], b[i % self.n_b]

    def chunks(self) -> list[tuple[int, int]]:
        """The index ranges [start, stop) of the batches."""
        return [(s, min(s + self.chunk, self.size)) for s in range(0, self.size, self.chunk)]

    def replace(self, **changes: object) -> MapSpec:
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class PointResult:
    """Spikes of B trajectories after the transient.

    spikes: (B,) int64 counts; frequency: (B,) [1/s] ((n - 1) / (t_last - t_first), 0 when
    n < 2); t_first, t_last: (B,) first and last spike times [s] (nan without spikes).
    """

    spikes: np.ndarray
    frequency: np.ndarray
    t_first: np.ndarray
    t_last: np.ndarray


def integrate_points(u0: np.ndarray, b: np.ndarray, spec: MapSpec) -> PointResult:
    """Integrate the points (u0[i], b[i]) from (spec.z0, spec.us0) over [0, t_end] [s] with
    `rk4_step` at spec.dt, all at once (state (B,)), counting their spikes after the transient.
    """
    u0 = np.asarray(u0, dtype=float)
    b = np.asarray(b, dtype=float)
    if u0.ndim != 1 or u0.shape != b.shape:
        raise ValueError(
            f"integrate_points: need u0, b of one shape (B,), got {u0.shape}, {b.shape}"
        )
    n = u0.shape[0]
    z = np.full(n, float(spec.z0))
    us = np.full(n, float(spec.us0))
    p, dt, a, z_on, z_off = spec.params, float(spec.dt), float(spec.a), spec.z_on, spec.z_off
    armed = z < z_off
    counts = np.zeros(n, dtype=np.int64)
    t_first = np.full(n, np.nan)
    t_last = np.full(n, np.nan)
    k_counting = math.ceil(spec.transient / dt - 1e-9)  # first counted step ends after it
    for k in range(spec.n_steps):
        z_prev = z
        z, us = rk4_step(z, us, dt, p, A=a, u=u0, b=b)
        fired = armed & (z > z_on)
        armed = (armed & ~fired) | (z < z_off)
        if k + 1 <= k_counting:
            continue
        idx = np.flatnonzero(fired)
        if idx.size:
            zp, zn = z_prev[idx], z[idx]
            tc = (k + (z_on - zp) / (zn - zp)) * dt  # linear within the step
            first = counts[idx] == 0
            t_first[idx[first]] = tc[first]
            t_last[idx] = tc
            counts[idx] += 1
    span = t_last - t_first
    with np.errstate(invalid="ignore", divide="ignore"):
        freq = np.where(counts >= 2, (counts - 1) / span, 0.0)
    return PointResult(counts, freq, t_first, t_last)
