"""Closed-loop cost of a navigation run against bare physics on the same model, side by side.

    python benchmarks/bench_closed_loop.py [SCENARIO] [--repeats N] [--control-period S]
                                           [--stop-at-goal]

Prints, for `team_agree` under S-NOD by default:
- the real-time factor of the closed loop (simulated seconds per wall second);
- closed loop (sensing + S-NOD control + actuation + humans + contacts + metrics, no recording)
  as a multiple of bare physics on the same model: the same run's wheel commands replayed open
  loop through `mj_step` alone, so both move the robots the same way (issue 4 target: 1.3x);
- the run with a Rerun recording as a multiple of the same run with `--no-record` (issue 5 target:
  at most 1.10x).
Each repeat times the three variants back to back; the ratios are the medians over repeats.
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

from snod_mujoco.actuation import Actuation
from snod_mujoco.config import load_scenario
from snod_mujoco.sim import make_scene, run


def replay_commands(scenario, stop: bool) -> tuple[int, list[np.ndarray]]:
    """Run the closed loop once and return its steps and the wheel commands of every period."""
    scene = make_scene(scenario)
    actuation = Actuation(scene)
    commands: list[np.ndarray] = []
    result = run(
        scenario,
        stop_at_goal=stop,
        on_step=lambda t, out: commands.append(actuation.wheel_speeds(out.v, out.omega).ravel()),
    )
    return result.metrics["steps"], commands


def _timed(f: Any) -> tuple[float, float]:
    """(wall [s], CPU time of the whole process [s]) of calling f()."""
    w, c = time.perf_counter(), time.process_time()
    f()
    return time.perf_counter() - w, time.process_time() - c


def bare_physics(scenario, commands: list[np.ndarray]) -> tuple[float, float]:
    """Wall and CPU time [s] of the same motion as bare physics: the closed loop's wheel
    commands replayed open loop, one `mj_step(nstep=substeps)` call per control period."""
    scene = make_scene(scenario)
    m, d = scene.model, scene.data
    n = scenario.physics.substeps
    ctrl = d.ctrl[: len(commands[0])]

    def replay() -> None:
        for c in commands:
            ctrl[:] = c
            mujoco.mj_step(m, d, nstep=n)

    return _timed(replay)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="team_agree")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--control-period", type=float, default=None, help="override [s]")
    ap.add_argument(
        "--stop-at-goal", action="store_true", help="also time runs that end at the goals"
    )
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    if args.control_period is not None:
        sc = dataclasses.replace(
            sc, physics=dataclasses.replace(sc.physics, control_period=args.control_period)
        )
    measure(args.scenario, sc, False, args.repeats)  # as `snod run`: the whole duration
    if args.stop_at_goal:
        measure(args.scenario, sc, True, args.repeats)


def measure(name: str, sc, stop: bool, repeats: int) -> None:
    """Time bare physics, the closed loop and the recorded closed loop back to back, `repeats`
    times, and report the medians of the per-repeat ratios: a slow spell of the shared machine
    hits the three timings of one repeat alike, and the median ignores the worst repeats.
    Wall time is what a user waits; CPU time (all threads of the process) is far less
    disturbed by other work on the machine, so both are shown."""
    steps, commands = replay_commands(sc, stop)
    times = {"bare": [], "loop": [], "record": []}
    gc.disable()  # as timeit does: no collector pauses inside the timings
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / "bench.rrd"
        for _ in range(repeats):
            times["bare"].append(bare_physics(sc, commands))
            times["loop"].append(_timed(lambda: run(sc, stop_at_goal=stop)))
            times["record"].append(_timed(lambda: run(sc, stop_at_goal=stop, save=rrd)))
            gc.collect()
        size = rrd.stat().st_size
    gc.enable()
    bare, loop, record = (np.array(times[k]) for k in ("bare", "loop", "record"))  # (n, 2)
    sim_time = steps * sc.physics.timestep
    how = "ending when every goal is reached" if stop else "the scenario's duration (as snod run)"
    print(f"\n{name}, {how}: {steps} physics steps of {sc.physics.timestep} s, control every "
          f"{sc.physics.control_period} s, {sim_time:.1f} s simulated, {len(sc.robots)} robots, "
          f"{len(sc.humans)} humans, {repeats} repeats (medians; wall / CPU)")  # fmt: skip
    med = {k: np.median(v, axis=0) for k, v in (("bare", bare), ("loop", loop), ("rec", record))}
    print(f"bare physics          {med['bare'][0]:.3f} s  ({steps / med['bare'][0]:,.0f} steps/s)")
    print(f"closed loop           {med['loop'][0]:.3f} s  real-time factor "
          f"{sim_time / med['loop'][0]:.0f}x")  # fmt: skip
    print(f"closed loop + record  {med['rec'][0]:.3f} s  recording {size / 1e6:.2f} MB")
    for label, ratio, bar in (
        ("closed loop / bare physics   ", loop / bare, 1.30),
        ("with recording / no recording", record / loop, 1.10),
    ):
        wall, cpu = np.median(ratio, axis=0)
        print(f"{label} = {wall:.3f} wall (range {ratio[:, 0].min():.3f}-{ratio[:, 0].max():.3f})"
              f", {cpu:.3f} CPU  (target <= {bar:.2f})")  # fmt: skip


if __name__ == "__main__":
    main()
