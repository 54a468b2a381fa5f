"""Batched RK4 (`snod_mujoco.model.simulate`) against a loop of scipy `solve_ivp`.

256 noiseless single-agent S-NOD trajectories, Fig. 4 parameters (d = 1, a = 2, Ku = 2,
Kus = 6, tau_us / tau_z = 10, initial (us, z) = (0.01, 0.01)) over a 16 x 16 grid of u0 and b,
t in [0, 600] s. The baseline is the call fixed by docs/design.md (the paper's authors'
figure code): one `solve_ivp(f, [0, 600], x0, t_eval=np.linspace(0, 600, 600 * 200))` per
trajectory, default RK45 tolerances, a plain Python right-hand side. Both run in this process,
side by side; spikes are counted with the same detector on each output.

    python benchmarks/bench_integration.py [--dt 0.25] [--repeats 3] [--referee-all]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from snod_mujoco.model import FIG4, detect_spikes, simulate

T_END = 600.0
P = FIG4


def grid(n_u0: int = 16, n_b: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """u0 and b of the 256 trajectories, each (B,). The u0 range straddles u0* = 0.5.

    b = 0 is left out on purpose: without noise and input a trajectory returns to within
    1e-11..1e-13 of the symmetric neutral state, so when it escapes again is set by rounding
    and truncation error, not by the model (solve_ivp at rtol 1e-3 and 1e-9 disagree there).
    """
    u0, b = np.meshgrid(np.linspace(0.1, 0.9, n_u0), np.linspace(0.01, 0.16, n_b), indexing="ij")
    return u0.ravel(), b.ravel()


def baseline(u0: float, b: float, **tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The authors' way: plain Python rhs, solve_ivp with defaults, dense t_eval.

    tol (rtol, atol) is only for the converged reference used to referee count mismatches.
    """

    def f(t, x):
        z, us = x
        dz = (-P.d * z + math.tanh((u0 - us + P.Ku * z**2) * (P.a * z) + b)) / P.tau_z
        dus = (P.Kus * z**4 - us) / P.tau_us
        return [dz, dus]

    sol = solve_ivp(f, [0, T_END], [P.z0, P.us0], t_eval=np.linspace(0, T_END, 600 * 200), **tol)
    return sol.t, sol.y[0]


def batched(u0: np.ndarray, b: np.ndarray, dt: float):
    return simulate(T_END, dt, P.snod, z0=P.z0, us0=P.us0, A=P.a, u=u0[:, None], b=b[:, None])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=0.25, help="batched RK4 step [s]")
    ap.add_argument("--repeats", type=int, default=3, help="batched timing repeats (best of)")
    ap.add_argument(
        "--referee-all",
        action="store_true",
        help="also count spikes of all 256 with a converged solve_ivp (rtol 1e-10; minutes)",
    )
    args = ap.parse_args()
    u0, b = grid()

    t0 = time.perf_counter()
    base = [baseline(float(x), float(y)) for x, y in zip(u0, b, strict=True)]
    t_base = time.perf_counter() - t0

    t_batch = math.inf
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        traj = batched(u0, b, args.dt)
        t_batch = min(t_batch, time.perf_counter() - t0)

    n_base = np.array([detect_spikes(t, z).total for t, z in base])
    n_batch = np.array([detect_spikes(traj.t, traj.z[i, :, 0]).total for i in range(len(u0))])
    mismatch = np.flatnonzero(n_base != n_batch)
    print(f"trajectories: {len(u0)}, t in [0, {T_END:g}] s, batched RK4 dt = {args.dt:g} s")
    print(f"solve_ivp loop : {t_base:8.3f} s  ({1e3 * t_base / len(u0):.1f} ms/trajectory)")
    print(f"batched RK4    : {t_batch:8.3f} s  (best of {args.repeats})")
    print(f"speed-up       : {t_base / t_batch:8.1f} x")
    print(f"spikes total   : solve_ivp {n_base.sum()}, batched {n_batch.sum()}")
    print(f"trajectories with unequal counts: {len(mismatch)}")
    if args.referee_all:
        ref = np.array(
            [
                detect_spikes(*baseline(float(x), float(y), rtol=1e-10, atol=1e-13)).total
                for x, y in zip(u0, b, strict=True)
            ]
        )
        print(f"converged solve_ivp: total {ref.sum()}; trajectories unequal to it:")
        print(f"  solve_ivp (default tolerances) {np.sum(ref != n_base)}, batched RK4 "
              f"{np.sum(ref != n_batch)}")  # fmt: skip
    for i in mismatch:
        # Referee with a converged solve_ivp (outside the timing): which one is right?
        ref = detect_spikes(*baseline(float(u0[i]), float(b[i]), rtol=1e-10, atol=1e-13)).total
        print(
            f"  u0={u0[i]:.3f} b={b[i]:.3f}: solve_ivp {n_base[i]}, batched {n_batch[i]},"
            f" converged solve_ivp (rtol 1e-10) {ref}"
        )


if __name__ == "__main__":
    main()
