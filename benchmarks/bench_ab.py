"""Two source trees side by side: `bench_closed_loop.measure`'s timings, interleaved.

    python benchmarks/bench_ab.py BEFORE AFTER [SCENARIO ...] [--rounds 3] [--repeats 5]

BEFORE and AFTER are checkouts of snod-mujoco (e.g. `git worktree add /tmp/before main`, or
`git archive main | tar -x -C /tmp/before`). For each round and scenario a fresh process of
each tree (PYTHONPATH set to it, the order alternating from round to round) times `repeats`
repeats of bare physics, the closed loop and the recorded closed loop back to back, as
`bench_closed_loop.py` does; a slow spell of a shared machine then hits both trees alike. The
ratios printed are of the fastest of all rounds x repeats: closed loop / bare physics (target
<= 1.30) and recorded / unrecorded (target <= 1.10), on wall time and on the main thread's CPU
time (Rerun's own threads left out; the least disturbed by other work on the machine).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

WORKER = r"""
import json, sys, tempfile, gc, time
from pathlib import Path
sys.path.insert(0, str(Path(sys.argv[3]) / "benchmarks"))
import bench_closed_loop as B

def timed(f):  # wall, process CPU, main-thread CPU [s]; the same clocks in both trees
    w, c, t = time.perf_counter(), time.process_time(), time.thread_time()
    f()
    return time.perf_counter() - w, time.process_time() - c, time.thread_time() - t

B._timed = timed  # bare_physics times its replay with it too
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
try:  # a tree since the recording left the loop (recording.record)
    from snod_mujoco.recording import record
except ImportError:  # an older tree: Episode.run(save=...)
    def record(episode, path):
        return episode.run(save=path)
sc = load_scenario(sys.argv[1])
episode = Episode(sc, "snod")
log = B.CommandLog()
episode.run(observers=[log])
times = {"bare": [], "loop": [], "record": []}
with tempfile.TemporaryDirectory() as tmp:
    rrd = Path(tmp) / "ab.rrd"
    record(episode, rrd)  # rerun imported, the file's folder warm
    gc.disable()
    for _ in range(int(sys.argv[2])):
        times["bare"].append(B.bare_physics(sc, log.commands)[0])
        times["loop"].append(timed(lambda: episode.run()))
        times["record"].append(timed(lambda: record(episode, rrd)))
        gc.collect()
print(json.dumps(times))
"""


def run_round(tree: Path, name: str, repeats: int) -> dict[str, list]:
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run(
        [sys.executable, "-c", WORKER, name, str(repeats), str(tree)],
        env=env, cwd=tree, capture_output=True, text=True, check=True,
    )  # fmt: skip
    return json.loads(out.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("scenarios", nargs="*", help="default: every scenario the AFTER tree ships")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    trees = {"before": args.before.resolve(), "after": args.after.resolve()}
    names = args.scenarios or sorted(p.stem for p in (trees["after"] / "scenarios").glob("*.toml"))
    print(f"fastest of {args.rounds} rounds x {args.repeats} repeats; wall (main-thread CPU)")
    print(f"{'scenario':14s} {'tree':6s}  {'loop/bare':>17s}  {'record/loop':>17s}")
    for name in names:
        got: dict[str, dict[str, list]] = {k: {"bare": [], "loop": [], "record": []} for k in trees}
        for r in range(args.rounds):
            order = list(trees) if r % 2 == 0 else list(trees)[::-1]
            for key in order:
                for part, rows in run_round(trees[key], name, args.repeats).items():
                    got[key][part] += rows
        for key in trees:
            bare, loop, record = (np.array(got[key][p]) for p in ("bare", "loop", "record"))
            lb = loop.min(axis=0) / bare.min(axis=0)
            rl = record.min(axis=0) / loop.min(axis=0)
            print(f"{name:14s} {key:6s}  {lb[0]:7.3f} ({lb[2]:.3f})  {rl[0]:7.3f} ({rl[2]:.3f})",
                  flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
