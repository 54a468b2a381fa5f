"""Closed-loop cost of a navigation run against bare physics on the same model, side by side.

    python benchmarks/bench_closed_loop.py [SCENARIO] [--repeats N] [--control-period S]

Prints, for `team_agree` under S-NOD by default:
- the real-time factor of the closed loop (simulated seconds per wall second);
- closed loop (sensing + S-NOD control + actuation + humans + contacts + metrics, no recording)
  as a multiple of bare physics on the same model: the same run's wheel commands replayed open
  loop through `mj_step` alone, so both move the robots the same way (issue 4 target: 1.3x);
- the run with a Rerun recording as a multiple of the same run with `--no-record` (issue 5 target:
  at most 1.10x).
Each variant is timed `repeats` times, interleaved, and the fastest is kept: the machines are
shared, and the minimum is the least disturbed estimate of each cost.
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from snod_mujoco.actuation import Actuation
from snod_mujoco.config import load_scenario
from snod_mujoco.sim import make_scene, run


def replay_commands(scenario) -> tuple[int, list[np.ndarray]]:
    """Run the closed loop once and return its steps and the wheel commands of every period."""
    scene = make_scene(scenario)
    actuation = Actuation(scene)
    commands: list[np.ndarray] = []
    result = run(
        scenario,
        stop_at_goal=False,
        on_step=lambda t, out: commands.append(actuation.wheel_speeds(out.v, out.omega).ravel()),
    )
    return result.metrics["steps"], commands


def bare_physics(scenario, commands: list[np.ndarray]) -> float:
    """Wall time [s] of the same motion as bare physics: the closed loop's wheel commands
    replayed open loop, one `mj_step(nstep=substeps)` call per control period."""
    scene = make_scene(scenario)
    m, d = scene.model, scene.data
    n = scenario.physics.substeps
    ctrl = d.ctrl[: len(commands[0])]
    t0 = time.perf_counter()
    for c in commands:
        ctrl[:] = c
        mujoco.mj_step(m, d, nstep=n)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="team_agree")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--control-period", type=float, default=None, help="override [s]")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    if args.control_period is not None:
        sc = dataclasses.replace(
            sc, physics=dataclasses.replace(sc.physics, control_period=args.control_period)
        )
    steps, commands = replay_commands(sc)
    best = {"bare": float("inf"), "loop": float("inf"), "record": float("inf")}
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / "bench.rrd"
        for _ in range(args.repeats):
            best["bare"] = min(best["bare"], bare_physics(sc, commands))
            t0 = time.perf_counter()
            run(sc, stop_at_goal=False)
            best["loop"] = min(best["loop"], time.perf_counter() - t0)
            t0 = time.perf_counter()
            run(sc, stop_at_goal=False, save=rrd)
            best["record"] = min(best["record"], time.perf_counter() - t0)
        size = rrd.stat().st_size
    sim_time = steps * sc.physics.timestep
    print(f"scenario {args.scenario}: {steps} physics steps of {sc.physics.timestep} s, "
          f"control every {sc.physics.control_period} s, {sim_time:.1f} s simulated, "
          f"{len(sc.robots)} robots, {len(sc.humans)} humans, best of {args.repeats}")  # fmt: skip
    print(f"bare physics          {best['bare']:.3f} s  ({steps / best['bare']:,.0f} steps/s)")
    rtf = sim_time / best["loop"]
    print(f"closed loop           {best['loop']:.3f} s  real-time factor {rtf:.0f}x")
    print(f"closed loop + record  {best['record']:.3f} s  recording {size / 1e6:.2f} MB")
    print(f"closed loop / bare physics     = {best['loop'] / best['bare']:.3f}  (target <= 1.30)")
    print(f"with recording / no recording  = {best['record'] / best['loop']:.3f}  (target <= 1.10)")


if __name__ == "__main__":
    main()
