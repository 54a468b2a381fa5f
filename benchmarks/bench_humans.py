"""The cost of reactive humans: a control period with 10 of them against 10 scripted ones.

    python benchmarks/bench_humans.py [--repeats 5] [--decision-period S ...]

One robot (S-NOD) crosses an open floor while 10 humans walk across a 5 m circle to its far
side; the same starts and goals as scripted `waypoints` walkers (1.2 m/s), as `social_force` and
as `orca` pedestrians (each `--decision-period`, default 0.2 and 0.1 s), and as social-force
pedestrians walking in five pairs (`group`: the group terms' cost). The runs alternate in
one process and the fastest repeat of each is kept, timed in the process's CPU time (on a
shared machine wall time swings by 2x with the neighbours' load; CPU time by a few per cent).
Prints the time per control period [us] and its ratio to the scripted humans' (issue 23's
target: at most 1.25), split into the humans' part (deciding, `MoverDriver.plan`, and posing,
its `rows`/`row_at`) and the rest (the controller, the physics). The rest differs too: reactive
humans walk other paths than the scripts, so the robot meets them for longer or shorter, and
near stepping (`world.stepping`) takes physics steps one by one while a human is within 1.2 m.
So each reactive case is also run against scripts on its own paths (`same_paths`, the column
"same paths"): the same encounter, only the humans' model differs ("robot moved": how far the
robot's path differs between the two, which should be rounding).
"""

from __future__ import annotations

import argparse
import gc
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode


def scenario(kind: str, decision_period: float, folder: Path, groups: bool = False):
    lines = [
        'world = "open"', "duration = 20.0", 'controller = "snod"', "[[robots]]",
        "start = [-6.0, 0.0]", "heading = 0.0", "goal = [6.0, 0.0]",
    ]  # fmt: skip
    for j in range(10):
        a = 2 * math.pi * j / 10 + 0.1
        start = f"[{5 * math.cos(a):.3f}, {5 * math.sin(a):.3f}]"
        goal = f"[[{-5 * math.cos(a):.3f}, {-5 * math.sin(a):.3f}]]"
        lines += ["[[humans]]", f'type = "{kind}"', f"start = {start}", f"waypoints = {goal}"]
        if kind == "waypoints":
            lines.append("speeds = [1.2]")
        else:
            lines.append(f"decision_period = {decision_period}")
        if groups:  # neighbours in pairs: neighbouring starts, neighbouring goals
            lines.append(f'group = "pair{j // 2}"')
    path = folder / f"{kind}_{decision_period}{'_groups' if groups else ''}.toml"
    path.write_text("\n".join(lines))
    return load_scenario(str(path))


def same_paths(episode: Episode, name: str, folder: Path) -> Episode:
    """The episode's scene with its humans replayed (`type = "replay"`) along the paths they
    walked in its last run: the same positions at every decision instant and straight between
    (a reactive walker's path is straight between its decisions), so the robot meets them
    exactly as it met the reactive ones and only the humans' model differs."""
    scene = episode.scenario
    period = scene.humans[0].decision_period  # type: ignore[attr-defined]
    times = np.arange(round(scene.duration / period) + 1) * period
    rows = []
    for j, walker in enumerate(episode.humans.movers):
        for f, (x, y, _) in enumerate(np.asarray(walker.poses(times))):
            rows.append(f"{f} {j} {x:.17g} 0 {y:.17g} 0 0 0")
    recording = folder / f"{name}.txt"
    recording.write_text("\n".join(rows) + "\n")
    lines = [
        'world = "open"', f"duration = {scene.duration}", 'controller = "snod"', "[[robots]]",
        "start = [-6.0, 0.0]", "heading = 0.0", "goal = [6.0, 0.0]",
    ]  # fmt: skip
    for j in range(len(episode.humans.movers)):
        lines += ["[[humans]]", 'type = "replay"', f'file = "{recording}"', f"pedestrian = {j}",
                  f"frame_rate = {1 / period}"]  # fmt: skip
    path = folder / f"{name}_replayed.toml"
    path.write_text("\n".join(lines))
    return Episode(load_scenario(str(path)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--decision-period", type=float, nargs="+", default=[0.2, 0.1])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cases = {"scripted": Episode(scenario("waypoints", 0.0, folder))}
        for kind in ("social_force", "orca"):
            for p in args.decision_period:
                cases[f"{kind} {p:g} s"] = Episode(scenario(kind, p, folder))
        for p in args.decision_period:  # the group terms' cost (Moussaid et al. 2010)
            cases[f"sf pairs {p:g} s"] = Episode(scenario("social_force", p, folder, True))
        # Each reactive case against the scripts on its own paths (`same_paths`): the robot
        # meets the same people at the same places, so the physics and the controller cost
        # the same and the difference is the human model's alone.
        twins, drift = {}, {}
        for name in list(cases)[1:]:
            first = cases[name].run().positions
            twins[name] = f"{name} replayed"
            cases[twins[name]] = same_paths(cases[name], name.replace(" ", "_"), folder)
            drift[name] = float(np.abs(cases[twins[name]].run().positions - first).max())
        spent = {name: timed(episode.humans) for name, episode in cases.items()}
        best = dict.fromkeys(cases, (math.inf, 0.0))
        # The garbage collector is held off within a run and run between runs (as in
        # bench_perception.py): a pass costs in proportion to everything alive, here a dozen
        # episodes and their histories, and falls on whichever run allocates the most, which
        # a run of one episode in its own process does not pay.
        gc.collect()
        gc.disable()
        for _ in range(args.repeats):
            for name, episode in cases.items():
                spent[name][0] = 0.0
                t0 = time.process_time()
                result = episode.run()
                per = (time.process_time() - t0) / len(result.t) * 1e6
                gc.collect()
                if per < best[name][0]:
                    best[name] = (per, spent[name][0] / len(result.t) * 1e6)
        gc.enable()
    base = best["scripted"][0]
    head = f"{'10 humans':<22} {'us/period':>10} {'ratio':>7} {'humans':>8} {'rest':>8}"
    print(f"{head} {'same paths':>11} {'robot moved':>12}")
    for name, (per, humans) in best.items():
        row = f"{name:<22} {per:>10.0f} {per / base:>7.2f} {humans:>8.0f} {per - humans:>8.0f}"
        if name in twins:  # against the scripts on its own paths; how far the robot's differ
            row += f" {per / best[twins[name]][0]:>11.2f} {drift[name]:>10.1e} m"
        print(row)


def timed(driver) -> list[float]:
    """Wrap the driver's deciding and posing calls (on this instance) to add their CPU time
    [s] to the returned cell."""
    cell = [0.0]
    for name in ("plan", "rows", "row_at"):
        call = getattr(driver, name)

        def wrapper(*args, _call=call, **kwargs):
            t0 = time.process_time()
            try:
                return _call(*args, **kwargs)
            finally:
                cell[0] += time.process_time() - t0

        setattr(driver, name, wrapper)
    return cell


if __name__ == "__main__":
    main()
