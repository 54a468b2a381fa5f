"""snod-mujoco against navground 0.7 on the same 5-agent, 20 s antipodal crossing.

    pip install navground   # optional benchmark dependency (kinematic C++ navigation)
    python benchmarks/bench_navground.py [--runs 20] [--controller snod]

Five robots of radius 0.2 m start on a circle of radius 5 m and drive to the opposite point
(0.8 m/s cruise, 1.2 m/s top speed, 0.34 m track, control every 0.1 s), for 20 s simulated
whether they arrive or not. navground runs its HL behaviour on kinematic two-wheel agents
(perfect state of the neighbours within 5 m, one integration step per 0.1 s control step);
snod-mujoco runs the closed loop of `snod run` (MuJoCo physics at 2 ms: wheels, caster,
contacts; sensing through MuJoCo sensors; the S-NOD controller). Prints episodes per second of
each, measured back to back in one process, and their ratio. The two do different amounts of
work per simulated second (kinematics at 10 Hz against rigid-body physics at 500 Hz), so the
ratio says what a physics simulation costs, not which code is better written.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

RADIUS, AGENTS, DURATION = 5.0, 5, 20.0

NAVGROUND = f"""
runs: {{runs}}
steps: {round(DURATION / 0.1)}
time_step: 0.1
terminate_when_all_idle_or_stuck: false
scenario:
  type: Antipodal
  radius: {RADIUS}
  groups:
    - number: {AGENTS}
      radius: 0.2
      control_period: 0.1
      kinematics:
        type: 2WDiff
        wheel_axis: 0.34
        max_speed: 1.2
      behavior:
        type: HL
        optimal_speed: 0.8
        safety_margin: 0.05
        horizon: 5.0
      state_estimation:
        type: Bounded
        range: 5.0
      task:
        type: Waypoints
"""


def snod_scenario(folder: Path) -> Path:
    """The same crossing as a scenario file: robots on a circle, goals at the opposite point."""
    lines = [
        'description = "five robots swap sides across a circle of radius 5 m"',
        'world = "open"',
        f"duration = {DURATION}",
    ]
    for i in range(AGENTS):
        a = 2 * math.pi * i / AGENTS
        x, y = RADIUS * math.cos(a), RADIUS * math.sin(a)
        lines += ["[[robots]]", f"start = [{x:.6f}, {y:.6f}]", f"heading = {a + math.pi:.6f}",
                  f"goal = [{-x:.6f}, {-y:.6f}]"]  # fmt: skip
    path = folder / "antipodal.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def navground_rate(runs: int) -> float:
    """Episodes per second of navground's HL on the crossing."""
    from navground import sim

    experiment = sim.load_experiment(NAVGROUND.format(runs=runs))
    t0 = time.perf_counter()
    experiment.run()
    return runs / (time.perf_counter() - t0)


def snod_rate(runs: int, controller: str) -> float:
    """Episodes per second of snod-mujoco's closed loop on the crossing (one Episode, reset)."""
    with tempfile.TemporaryDirectory() as tmp:
        episode = Episode(load_scenario(str(snod_scenario(Path(tmp)))), controller)
    t0 = time.perf_counter()
    for seed in range(runs):
        episode.run(seed=seed)
    return runs / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--controller", default="snod")
    args = ap.parse_args()
    try:
        ng = navground_rate(args.runs)
    except ImportError:
        raise SystemExit(
            "bench_navground: navground is not installed (pip install navground)"
        ) from None
    ours = snod_rate(args.runs, args.controller)
    print(f"{AGENTS} agents, {DURATION:.0f} s simulated per episode, {args.runs} episodes each")
    print(f"  navground 0.7 (HL, kinematic, 10 Hz)       {ng:8.1f} episodes/s")
    print(f"  snod-mujoco ({args.controller}, MuJoCo 500 Hz)       {ours:8.1f} episodes/s")
    print(f"  navground / snod-mujoco                     {ng / ours:8.1f}x")


if __name__ == "__main__":
    main()
