"""Closed-loop cost of navigation runs against bare physics on the same model, side by side.

    python benchmarks/bench_closed_loop.py [SCENARIO ...] [--controller NAME] [--repeats N]
                                           [--control-period S] [--stop-at-goal]

For every shipped scenario (or the ones named) under S-NOD by default, prints:
- the real-time factor of the closed loop (simulated seconds per wall second);
- the closed loop (`sim.Episode.run`: sensing + control + actuation + humans + contacts +
  metrics, no recording) as a multiple of bare physics on the same model: the same run's wheel
  commands and human poses replayed open loop through `mj_step` alone, one call per control
  period, so robots and humans move as in the run (the humans matter: MuJoCo's collision
  detection costs more while a human is near a robot) (target: 1.3x on every scenario);
- the run with a Rerun recording as a multiple of the same run without (target: 1.10x), also
  on the main thread's CPU time alone (Rerun encodes and writes the file on threads of its own),
  and the recording's cost in ms.
"replay" says whether bare physics ended in exactly the run's final state (it does when every
period was stepped coarse; a period stepped fine moved the humans every physics step instead).
Each repeat times the three variants back to back on one `Episode` (built once, reset by every
run). Two ratios are reported: the ratio of the fastest of each variant over all repeats (the
machine's noise only ever adds time, so the minimum is the best estimate of the undisturbed
cost), and the median of the per-repeat ratios, with their range.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import tempfile
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from snod_mujoco.scenario.load import Scenario, load_scenario, scenario_names
from snod_mujoco.sim import Episode, make_scene


class CommandLog:
    """Observer: what drove each control period: the wheel commands (data.ctrl) and the human
    poses (mocap, as they stood for the period's last physics step)."""

    reads: tuple[str, ...] = ()  # no observation field: the loop computes the controller's

    def start(self, episode: Episode) -> None:
        self.commands: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def step(self, episode: Episode, info: object) -> None:
        d = episode.scene.data
        self.commands.append((d.ctrl.copy(), d.mocap_pos.copy(), d.mocap_quat.copy()))

    def close(self, episode: Episode) -> None:
        pass


def _timed(f: Any) -> tuple[float, float, float]:
    """(wall, CPU time of the whole process, CPU time of this thread) [s] of calling f().

    The process's CPU includes Rerun's own threads (encoding, writing the file); this thread's
    is what the run itself costs, and the least disturbed by other work on a shared machine."""
    w, c, t = time.perf_counter(), time.process_time(), time.thread_time()
    f()
    return time.perf_counter() - w, time.process_time() - c, time.thread_time() - t


def bare_physics(
    scenario: Scenario, commands: list
) -> tuple[tuple[float, float, float], np.ndarray]:
    """Wall and CPU times [s] (`_timed`) of the same motion as bare physics: the closed loop's wheel
    commands and human poses replayed open loop, one `mj_step(nstep=substeps)` call per
    control period; and the final qpos (equal to the run's when every period was coarse)."""
    scene = make_scene(scenario)
    m, d = scene.model, scene.data
    n = scenario.physics.substeps

    def replay() -> None:
        for ctrl, mpos, mquat in commands:
            d.ctrl[:] = ctrl
            d.mocap_pos[:] = mpos
            d.mocap_quat[:] = mquat
            mujoco.mj_step(m, d, nstep=n)

    return _timed(replay), d.qpos.copy()


def measure(name: str, sc: Scenario, controller: str, stop: bool, repeats: int) -> dict:
    """Time bare physics, the closed loop and the recorded closed loop back to back, `repeats`
    times; return the medians of the per-repeat ratios (a slow spell of the shared machine hits
    the three timings of one repeat alike, and the median ignores the worst repeats). Wall time
    is what a user waits; CPU time (all threads of the process) is far less disturbed by other
    work on the machine, so both are kept."""
    episode = Episode(sc, controller)
    log = CommandLog()
    result = episode.run(observers=[log], stop_at_goal=stop)
    steps = result.metrics["steps"]
    replayed = np.array_equal(bare_physics(sc, log.commands)[1], episode.scene.data.qpos)
    times: dict[str, list] = {"bare": [], "loop": [], "record": []}
    gc.disable()  # as timeit does: no collector pauses inside the timings
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / "bench.rrd"
        for _ in range(repeats):
            times["bare"].append(bare_physics(sc, log.commands)[0])
            times["loop"].append(_timed(lambda: episode.run(stop_at_goal=stop)))
            times["record"].append(_timed(lambda: record(episode, rrd, stop_at_goal=stop)))
            gc.collect()
        size = rrd.stat().st_size
    gc.enable()
    bare, loop, record = (np.array(times[k]) for k in ("bare", "loop", "record"))  # (n, 3)
    sim_time = steps * sc.physics.timestep
    return {
        "name": name,
        "steps": steps,
        "sim_time": sim_time,
        "robots": len(sc.robots),
        "humans": len(sc.humans),
        "rtf": sim_time / np.median(loop[:, 0]),
        "loop_min": loop[:, 0].min() / bare[:, 0].min(),
        "record_min": record[:, 0].min() / loop[:, 0].min(),
        "record_thread_min": record[:, 2].min() / loop[:, 2].min(),
        "record_ms": (record[:, 0].min() - loop[:, 0].min()) * 1e3,
        "loop": np.median(loop / bare, axis=0)[:2],
        "loop_range": ((loop / bare)[:, 0].min(), (loop / bare)[:, 0].max()),
        "record": np.median(record / loop, axis=0)[:2],
        "size": size,
        "replayed": replayed,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", help="default: every shipped scenario")
    ap.add_argument("--controller", default="snod")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--control-period", type=float, default=None, help="override [s]")
    ap.add_argument("--stop-at-goal", action="store_true", help="end runs at the goals")
    args = ap.parse_args()
    how = "ending when every goal is reached" if args.stop_at_goal else "the whole duration"
    print(f"controller {args.controller}, {how}, {args.repeats} repeats. Ratios of wall times: "
          "fastest / fastest | median of per-repeat ratios (range) / the same on CPU "
          "time")  # fmt: skip
    print(
        "record/loop also as the fastest main-thread CPU ratio (`thread`, Rerun's own threads "
        "left out), and the recording's cost in ms of wall time (fastest - fastest)"
    )
    print(f"{'scenario':14s} {'R':>2s} {'M':>2s} {'sim [s]':>7s} {'RTF':>5s} "
          f"{'loop/bare (target <= 1.30)':>38s} {'record/loop (<= 1.10)':>24s} "
          f"{'thread':>6s} {'+ms':>5s} {'rrd MB':>6s}  replay")  # fmt: skip
    for name in args.scenarios or scenario_names():
        sc = load_scenario(name)
        if args.control_period is not None:
            physics = dataclasses.replace(sc.physics, control_period=args.control_period)
            sc = dataclasses.replace(sc, physics=physics)
        r = measure(name, sc, args.controller, args.stop_at_goal, args.repeats)
        lo, hi = r["loop_range"]
        loop = (f"{r['loop_min']:.3f} | {r['loop'][0]:.3f} ({lo:.2f}-{hi:.2f}) / "
                f"{r['loop'][1]:.3f}")  # fmt: skip
        rec = f"{r['record_min']:.3f} | {r['record'][0]:.3f} / {r['record'][1]:.3f}"
        print(f"{name:14s} {r['robots']:2d} {r['humans']:2d} {r['sim_time']:7.1f} "
              f"{r['rtf']:5.0f} {loop:>38s} {rec:>24s} {r['record_thread_min']:6.3f} "
              f"{r['record_ms']:5.1f} {r['size'] / 1e6:6.2f}  "
              f"{'exact' if r['replayed'] else 'approx'}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
