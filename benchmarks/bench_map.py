"""The CDC-2025 spike-frequency map: our batched RK4 against the authors' `solve_ivp` loop.

Three measurements in one process, one after the other:

1. The full map (`snod_mujoco.maps.frequency_map`): 500 x 500 (u0, b) points, u0 in [0.7, 1.1],
   b in [0, 0.1], t in [0, 600] s, RK4 step dt (default 0.2 s), local process pool. Target:
   <= 5 minutes of wall time on a 2-core machine.
2. The authors' way on a random sample of the same grid points: one scipy `solve_ivp` per
   trajectory as in their public notebook (plain Python right-hand side, default RK45
   tolerances, `t_eval = np.linspace(0, 600, 600 * 200)`, the |x| = 500 escape event), one
   process; its mean time per trajectory is extrapolated to the whole grid (CPU time) and set
   against our wall and CPU time. Spikes are counted on its output with the same detector
   (`model.detect_spikes`, same z_on, z_off, transient) and compared with ours.
3. The step-size check: `--check` random grid points and as many just above the analytic
   b*(u0) (up to 3 cells, where periods are longest), at dt and at dt / 4: spike counts
   must agree and frequencies lie within 1 %.

    python benchmarks/bench_map.py [--grid 500] [--dt 0.2] [--workers 2] [--sample 200]
                                   [--check 200] [--seed 0] [--out DIR]
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import time

import numpy as np
from scipy.integrate import solve_ivp

from snod_mujoco.maps import (
    CDC2025,
    MapSpec,
    frequency_map,
    integrate_points,
    write_map,
)
from snod_mujoco.model import detect_spikes
from snod_mujoco.model.threshold import onset_threshold
from snod_mujoco.paper.map_figure import plot_map

P = CDC2025
FULL = 500 * 500


def authors_trajectory(
    u0: float, b: float, spec: MapSpec, **tol: float
) -> tuple[np.ndarray, np.ndarray]:
    """One trajectory the authors' way (their notebook's `SA_SNOD` and `solve_ivp` call).

    tol (rtol, atol) only for the converged reference that referees count mismatches."""
    eps, d, a, k, ks = P.tau_z / P.tau_us, P.d, spec.a, P.Ku, P.Kus

    def f(t, x):
        z, s = x
        return [-d * z + np.tanh((k * z**2 + u0 - s) * a * z + b), eps * (-s + ks * z**4)]

    def escape(t, x):
        return np.linalg.norm(x) - 500.0

    escape.terminal = True
    t_eval = np.linspace(0, spec.t_end, round(spec.t_end) * 200)
    x0 = [spec.z0, spec.us0]
    sol = solve_ivp(f, [0, spec.t_end], x0, events=[escape], t_eval=t_eval, **tol)
    return sol.t, sol.y[0]


def counted(t: np.ndarray, z: np.ndarray, spec: MapSpec) -> tuple[int, float]:
    """(spikes after the transient, frequency [1/s]) of a recorded series, as the map counts."""
    times = [s for s in detect_spikes(t, z, spec.z_on, spec.z_off).times if s > spec.transient]
    n = len(times)
    return n, (n - 1) / (times[-1] - times[0]) if n >= 2 else 0.0


def compare(ref, res) -> tuple[int, float, int]:
    """(count mismatches, max relative frequency error where either spikes, points spiking)."""
    spiking = (ref.spikes >= 2) | (res.spikes >= 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(res.frequency[spiking] / ref.frequency[spiking] - 1.0)
    return int(np.sum(ref.spikes != res.spikes)), float(rel.max(initial=0.0)), int(spiking.sum())


def cpu_seconds() -> float:
    """CPU time [s] of this process and its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=500, help="N x N points (500)")
    ap.add_argument("--dt", type=float, default=0.2, help="RK4 step [s] (0.2)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--sample", type=int, default=200, help="trajectories the authors' way")
    ap.add_argument("--check", type=int, default=200, help="points of the dt vs dt/4 check")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="also write the map (Parquet, PNG) here")
    args = ap.parse_args()
    spec = MapSpec(n_u0=args.grid, n_b=args.grid, dt=args.dt)
    rng = np.random.default_rng(args.seed)
    print(f"machine: {os.cpu_count()} CPUs; map: {spec.n_u0} x {spec.n_b} points, t in [0, "
          f"{spec.t_end:g}] s, dt {spec.dt:g} s, transient {spec.transient:g} s, "
          f"{args.workers} worker(s)")  # fmt: skip

    # 1. the full map
    cpu0 = cpu_seconds()
    fmap = frequency_map(spec, workers=args.workers, progress=True)
    ours_cpu = cpu_seconds() - cpu0
    ours = fmap.wall_time
    scale = FULL / spec.size
    print(
        f"ours:    {ours:.1f} s wall, {ours_cpu:.1f} s CPU for {spec.size} points "
        f"({ours / spec.size * 1e6:.0f} us wall per point)"
        + (f"; x{scale:g} for 250 000 points: {ours * scale:.0f} s" if scale != 1 else "")
    )
    if args.out:
        print(f"written: {write_map(fmap, os.path.join(args.out, 'freqmap.parquet'))}")
        print(f"figure:  {plot_map(fmap, os.path.join(args.out, 'freqmap.png'))}")

    # 2. the authors' way, on a sample of the same points
    idx = rng.choice(spec.size, size=min(args.sample, spec.size), replace=False)
    u0s, bs = spec.points()
    theirs = []
    counts = []
    for i in idx:
        t0 = time.process_time()
        t, z = authors_trajectory(float(u0s[i]), float(bs[i]), spec)
        theirs.append(time.process_time() - t0)
        counts.append(counted(t, z, spec))
    per = float(np.mean(theirs))
    total = per * FULL
    ours_full_wall, ours_full_cpu = ours * scale, ours_cpu * scale
    print(
        f"authors: {per * 1e3:.1f} ms CPU per trajectory (median {np.median(theirs) * 1e3:.1f}"
        f" ms, {len(idx)} points): {total:.0f} s = {total / 3600:.2f} CPU-hours for 250 000"
    )
    print(
        f"ratio:   authors' CPU time / our wall time = {total / ours_full_wall:.0f}x; "
        f"/ our CPU time = {total / ours_full_cpu:.0f}x"
    )
    n_theirs = np.array([c[0] for c in counts])
    f_theirs = np.array([c[1] for c in counts])
    n_ours = fmap.spikes.ravel()[idx]
    f_ours = fmap.frequency.ravel()[idx]
    both = (n_ours >= 2) & (n_theirs >= 2)
    rel = np.abs(f_theirs[both] / f_ours[both] - 1.0)
    print(f"agree:   spike counts equal on {int(np.sum(n_theirs == n_ours))}/{len(idx)} sample "
          f"points; frequency within 1 % on {int(np.sum(rel <= 0.01))}/{int(both.sum())} "
          f"spiking (max deviation {rel.max(initial=0.0):.2%})")  # fmt: skip
    # Referee every count mismatch with a converged solve_ivp (rtol 1e-10, atol 1e-12).
    differ = np.flatnonzero(n_theirs != n_ours)
    right = {"ours": 0, "authors'": 0, "neither": 0}
    for k in differ:
        i = idx[k]
        ref, _ = counted(*authors_trajectory(u0s[i], bs[i], spec, rtol=1e-10, atol=1e-12), spec)
        who = "ours" if ref == n_ours[k] else "authors'" if ref == n_theirs[k] else "neither"
        right[who] += 1
    if len(differ):
        print(
            f"referee: of {len(differ)} mismatches the converged reference sides with "
            + ", ".join(f"{who} {n}" for who, n in right.items())
        )

    # 3. the step: dt against dt / 4, random points and points just above b*
    n = args.check
    ia, ib = rng.integers(0, spec.n_u0, n), rng.integers(0, spec.n_b, n)
    u0_axis, b_axis = spec.axes()
    b_star = onset_threshold(u0_axis, P, spec.a).b_star
    ja = rng.integers(0, spec.n_u0, n)
    jb = np.clip(np.searchsorted(b_axis, b_star[ja]) + rng.integers(0, 3, n), 0, spec.n_b - 1)
    fine = spec.replace(dt=spec.dt / 4)
    for label, (ua, ba) in (("random", (u0_axis[ia], b_axis[ib])),
                            ("near b*", (u0_axis[ja], b_axis[jb]))):  # fmt: skip
        coarse = integrate_points(ua, ba, spec)
        ref = integrate_points(ua, ba, fine)
        bad, err, spiking = compare(ref, coarse)
        verdict = "ok" if bad == 0 and err <= 0.01 else "FAILS"
        print(
            f"step:    {label:8s} {n} points, dt {spec.dt:g} vs {fine.dt:g} s: {bad} count "
            f"mismatch(es), max frequency error {err:.1e} over {spiking} spiking: {verdict}"
        )
    target = "meets" if ours * scale <= 300 else "misses"
    note = "" if scale == 1 else " (extrapolated from a smaller grid: small batches cost more)"
    print(f"target:  full map {ours * scale:.0f} s{note} {target} the 5-minute target")
    if not math.isfinite(total):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
