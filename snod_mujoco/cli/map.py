"""`snod map`: the spike-frequency map over (u0, b) (wired into `snod_mujoco.cli` with
`add_parser(subparsers)` and dispatched to `main(args)`).

    snod map [--grid N] [--t-end S] [--dt S] [--u0 LO HI] [--b LO HI] [--workers N]
             [--backend local|ray] [--address ADDR] [--connect-timeout S] [--out DIR]
             [--no-progress]

Defaults: the CDC-2025 map (Ku = 3, Kus = 22, d = a = 1, tau_us / tau_z = 20), a 500 x 500
grid over u0 in [0.7, 1.1], b in [0, 0.1], t in [0, 600] s, RK4 step 0.2 s, all CPUs. Writes
`DIR/freqmap.parquet` and, with matplotlib, `DIR/freqmap.png`; prints the wall time and how
many u0 columns start spiking within one grid cell of the analytic b*(u0). Bad input raises
`InputError` (one line, exit 2, printed by `snod_mujoco.cli`).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Any

from snod_mujoco.cli.campaign import connect_timeout
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.limits import MAX_MAP_GRID, MAX_MAP_STEPS, MAX_WORKERS
from snod_mujoco.io.outputs import check_folder
from snod_mujoco.parallel.cluster import CONNECT_TIMEOUT

PROG = "snod map"
BACKENDS = ("local", "ray")  # = parallel.loop.BACKENDS; not imported: the parser stays cheap
OUT_DIR = "runs/maps"


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the `map` command to an argparse subparsers object; returns its parser."""
    p = subparsers.add_parser(
        "map",
        help="single-agent spike-frequency map over (u0, b) with the analytic threshold",
        description=__doc__.split("\n\n")[2],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--grid", type=int, default=500, metavar="N", help="N x N points (500)")
    p.add_argument("--t-end", type=float, default=600.0, metavar="S", help="time [s] (600)")
    p.add_argument("--dt", type=float, default=0.2, metavar="S", help="RK4 step [s] (0.2)")
    p.add_argument(
        "--u0",
        type=float,
        nargs=2,
        default=(0.7, 1.1),
        metavar=("LO", "HI"),
        help="basal attention range (0.7 1.1)",
    )
    p.add_argument(
        "--b",
        type=float,
        nargs=2,
        default=(0.0, 0.1),
        metavar=("LO", "HI"),
        help="input range (0 0.1)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="processes / Ray CPUs (default: all CPUs)",
    )
    p.add_argument("--backend", choices=BACKENDS, default="local", help="default: local")
    p.add_argument("--address", default=None, metavar="ADDR", help="Ray cluster (--backend ray)")
    p.add_argument(
        "--connect-timeout",
        type=float,
        default=None,
        metavar="S",
        help=f"seconds --address may take to answer ({CONNECT_TIMEOUT:g})",
    )
    p.add_argument("--out", default=OUT_DIR, metavar="DIR", help=f"output folder ({OUT_DIR})")
    p.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    return p


def main(args: argparse.Namespace) -> int:
    """Run `snod map ...` with parsed arguments; returns the exit status."""
    from snod_mujoco.maps.grid import MapSpec
    from snod_mujoco.maps.output import write_map
    from snod_mujoco.maps.run import frequency_map
    from snod_mujoco.paper.map_figure import plot_map

    workers = (os.cpu_count() or 1) if args.workers is None else args.workers
    if not 2 <= args.grid <= MAX_MAP_GRID:
        bound = ">= 2" if args.grid < 2 else f"<= {MAX_MAP_GRID}"
        raise InputError(PROG, "--grid", f"{args.grid} must be {bound}")
    if not 1 <= workers <= MAX_WORKERS:
        bound = ">= 1" if workers < 1 else f"<= {MAX_WORKERS}"
        raise InputError(PROG, "--workers", f"{workers} must be {bound}")
    if args.address and args.backend != "ray":
        raise InputError(PROG, "--address", "needs --backend ray")
    timeout = connect_timeout(args, PROG)
    for flag, (lo, hi) in (("--u0", args.u0), ("--b", args.b)):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(PROG, flag, f"LO={lo:g} must be below HI={hi:g}, both finite")

    for flag, value in (("--t-end", args.t_end), ("--dt", args.dt)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(PROG, flag, f"{value:g} must be a finite number > 0")
    if args.t_end / args.dt > MAX_MAP_STEPS:
        raise InputError(
            PROG,
            "--t-end",
            f"{args.t_end:g} s is {args.t_end / args.dt:.3g} "
            f"steps of --dt (at most {MAX_MAP_STEPS})",
        )
    out = check_folder(args.out, "--out")  # before the work
    try:
        spec = MapSpec(
            u0_range=tuple(args.u0),
            b_range=tuple(args.b),
            n_u0=args.grid,
            n_b=args.grid,
            t_end=args.t_end,
            dt=args.dt,
        )
    except ValueError as err:
        raise InputError(
            PROG, "--t-end", f"{args.t_end:g} must be a multiple of --dt {args.dt:g} ({err})"
        ) from None
    for flag, axis in zip(("--u0", "--b"), spec.axes(), strict=True):
        if not (axis[1:] > axis[:-1]).all():  # a range a few ulps wide: points that coincide
            raise InputError(
                PROG,
                flag,
                f"[{axis[0]:g}, {axis[-1]:g}] is too narrow for "
                f"{len(axis)} distinct points (--grid)",
            )
    try:
        fmap = frequency_map(
            spec,
            workers=workers,
            backend=args.backend,
            address=args.address,
            progress=not args.no_progress,
            connect_timeout=timeout,
        )
    except KeyboardInterrupt as err:  # SIGINT, or SIGTERM (errors.Interrupted)
        name = getattr(err, "signal_name", "SIGINT")
        print(f"interrupted: {name}: nothing written", file=sys.stderr)
        return getattr(err, "exit_status", 130)
    except InputError as err:
        flags = {"workers": "--workers", "backend": "--backend"}
        if err.field in flags:
            raise InputError(err.file, flags[err.field], err.what) from None
        raise
    path = write_map(fmap, out / "freqmap.parquet")
    n = spec.size
    print(
        f"map: {spec.n_u0} x {spec.n_b} points, t in [0, {spec.t_end:g}] s, dt {spec.dt:g} s: "
        f"{fmap.wall_time:.1f} s wall ({n / fmap.wall_time:.0f} points/s, "
        f"{workers} {args.backend} worker(s))"
    )
    print(_agreement(fmap))
    print(f"results: {path}")
    try:
        print(f"figure:  {plot_map(fmap, out / 'freqmap.png')}")
    except InputError as err:
        if err.field != "figures":
            raise
        print(f"figure: skipped ({err.what})", file=sys.stderr)
    return 0


def _agreement(fmap: Any) -> str:
    """Per onset kind: how many u0 columns start spiking within one grid cell of the analytic
    b*(u0), the median offset in cells of those that spike at all (near a SNIC the period
    grows like (b - b*)^(-1/2), so a short run starts late there), and how many never do."""
    import numpy as np

    b, b_star = fmap.b, fmap.onset.b_star
    cell = float(b[1] - b[0])
    offset = (fmap.numeric_onset() - b_star) / cell
    inside = (b_star > b[0]) & (b_star < b[-1])
    parts = []
    for kind in ("hopf", "saddle-node"):
        mask = inside & (fmap.onset.kind == kind)
        if mask.any():
            ok = int(np.sum(np.abs(offset[mask]) <= 1.0))
            found = offset[mask][np.isfinite(offset[mask])]  # columns that spike somewhere
            none = int(mask.sum()) - len(found)
            median = f"median offset {np.median(found):+.2f} cells" if len(found) else ""
            missing = f"{none} column(s) with no onset on the grid" if none else ""
            why = "; ".join(filter(None, (median, missing)))
            parts.append(f"{kind} {ok}/{int(mask.sum())} ({why})")
    return f"onset within one cell ({cell:.2g}) of b*(u0): " + ("; ".join(parts) or "no column")
