"""Cost of sensing, actuation, human scripts and contact monitoring over bare MuJoCo physics.

Scene: open world, 3 robots driving straight in parallel lanes, 2 humans walking (and turning)
past them without contact. Each variant runs
the same number of physics steps on a fresh copy of the scene, interleaved and repeated; the
best time of each is kept (the machine is shared and noisy) and reported as a ratio to bare
`mj_step` measured in the same process.

    python benchmarks/bench_world.py [--seconds 10] [--repeats 5] [--substeps N]

(--substeps defaults to the scenarios' control period over their physics step: 50, i.e. 10 Hz
control over 500 Hz physics.)

Variants (constant wheel commands; no controller):
  bare              Python loop of mj_step (humans frozen where they start).
  bare-nstep        one mj_step(nstep=...) call: the loop in C.
  humans            Scene.step with HumanDriver: the mocap poses written before every step.
  humans+batch+act  + every `substeps` steps Sensing.observe_batch and Actuation.apply.
  humans+sense+act  the same with Sensing.observe (the per-robot list of RobotObservation).
  world             humans+batch+act + ContactMonitor after every step + human_clearance and
                    check_finite at the control rate: all the loop needs but the controller.
The sensing + actuation share is (humans+...+act - humans) / bare.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from snod_mujoco.actuation import Actuation
from snod_mujoco.config import Physics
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
    """Wall time [s] of `n_steps` physics steps of one variant on a fresh scene."""
    scene = make_scene()
    m, d = scene.model, scene.data
    v = np.full(scene.n_robots, 0.6)
    omega = np.zeros(scene.n_robots)
    act = Actuation(scene)
    act.apply(d, v, omega)
    n_ctrl = n_steps // substeps
    step = mujoco.mj_step
    sensing = Sensing(scene)
    humans = HumanDriver(scene)
    contacts = ContactMonitor(scene)
    t0 = time.perf_counter()
    if variant == "bare":
        for _ in range(n_ctrl * substeps):
            step(m, d)
    elif variant == "bare-nstep":
        step(m, d, nstep=n_ctrl * substeps)
    elif variant == "humans":
        for _ in range(n_ctrl):
            scene.step(substeps, humans)
    elif variant == "humans+batch+act":
        for _ in range(n_ctrl):
            obs = sensing.observe_batch(d)
            act.apply(d, v + 0.0 * obs.speed, omega)
            scene.step(substeps, humans)
    elif variant == "humans+sense+act":
        for _ in range(n_ctrl):
            obs = sensing.observe(d)
            act.apply(d, v + 0.0 * obs[0].speed, omega)
            scene.step(substeps, humans)
    elif variant == "world":
        for _ in range(n_ctrl):
            obs = sensing.observe_batch(d)
            act.apply(d, v + 0.0 * obs.speed, omega)
            scene.step(substeps, humans, contacts)
            contacts.human_clearance(d)
            scene.check_finite()
    else:
        raise ValueError(variant)
    return time.perf_counter() - t0


VARIANTS = ("bare", "bare-nstep", "humans", "humans+batch+act", "humans+sense+act", "world")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated time per run [s]")
    ap.add_argument("--repeats", type=int, default=5)
    default = Physics().substeps  # the scenarios' default control rate
    ap.add_argument("--substeps", type=int, default=default, help="physics steps per control step")
    args = ap.parse_args()
    n_steps = round(args.seconds / 0.002)
    best = dict.fromkeys(VARIANTS, np.inf)
    for _ in range(args.repeats):
        for name in VARIANTS:
            best[name] = min(best[name], run(name, n_steps, args.substeps))
    print(
        f"3 robots, 2 humans, {n_steps} physics steps of 2 ms, control every {args.substeps} "
        f"steps, best of {args.repeats}; ratios to bare (Python loop of mj_step)"
    )
    for name in VARIANTS:
        rate = n_steps / best[name]
        ratio = best[name] / best["bare"]
        print(f"  {name:17s} {rate:8.0f} steps/s {1e6 / rate:6.1f} us/step  x{ratio:.3f}")
    for name in ("humans+batch+act", "humans+sense+act"):
        extra = (best[name] - best["humans"]) / best["bare"]
        print(f"  sensing + actuation added by {name}: {100 * extra:.1f} % of bare physics")


if __name__ == "__main__":
    main()
