"""What the sensed perception costs: a control period under `sensed` against under `oracle`.

    python benchmarks/bench_perception.py [SCENARIO ...] [--repeats N]

For each scenario (default: `corridor` (one robot), `crossing` (one robot), `team_agree`
(three robots)), under S-NOD, it runs `Episode.run` with the scenario's own perception (the
oracle) and with `[perception] type = "sensed"` (robot.toml's scanner: 10 Hz, 360 beams, so a
scan every period, features and tracking; the metrics' tracking audit included, as every run
has it), back to back in one process, and prints the fastest run of each, their ratio (issue
22's bar: <= 1.30) and, from the sensed runs, the time per robot and period of each stage:
the scan (`Scanner.scan`), the features (`scan_features`), the tracker (`Tracker.update`), and
the rest of `perceive`.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import time
from collections import defaultdict

from snod_mujoco.perception import scan_features as features_module
from snod_mujoco.perception import sensed as sensed_module
from snod_mujoco.perception.sensed import SensedParams
from snod_mujoco.perception.tracking import Tracker
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.world.scan import Scanner


def _timed(spent: dict[str, float], key: str, fn):
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            spent[key] += time.perf_counter() - start

    return wrapper


def stages(episode: Episode) -> dict[str, float]:
    """[us] per robot and period of each stage of one sensed run (wrapped timers: slower
    than the plain run by the wrappers' own cost, a few us)."""
    spent: dict[str, float] = defaultdict(float)
    saved = (Scanner.scan, sensed_module.scan_features, Tracker.update, episode.perception)
    Scanner.scan = _timed(spent, "scan", Scanner.scan)
    sensed_module.scan_features = _timed(spent, "features", features_module.scan_features)
    Tracker.update = _timed(spent, "tracker", Tracker.update)
    perception = episode.perception
    perception.perceive = _timed(spent, "perceive", perception.perceive)
    try:
        episode.run()
    finally:
        Scanner.scan, sensed_module.scan_features, Tracker.update = saved[:3]
        del perception.perceive
    n = episode.k * episode.scene.n_robots
    spent["perceive"] -= spent["features"] + spent["tracker"]
    return {k: v / n * 1e6 for k, v in spent.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["corridor", "crossing", "team_agree"])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    head = ("scenario", "robots", "oracle [ms]", "sensed [ms]", "ratio")
    parts = ("scan", "features", "tracker", "perceive")
    print(
        f"{head[0]:12s} {head[1]:>6s} {head[2]:>12s} {head[3]:>12s} {head[4]:>6s}  "
        + "  ".join(f"{p + ' [us]':>13s}" for p in parts)
    )
    for name in args.scenarios:
        scenario = load_scenario(name)
        oracle = Episode(scenario, "snod")
        sensed = Episode(dataclasses.replace(scenario, perception=SensedParams()), "snod")
        oracle.run(), sensed.run()  # warm
        plain, scanned = [], []
        gc.disable()
        for _ in range(args.repeats):
            for episode, times in ((oracle, plain), (sensed, scanned)):
                start = time.perf_counter()
                episode.run()
                times.append(time.perf_counter() - start)
            gc.collect()
        gc.enable()
        per = stages(sensed)
        a, b = min(plain), min(scanned)
        print(
            f"{name:12s} {scenario_robots(scenario):6d} {a * 1e3:12.1f} {b * 1e3:12.1f} "
            f"{b / a:6.3f}  " + "  ".join(f"{per[p]:13.1f}" for p in parts)
        )


def scenario_robots(scenario) -> int:
    return len(scenario.robots)


if __name__ == "__main__":
    main()
