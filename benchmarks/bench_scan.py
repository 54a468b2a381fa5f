"""What a range scan costs: a control period with each robot's 2-D lidar scan, against without.

    python benchmarks/bench_scan.py [SCENARIO ...] [--beams N] [--repeats N]

For each scenario (default: `corridor` and `team_agree`, under S-NOD) it runs `Episode.run`
twice per repeat, in the same process and back to back: as it is (the oracle perception), and
with an observer that casts every robot's scan (`world.scan.Scanner`, robot.toml `[scan]`, here
`--beams` rays over 360 deg, 10 Hz: every period of a 10 Hz controller). It prints the fastest
run of each and their ratio (issue 22's bar, with tracking added: <= 1.30), and the scan's own
time per call [us]. The scan is computed and dropped: what the sensed perception does with it
is benchmarks/bench_perception.py's.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import time

from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode
from snod_mujoco.world.scan import Scanner


class ScanEveryPeriod:
    """Observer: each robot's scan, every period it is due (and the time it took)."""

    reads = ()

    def __init__(self, beams: int) -> None:
        self.beams, self.spent, self.calls = beams, 0.0, 0

    def start(self, episode: Episode) -> None:
        self.scanner = Scanner.of_scene(episode.scene, seed=0)
        self.scanner.params = [
            dataclasses.replace(p, beams=self.beams, fov=360.0) for p in self.scanner.params
        ]

    def step(self, episode: Episode, info: object) -> None:
        t = episode.scene.data.time
        if self.scanner.due(t):
            start = time.perf_counter()
            self.scanner.scan(t)
            self.spent += time.perf_counter() - start
            self.calls += 1

    def close(self, episode: Episode) -> None:
        pass


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["corridor", "team_agree"])
    ap.add_argument("--beams", type=int, default=360)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    head = ("scenario", "oracle [ms]", "+ scan [ms]", "ratio", "scan [us]")
    print(f"{head[0]:14s} {head[1]:>12s} {head[2]:>12s} {head[3]:>6s} {head[4]:>10s}")
    for name in args.scenarios:
        episode = Episode(load_scenario(name), "snod")
        episode.run()  # warm
        plain, scanned, per_scan = [], [], []
        gc.disable()
        for _ in range(args.repeats):
            start = time.perf_counter()
            episode.run()
            plain.append(time.perf_counter() - start)
            scan = ScanEveryPeriod(args.beams)
            start = time.perf_counter()
            episode.run(observers=[scan])
            scanned.append(time.perf_counter() - start)
            per_scan.append(scan.spent / max(scan.calls, 1))
            gc.collect()
        gc.enable()
        a, b = min(plain), min(scanned)
        print(
            f"{name:14s} {a * 1e3:12.1f} {b * 1e3:12.1f} {b / a:6.3f} {min(per_scan) * 1e6:10.1f}"
        )


if __name__ == "__main__":
    main()
