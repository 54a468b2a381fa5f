"""Whole-process cost of the `snod` command: start-up (interpreter, imports) included.

    python benchmarks/bench_startup.py [SCENARIO] [--repeats N] [--python PYTHON]

Times, as fresh processes (`python -m snod_mujoco ...`, so no shell shim is counted), side by
side in each repeat:
- `python -c pass`: the interpreter alone;
- `snod --help`: the interpreter, the package and the parser (every `snod` command pays it);
- `snod run SCENARIO --no-record`: a whole run without a recording;
- `snod run SCENARIO --save FILE.rrd`: the same run recorded (Rerun imported and set up).
Reports the fastest of each over the repeats (noise only adds time) and the median, the import
share of the unrecorded run, and recorded / unrecorded as whole processes. This differs from
`bench_closed_loop.py`'s recording ratio, which times `Episode.run` inside one process and so
leaves out the imports and Rerun's set-up. The default scenario is `sharp_turn` (30 s).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _wall(cmd: list[str]) -> float:
    """Wall time [s] of running cmd to completion (output discarded; it must succeed)."""
    t = time.perf_counter()
    res = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    wall = time.perf_counter() - t
    if res.returncode not in (0, 3):  # 3: the run's outcome was FAILURE, which is fine here
        raise SystemExit(f"{' '.join(cmd)} failed ({res.returncode}): {res.stderr.decode()}")
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="sharp_turn")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--python", default=sys.executable, help="interpreter to time")
    args = ap.parse_args()
    py = args.python
    with tempfile.TemporaryDirectory() as tmp:
        rrd = str(Path(tmp) / "run.rrd")
        cases = {
            "python -c pass": [py, "-c", "pass"],
            "snod --help": [py, "-m", "snod_mujoco", "--help"],
            "snod run --no-record": [py, "-m", "snod_mujoco", "run", args.scenario, "--no-record"],
            "snod run (recorded)": [py, "-m", "snod_mujoco", "run", args.scenario, "--save", rrd],
        }
        _wall(cases["snod run (recorded)"])  # warm the file cache and bytecode
        times: dict[str, list[float]] = {name: [] for name in cases}
        for _ in range(args.repeats):
            for name, cmd in cases.items():
                times[name].append(_wall(cmd))
    best = {k: min(v) for k, v in times.items()}
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"{args.scenario}, {args.repeats} repeats, whole processes [s]: fastest / median")
    for name in cases:
        print(f"  {name:22s} {best[name]:.3f} / {med[name]:.3f}")
    run, rec, ver = best["snod run --no-record"], best["snod run (recorded)"], best["snod --help"]
    per = [r / n for r, n in zip(times["snod run (recorded)"], times["snod run --no-record"],
                                 strict=True)]  # fmt: skip
    print(f"start-up (snod --help) / unrecorded run: {ver / run:.0%} (fastest)")
    print(
        f"recorded / unrecorded, whole process: {rec / run:.2f}x (fastest / fastest), "
        f"median per repeat {statistics.median(per):.2f}x [{min(per):.2f}, {max(per):.2f}]"
    )


if __name__ == "__main__":
    main()
