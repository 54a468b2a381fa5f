"""Cost of sensing, actuation, human scripts and contact monitoring over bare MuJoCo physics.

Scene: open world, 3 robots driving straight in parallel lanes, 2 humans walking (and turning)
past them without contact. Each variant runs
the same number of physics steps on a fresh copy of the scene, interleaved and repeated; the
best time of each is kept (the machine is shared and noisy) and reported as a ratio to bare
`mj_step` measured in the same process.

    python benchmarks/bench_world.py [--seconds 10] [--repeats 5] [--substeps 10]

Variants:
  bare        mj_step only (constant wheel commands).
  batch+act   mj_step, and every `substeps` steps Sensing.observe_batch + Actuation.apply.
  sense+act   the same with Sensing.observe (the per-robot list of RobotObservation).
  world       + humans (mocap every step) + ContactMonitor every step + check_finite and
              human_clearance at the control rate: everything the loop uses except the controller.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from snod_mujoco.actuation import Actuation
from snod_mujoco.contacts import ContactMonitor
from snod_mujoco.humans import ConstantVelocityWalker, HumanDriver, WaypointWalker
from snod_mujoco.scene import RobotPlacement, build_scene
from snod_mujoco.sensing import Sensing


def make_scene():
    robots = [RobotPlacement(start=(-4.0, y), heading=0.0, goal=(4.0, y)) for y in (-1.5, 0.0, 1.5)]
    # Humans walk past the robots' lanes (y = -1.5, 0, 1.5) without touching them: the
    # nominal case, where no contact involves a chassis.
    humans = [
        ConstantVelocityWalker(start=(5.0, 3.0), heading=np.pi, speed=1.2, turns=((4.0, 2.5),)),
        WaypointWalker(start=(5.0, -3.0), waypoints=((0.0, -2.5), (-5.0, -4.0)), speeds=(1.0, 1.3)),
    ]
    return build_scene("open", robots, humans, timestep=0.002)


def run(variant: str, n_steps: int, substeps: int) -> float:
    scene = make_scene()
    m, d = scene.model, scene.data
    v = np.full(scene.n_robots, 0.6)
    omega = np.zeros(scene.n_robots)
    act = Actuation(scene)
    act.apply(d, v, omega)
    n_ctrl = n_steps // substeps
    step = mujoco.mj_step
    if variant == "bare":
        t0 = time.perf_counter()
        for _ in range(n_ctrl * substeps):
            step(m, d)
        return time.perf_counter() - t0
    sensing = Sensing(scene)
    if variant == "batch+act":
        t0 = time.perf_counter()
        for _ in range(n_ctrl):
            obs = sensing.observe_batch(d)
            act.apply(d, v + 0.0 * obs.speed, omega)
            for _ in range(substeps):
                step(m, d)
        return time.perf_counter() - t0
    if variant == "sense+act":
        t0 = time.perf_counter()
        for _ in range(n_ctrl):
            obs = sensing.observe(d)
            act.apply(d, v + 0.0 * obs[0].speed, omega)
            for _ in range(substeps):
                step(m, d)
        return time.perf_counter() - t0
    humans = HumanDriver(scene)
    contacts = ContactMonitor(scene)
    t0 = time.perf_counter()
    for _ in range(n_ctrl):
        obs = sensing.observe(d)
        contacts.human_clearance(d)
        act.apply(d, v + 0.0 * obs[0].speed, omega)
        scene.step(substeps, humans, contacts)
        scene.check_finite()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated time per run [s]")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--substeps", type=int, default=10, help="physics steps per control step")
    args = ap.parse_args()
    n_steps = round(args.seconds / 0.002)
    variants = ("bare", "batch+act", "sense+act", "world")
    best = dict.fromkeys(variants, np.inf)
    for _ in range(args.repeats):
        for name in variants:
            best[name] = min(best[name], run(name, n_steps, args.substeps))
    print(
        f"3 robots, 2 humans, {n_steps} physics steps of 2 ms, control every {args.substeps} "
        f"steps, best of {args.repeats}"
    )
    for name in variants:
        rate = n_steps / best[name]
        ratio = best[name] / best["bare"]
        print(f"  {name:10s} {rate:9.0f} steps/s  {1e6 / rate:6.1f} us/step  x{ratio:.3f} bare")


if __name__ == "__main__":
    main()
