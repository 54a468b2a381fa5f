"""NOD and S-NOD dynamics (paper eqs. 1-3, 5, 6), batched integrators and spike detection.

Pure numpy: this module imports neither mujoco nor rerun, so the robot controller, the
analysis and the figures share one implementation of the model.

Model (multi-agent S-NOD, eq. 6; single agent is N = 1 with A = [[a]]; NOD is Kus = 0, us = 0):

    tau_z  dz_i/dt  = -d z_i + tanh((u_i - us_i + Ku z_i^2) (sum_k a_ik z_k + h_i) + b_i)
    tau_us dus_i/dt = -us_i + Kus z_i^4

`u` is the attention (the paper's basal u0, or u0 + u_att on a robot), `h` an extra additive
term inside the coupling sum (the robot's human-opinion proxy). Time is in seconds [s]; z and
us are dimensionless.

Integration: fixed-step classical RK4 when there is no noise, Euler-Maruyama with additive
noise on z (`z += f dt + (sigma / tau_z) sqrt(dt) xi`, noise never drawn inside RK stages).
Every input is held constant over a step (zero-order hold at the step's start time), which is
exact for piecewise-constant inputs that switch on the step grid.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "FIG4",
    "FIG5",
    "FIG6",
    "Fig4Params",
    "Fig5Params",
    "Fig6Params",
    "PiecewiseConstant",
    "SpikeDetector",
    "Spikes",
    "Trajectory",
    "detect_spikes",
    "fig4_input",
    "fig4_trajectories",
    "fig6_adjacency",
    "rk4_step",
    "rk4_step_small",
    "simulate",
    "snod_rhs",
    "spike_events",
]

ArrayLike = float | np.ndarray | Sequence[float]
Input = ArrayLike | Callable[[float], ArrayLike]


# --------------------------------------------------------------------------- right-hand side
def _coupling(A: np.ndarray, z: np.ndarray, h: ArrayLike) -> np.ndarray:
    """sum_k a_ik z_k + h_i for A of shape (N, N) or (..., N, N) and z of shape (..., N)."""
    # One agent: the sum has a single term, and a product gives the same bits, faster. Else an
    # elementwise product and a reduction over k: the same summation order for every batch
    # element, so batched and one-by-one runs stay bit-identical (matmul may not).
    s = A[..., 0] * z if A.shape[-1] == 1 else (A * z[..., np.newaxis, :]).sum(axis=-1)
    if np.isscalar(h) and h == 0.0:
        return s
    return s + h


def snod_rhs(
    z: np.ndarray,
    us: np.ndarray,
    *,
    A: ArrayLike,
    u: ArrayLike,
    Ku: ArrayLike,
    Kus: ArrayLike,
    d: ArrayLike = 1.0,
    tau_z: ArrayLike = 1.0,
    tau_us: ArrayLike = 10.0,
    b: ArrayLike = 0.0,
    h: ArrayLike = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Multi-agent S-NOD right-hand side (paper eq. 6), batched.

    z, us: (..., N) opinions and slow regulators; A: (N, N) or (..., N, N) adjacency (a_ii self
    term); u: attention (the paper's u0; scalar or (..., N), may vary over time -- the robot
    controller passes u0 + u_att here); b, h: scalar or (..., N): input and an extra additive
    term inside the coupling sum (the robot adds the human-opinion proxy there):

        tau_z dz/dt = -d z + tanh((u - us + Ku z^2) * (A @ z + h) + b)
        tau_us dus/dt = -us + Kus z^4

    NOD is the special case Kus = 0 with us = 0. tau_z, tau_us in [s].
    Returns (dz/dt, dus/dt) [1/s].
    """
    A = np.asarray(A, dtype=float)
    if A.ndim == 0:
        A = A.reshape(1, 1)
    z = np.asarray(z, dtype=float)
    us = np.asarray(us, dtype=float)
    return _rhs(z, us, A, u, Ku, Kus, d, tau_z, tau_us, b, h)


def _rhs(z, us, A, u, Ku, Kus, d, tau_z, tau_us, b, h):
    """`snod_rhs` on arrays already converted: the inner loop calls this directly."""
    zz = z * z
    gain = u - us + Ku * zz
    dz = (np.tanh(gain * _coupling(A, z, h) + b) - d * z) / tau_z
    dus = (Kus * (zz * zz) - us) / tau_us
    return dz, dus


def rk4_step(
    z: np.ndarray, us: np.ndarray, dt: float, **params: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of `snod_rhs` with every input held constant over the step.

    z, us: (..., N); dt: step [s]; params: the keyword arguments of `snod_rhs`.
    Returns the new (z, us).
    """
    A = np.asarray(params.pop("A"), dtype=float)
    if A.ndim == 0:
        A = A.reshape(1, 1)
    p = {"d": 1.0, "tau_z": 1.0, "tau_us": 10.0, "b": 0.0, "h": 0.0, **params}
    args = (A, p["u"], p["Ku"], p["Kus"], p["d"], p["tau_z"], p["tau_us"], p["b"], p["h"])
    return _rk4(np.asarray(z, dtype=float), np.asarray(us, dtype=float), dt, args)


def _rk4(z: np.ndarray, us: np.ndarray, dt: float, args: tuple) -> tuple[np.ndarray, np.ndarray]:
    """RK4 on converted arrays; args = (A, u, Ku, Kus, d, tau_z, tau_us, b, h)."""
    k1z, k1u = _rhs(z, us, *args)
    hdt = 0.5 * dt
    k2z, k2u = _rhs(z + hdt * k1z, us + hdt * k1u, *args)
    k3z, k3u = _rhs(z + hdt * k2z, us + hdt * k2u, *args)
    k4z, k4u = _rhs(z + dt * k3z, us + dt * k3u, *args)
    sixth = dt / 6.0
    z_new = z + sixth * (k1z + 2.0 * (k2z + k3z) + k4z)
    us_new = us + sixth * (k1u + 2.0 * (k2u + k3u) + k4u)
    return z_new, us_new


def rk4_step_small(
    z: Sequence[float],
    us: Sequence[float],
    dt: float,
    *,
    A: Sequence[Sequence[float]],
    u: Sequence[float],
    Ku: float,
    Kus: float,
    d: float = 1.0,
    tau_z: float = 1.0,
    tau_us: float = 10.0,
    b: Sequence[float],
    h: Sequence[float],
) -> tuple[list[float], list[float]]:
    """`rk4_step` for one small network (N agents, no batch) in plain Python floats.

    The robot controller integrates a handful of agents once per control period; for N of a
    few, numpy's per-call overhead is most of the cost, and this scalar loop is ~4x faster.
    Same equations and stage order as `rk4_step`; results agree to rounding (tested), not bit
    for bit (math.tanh and numpy's tanh may differ in the last bit).

    z, us, u, b, h: sequences of N floats; A: N rows of N floats; dt, tau_z, tau_us [s].
    """
    # Plain index loops over Python floats: the fastest form in CPython for a few agents.
    inv_tz, inv_tus, tanh = 1.0 / tau_z, 1.0 / tau_us, math.tanh
    n = len(z)
    agents = range(n)

    def rhs(zs: Sequence[float], ss: Sequence[float]) -> tuple[list[float], list[float]]:
        dz, ds = [0.0] * n, [0.0] * n
        for i in agents:
            row, zi = A[i], zs[i]
            coupling = h[i]
            for k in agents:
                coupling += row[k] * zs[k]
            zz = zi * zi
            dz[i] = (tanh((u[i] - ss[i] + Ku * zz) * coupling + b[i]) - d * zi) * inv_tz
            ds[i] = (Kus * (zz * zz) - ss[i]) * inv_tus
        return dz, ds

    half = 0.5 * dt
    k1z, k1s = rhs(z, us)
    k2z, k2s = rhs([z[i] + half * k1z[i] for i in agents], [us[i] + half * k1s[i] for i in agents])
    k3z, k3s = rhs([z[i] + half * k2z[i] for i in agents], [us[i] + half * k2s[i] for i in agents])
    k4z, k4s = rhs([z[i] + dt * k3z[i] for i in agents], [us[i] + dt * k3s[i] for i in agents])
    sixth = dt / 6.0
    z_new = [z[i] + sixth * (k1z[i] + 2.0 * (k2z[i] + k3z[i]) + k4z[i]) for i in agents]
    s_new = [us[i] + sixth * (k1s[i] + 2.0 * (k2s[i] + k3s[i]) + k4s[i]) for i in agents]
    return z_new, s_new


# --------------------------------------------------------------------------- inputs over time
@dataclass(frozen=True)
class PiecewiseConstant:
    """An input given as an array over time: `values[k]` holds on [times[k], times[k+1]).

    times: (K,) increasing switch times [s]; values: (K, ...) values, each broadcastable to the
    state shape (B, N). Before times[0] the first value holds. Calling it gives the value at t.
    """

    times: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=float)
        values = np.asarray(self.values, dtype=float)
        if times.ndim != 1 or len(times) == 0 or len(values) != len(times):
            raise ValueError("PiecewiseConstant: need times (K,) and values (K, ...), K >= 1")
        if np.any(np.diff(times) <= 0):
            raise ValueError("PiecewiseConstant: times must increase strictly")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    def __call__(self, t: float) -> np.ndarray:
        k = max(int(np.searchsorted(self.times, t, side="right")) - 1, 0)
        return self.values[k]


# --------------------------------------------------------------------------- spike detection
@dataclass(frozen=True)
class Spikes:
    """Decision spikes of one agent: up/down counts and each onset time [s] and direction."""

    up: int
    down: int
    times: tuple[float, ...]
    directions: tuple[int, ...]

    @property
    def total(self) -> int:
        """up + down."""
        return self.up + self.down


class SpikeDetector:
    """Streaming hysteresis spike detector for N agents (or any array shape).

    __init__(n, z_on=0.5, z_off=0.25); update(t, z) -> np.ndarray[int8] of the shape of z:
    +1 at an up-spike onset (z > z_on), -1 at a down-spike onset (z < -z_on), 0 otherwise.
    An excursion counts once and re-arms only after |z| < z_off. Detectors start armed.
    """

    def __init__(self, n: int | tuple[int, ...], z_on: float = 0.5, z_off: float = 0.25) -> None:
        if not 0.0 <= z_off < z_on:
            raise ValueError(f"need 0 <= z_off < z_on, got z_on={z_on}, z_off={z_off}")
        self.z_on = float(z_on)
        self.z_off = float(z_off)
        self._armed = np.ones(n, dtype=bool)
        self.last_time: float | None = None

    def update(self, t: float, z: ArrayLike) -> np.ndarray:
        """Feed the opinions z at time t [s]; returns the onset events (int8, shape of z)."""
        z = np.asarray(z, dtype=float)
        if z.shape != self._armed.shape:
            raise ValueError(f"SpikeDetector: z has shape {z.shape}, expected {self._armed.shape}")
        up = self._armed & (z > self.z_on)
        down = self._armed & (z < -self.z_on)
        fired = up | down
        # Disarm on an onset; re-arm once back inside the inner band |z| < z_off.
        self._armed = (self._armed & ~fired) | (np.abs(z) < self.z_off)
        self.last_time = float(t)
        return up.astype(np.int8) - down.astype(np.int8)


def spike_events(z: ArrayLike, z_on: float = 0.5, z_off: float = 0.25) -> np.ndarray:
    """Onset events (+1/-1/0, int8) of a series z (T, ...) with time along axis 0.

    Runs `SpikeDetector` over time, vectorised over the trailing axes.
    """
    z = np.asarray(z, dtype=float)
    det = SpikeDetector(z.shape[1:], z_on, z_off)
    out = np.zeros(z.shape, dtype=np.int8)
    for k in range(z.shape[0]):
        out[k] = det.update(float(k), z[k])
    return out


def detect_spikes(t: ArrayLike, z: ArrayLike, z_on: float = 0.5, z_off: float = 0.25) -> Spikes:
    """Decision spikes of one time series z (T,) sampled at times t (T,) [s].

    Uses the same state machine as `SpikeDetector`. Samples are classified as above +z_on,
    below -z_on, inside |z| < z_off, or in the hysteresis band; only the first sample of each
    run of equal class can change the detector's state (later ones repeat it, band samples
    change nothing), so only those are fed to the detector -- same events, far fewer steps.
    """
    t = np.asarray(t, dtype=float)
    z = np.asarray(z, dtype=float)
    if z.ndim != 1 or t.shape != z.shape:
        raise ValueError(
            f"detect_spikes: need t and z of equal shape (T,), got {t.shape}, {z.shape}"
        )
    cls = np.where(z > z_on, 1, np.where(z < -z_on, -1, np.where(np.abs(z) < z_off, 2, 0)))
    keep = np.flatnonzero(np.concatenate(([True], cls[1:] != cls[:-1])) & (cls != 0))
    det = SpikeDetector(1, z_on, z_off)
    times: list[float] = []
    dirs: list[int] = []
    for k in keep:
        e = int(det.update(t[k], z[k : k + 1])[0])
        if e:
            times.append(float(t[k]))
            dirs.append(e)
    return Spikes(dirs.count(1), dirs.count(-1), tuple(times), tuple(dirs))


# --------------------------------------------------------------------------- simulation
@dataclass(frozen=True)
class Trajectory:
    """A batched simulation result: t (T,) [s], z and us (B, T, N)."""

    t: np.ndarray
    z: np.ndarray
    us: np.ndarray

    def spikes(self, z_on: float = 0.5, z_off: float = 0.25) -> list[list[Spikes]]:
        """Spikes of every batch element and agent: result[b][i]."""
        return [
            [detect_spikes(self.t, self.z[b, :, i], z_on, z_off) for i in range(self.z.shape[2])]
            for b in range(self.z.shape[0])
        ]

    def spike_counts(self, z_on: float = 0.5, z_off: float = 0.25) -> np.ndarray:
        """(B, N, 2) int array of (up, down) counts."""
        return np.array([[(s.up, s.down) for s in row] for row in self.spikes(z_on, z_off)])


def _seeds(seed: object, batch: int) -> list[object]:
    """One seed per batch element, so element i's noise does not depend on the batch size."""
    if seed is None:
        # Deterministic by construction: no entropy from the OS behind the caller's back.
        raise ValueError("simulate: noise needs a seed (an int, or one per batch element)")
    if isinstance(seed, int | np.integer | np.random.SeedSequence):
        if batch == 1:
            return [seed]
        ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
        return list(ss.spawn(batch))
    seeds = list(seed)  # type: ignore[call-overload]
    if len(seeds) != batch:
        raise ValueError(f"simulate: got {len(seeds)} seeds for a batch of {batch}")
    return seeds


_NOISE_CHUNK = 2048  # steps of noise drawn per generator call (does not change the stream)


def simulate(
    t_end: float,
    dt: float,
    *,
    z0: ArrayLike,
    us0: ArrayLike = 0.0,
    A: ArrayLike = 1.0,
    u: Input,
    Ku: ArrayLike,
    Kus: ArrayLike,
    d: ArrayLike = 1.0,
    tau_z: ArrayLike = 1.0,
    tau_us: ArrayLike = 10.0,
    b: Input = 0.0,
    h: Input = 0.0,
    sigma: ArrayLike = 0.0,
    seed: int | np.random.SeedSequence | Sequence[object] | None = None,
    record_every: int = 1,
) -> Trajectory:
    """Integrate S-NOD (eq. 6) from t = 0 to t_end [s] with fixed step dt [s], batched.

    Shapes: A is (N, N) or (B, N, N) (a scalar means one agent with a = A). Every other
    array argument broadcasts against the state (B, N) by numpy rules, so a parameter grid
    is given as arrays of shape (B, 1) (or (B, N)). u, b and h may also be callables of t
    [s] or `PiecewiseConstant`; they are evaluated at each step's start and held over it.
    sigma: additive noise intensity on z (Euler-Maruyama when any sigma > 0, RK4 otherwise);
    seed: an int (spawned into one child per batch element when B > 1), or one seed per
    batch element (element i then matches a one-element run with seeds[i] bit for bit).
    Records every `record_every` steps, starting with the initial state.
    Returns a `Trajectory` with t (T,), z and us (B, T, N).
    """
    n_steps = round(t_end / dt)
    if dt <= 0 or n_steps < 1 or abs(n_steps * dt - t_end) > 1e-9 * max(1.0, t_end):
        raise ValueError(f"simulate: t_end={t_end} must be a positive multiple of dt={dt}")
    if record_every < 1:
        raise ValueError("simulate: record_every must be >= 1")
    A = np.asarray(A, dtype=float)
    if A.ndim == 0:
        A = A.reshape(1, 1)
    n = A.shape[-1]
    if A.ndim < 2 or A.shape[-2] != n:
        raise ValueError(f"simulate: A must be (N, N) or (B, N, N), got {A.shape}")
    consts = {"Ku": Ku, "Kus": Kus, "d": d, "tau_z": tau_z, "tau_us": tau_us, "sigma": sigma}
    timed = {"u": u, "b": b, "h": h}
    shapes = [np.shape(z0), np.shape(us0), A.shape[:-1]]
    shapes += [np.shape(v) for v in consts.values()]
    shapes += [np.shape(v(0.0)) if callable(v) else np.shape(v) for v in timed.values()]
    full = np.broadcast_shapes((n,), *shapes)
    if len(full) > 2 or full[-1] != n:
        raise ValueError(f"simulate: arguments broadcast to {full}, expected (B, {n})")
    shape = (full[0] if len(full) == 2 else 1, n)
    batch = shape[0]
    z = np.broadcast_to(np.asarray(z0, dtype=float), shape).copy()
    us = np.broadcast_to(np.asarray(us0, dtype=float), shape).copy()
    P = {k: np.asarray(v, dtype=float) for k, v in consts.items()}
    sig = P.pop("sigma")
    noisy = bool(np.any(sig != 0.0))
    # Zero inputs stay Python scalars: `_coupling` then skips the addition of h.
    varying = [k for k, v in timed.items() if callable(v)]
    fixed = {
        k: (v if np.isscalar(v) or callable(v) else np.asarray(v, float)) for k, v in timed.items()
    }

    n_rec = n_steps // record_every + 1
    z_rec = np.empty((n_rec, *shape))
    us_rec = np.empty((n_rec, *shape))
    z_rec[0], us_rec[0] = z, us
    if noisy:
        gens = [np.random.default_rng(s) for s in _seeds(seed, batch)]
        noise_scale = np.broadcast_to(sig / P["tau_z"] * math.sqrt(dt), shape)
        block = np.empty((0, *shape))
    for k in range(n_steps):
        t = k * dt  # multiply, not accumulate: no round-off drift over long runs
        if varying or k == 0:
            for key in varying:
                fixed[key] = np.asarray(timed[key](t), dtype=float)  # type: ignore[operator]
            args = (A, fixed["u"], P["Ku"], P["Kus"], P["d"], P["tau_z"], P["tau_us"])
            args = (*args, fixed["b"], fixed["h"])
        if noisy:
            j = k % _NOISE_CHUNK
            if j == 0:
                m = min(_NOISE_CHUNK, n_steps - k)
                block = np.stack([g.standard_normal((m, n)) for g in gens], axis=1)
            fz, fus = _rhs(z, us, *args)
            z = z + fz * dt + noise_scale * block[j]
            us = us + fus * dt
        else:
            z, us = _rk4(z, us, dt, args)
        if (k + 1) % record_every == 0:
            i = (k + 1) // record_every
            z_rec[i], us_rec[i] = z, us
    t_rec = np.arange(n_rec) * (dt * record_every)
    return Trajectory(t_rec, z_rec.transpose(1, 0, 2).copy(), us_rec.transpose(1, 0, 2).copy())


# --------------------------------------------------------------------------- the paper's sets
@dataclass(frozen=True)
class Fig5Params:
    """Fig. 5 phase planes (paper caption): single agent, d = 1, a = 2 (u0* = 0.5), Ku = 2,
    Kus = 6, tau_us / tau_z = 10, initial (us, z) = (0.01, 0.01). Panels (u0, b) below.
    sigma is our choice (the paper says only "additive Gaussian white noise"): small enough
    that u0 = 0.1 never reaches z_on, large enough to kick the u0 = 0.5 saddle-node."""

    d: float = 1.0
    a: float = 2.0
    Ku: float = 2.0
    Kus: float = 6.0
    tau_z: float = 1.0
    tau_us: float = 10.0
    z0: float = 0.01
    us0: float = 0.01
    sigma: float = 0.02
    panels: tuple[tuple[float, float], ...] = ((0.1, 0.0), (0.5, 0.0), (0.7, 0.0), (0.7, 0.1))


@dataclass(frozen=True)
class Fig4Params:
    """Fig. 4: NOD with large Ku1 and small Ku2 (Ku1 > Ku2 > d^3/(3a)) against S-NOD under
    b = +b_amp for t < t_switch, -b_amp after; initial (z, u0) = (0.01, 0.9) as in the paper.

    The paper gives no other numbers; ours: d = a = 1 (u0* = 1, so u0 = 0.9 sits below the
    pitchfork), Ku1 = 3 (folds at u0_dag ~ -0.81: at u0 = 0.9 both z != 0 branches exist for
    b = +-b_amp, so NOD stays on the one it reached first), Ku2 = 0.6 (u0_dag ~ 0.94 > 0.9:
    for b = +-b_amp only the branch that b favours exists, so NOD tracks, slowly, passing near
    a fold). S-NOD uses Ku1 with the Kus, tau_us below. Checked by tests/test_dynamics.py.
    """

    d: float = 1.0
    a: float = 1.0
    u0: float = 0.9
    Ku_large: float = 3.0
    Ku_small: float = 0.6
    Kus: float = 16.0
    tau_z: float = 1.0
    tau_us: float = 10.0
    z0: float = 0.01
    b_amp: float = 0.05
    t_switch: float = 100.0
    t_end: float = 200.0


@dataclass(frozen=True)
class Fig6Params:
    """Fig. 6 network (paper caption): three agents, a_ii = 1, d = 1, Ku = 2.3, Kus = 16,
    u0 = 0.9, tau_us / tau_z = 20, |a_ik| = 0.1, b_1 = b1 on [t_on, t_off] = [10, 40] only.

    As in the caption, every off-diagonal a_ik (i != k) is +-0.1 ("all"); the text also calls
    the networks loop-free, so `fig6_adjacency(sign, "star")` gives the variant in which agents
    2 and 3 listen only to agent 1. Both show the claimed (anti-)synchronised spikes.
    b1 is our choice (the paper gives only b_1 > 0)."""

    d: float = 1.0
    a_self: float = 1.0
    a_other: float = 0.1
    Ku: float = 2.3
    Kus: float = 16.0
    u0: float = 0.9
    tau_z: float = 1.0
    tau_us: float = 20.0
    b1: float = 0.2
    t_on: float = 10.0
    t_off: float = 40.0
    t_end: float = 60.0
    z0: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))


FIG4 = Fig4Params()
FIG5 = Fig5Params()
FIG6 = Fig6Params()


def fig4_input(p: Fig4Params = FIG4) -> PiecewiseConstant:
    """Fig. 4's input: b = +b_amp until t_switch [s], -b_amp after."""
    return PiecewiseConstant([0.0, p.t_switch], [p.b_amp, -p.b_amp])


def fig4_trajectories(p: Fig4Params = FIG4, record_every: int = 1) -> Trajectory:
    """The Fig. 4 experiment: batch of three single agents under the switching input, in the
    order (NOD with Ku_large, NOD with Ku_small, S-NOD with Ku_large); dt = 0.01 [s]."""
    b = fig4_input(p)
    Ku = np.array([[p.Ku_large], [p.Ku_small], [p.Ku_large]])
    Kus = np.array([[0.0], [0.0], [p.Kus]])
    return simulate(
        p.t_end, 0.01, z0=p.z0, A=p.a, u=p.u0, Ku=Ku, Kus=Kus, d=p.d, tau_z=p.tau_z,
        tau_us=p.tau_us, b=b, record_every=record_every,
    )  # fmt: skip


def fig6_adjacency(sign: float, topology: str = "all", p: Fig6Params = FIG6) -> np.ndarray:
    """Fig. 6 adjacency: a_ii = a_self and a_ik = sign * a_other for i != k ("all"), or only
    a_21 = a_31 = sign * a_other ("star": agents 2 and 3 listen to agent 1)."""
    w = math.copysign(p.a_other, sign)
    if topology == "all":
        return np.eye(3) * p.a_self + w * (1.0 - np.eye(3))
    if topology == "star":
        A = np.eye(3) * p.a_self
        A[1, 0] = A[2, 0] = w
        return A
    raise ValueError(f"fig6_adjacency: topology must be 'all' or 'star', got {topology!r}")
