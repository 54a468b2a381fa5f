"""Campaign throughput: the runner's backends against the same episodes run back to back.

    python benchmarks/bench_campaign.py [CAMPAIGN] [--samples N] [--repeats R] [--no-ray]

Runs the first N samples (default 40) x every variant of a campaign (default the shipped
`sharp_turn`, 8 variants) in one process, side by side:
  (a) baseline: the same episodes in a plain loop, one sample after the other, every variant on
      the sample's world (`Episode.load`), no rows, no files;
  (b) `run_campaign(workers=1)` (in this process: rows, Parquet, summary);
  (c) `run_campaign(workers=2)`, local process pool, started with spawn (the default) and fork;
  (d) `run_campaign(backend="ray", workers=2)` on a local Ray instance, timed with its start
      (`ray.init`) and without (the instance started and its workers warmed beforehand).
Prints episodes/s and the ratios: 2 workers vs 1 (target >= 1.8x on a 2-core machine), the
per-episode overhead of (b) over (a) (target <= 10 %), Ray vs local. With `--repeats` > 1 the
configurations run in rounds (a, b, c, ..., a, b, c, ...) and the fastest repeat of each counts
(noise only adds time). Results go to a temporary folder.
"""

from __future__ import annotations

import argparse
import gc
import logging
import math
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from snod_mujoco.baselines import is_peer, run_peer
from snod_mujoco.campaign import load_campaign, sample
from snod_mujoco.campaign.results import read_rows
from snod_mujoco.campaign.run import run_campaign
from snod_mujoco.sim import Episode


def baseline(campaign, n: int) -> None:
    """The campaign's episodes in a plain loop: sample, then every variant on its world (a peer
    planner's in navground, as the runner does: `baselines.run_peer`)."""
    episode = None
    for index in range(n):
        drawn = sample(campaign, index)
        for variant in campaign.variants:
            scenario = variant.apply(drawn.scenario)
            if is_peer(scenario.controller):
                run_peer(scenario, scenario.controller)
                continue
            episode = Episode(scenario) if episode is None else episode.load(scenario)
            episode.run()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("campaign", nargs="?", default="sharp_turn")
    p.add_argument("--samples", type=int, default=40)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--no-ray", action="store_true", help="skip the Ray backend")
    args = p.parse_args()
    campaign = load_campaign(args.campaign)
    n = min(args.samples, campaign.samples)
    episodes = n * len(campaign.variants)
    tmp = Path(tempfile.mkdtemp(prefix="bench_campaign_"))

    def campaign_run(**kw: object) -> float:
        t0 = time.perf_counter()
        folder = run_campaign(campaign, out_dir=tmp, samples=n, fresh=True, progress=False, **kw)
        elapsed = time.perf_counter() - t0
        assert len(read_rows(folder)) == episodes
        return elapsed

    def plain() -> float:
        t0 = time.perf_counter()
        baseline(campaign, n)
        return time.perf_counter() - t0

    def ray_warm() -> float:
        import ray

        ray.init(num_cpus=2, include_dashboard=False, logging_level=logging.ERROR,
                 log_to_driver=False, _system_config={"worker_niceness": 0})  # fmt: skip
        try:  # a first small run starts the workers and loads the campaign: then time
            run_campaign(campaign, out_dir=tmp / "warm", samples=2, fresh=True, progress=False,
                         workers=2, backend="ray")  # fmt: skip
            return campaign_run(workers=2, backend="ray")
        finally:
            ray.shutdown()

    configs: dict[str, tuple[str, Callable[[], float]]] = {
        "a": ("(a) baseline loop, 1 process", plain),
        "b": ("(b) local, 1 worker (in process)", lambda: campaign_run(workers=1)),
        "c": ("(c) local, 2 workers (spawn)", lambda: campaign_run(workers=2)),
        "c_fork": ("(c) local, 2 workers (fork)",
                   lambda: campaign_run(workers=2, start_method="fork")),
    }  # fmt: skip
    if not args.no_ray:
        configs["d"] = ("(d) Ray, 2 workers (incl. ray.init)",
                        lambda: campaign_run(workers=2, backend="ray"))  # fmt: skip
        configs["d_warm"] = ("(d) Ray, 2 workers (instance warm)", ray_warm)
    print(f"{campaign.name}: {n} samples x {len(campaign.variants)} variants = {episodes} episodes")
    times = dict.fromkeys(configs, math.inf)
    for _ in range(args.repeats):  # rounds: the machine's load changes over time
        for key, (_, fn) in configs.items():
            gc.collect()
            times[key] = min(times[key], fn())
    for key, t in times.items():
        print(f"{configs[key][0]:38s} {t:7.2f} s  {episodes / t:7.2f} episodes/s")
    print(f"2 workers vs 1 (spawn):  {times['b'] / times['c']:.2f}x   (target >= 1.8x)")
    print(f"2 workers vs 1 (fork):   {times['b'] / times['c_fork']:.2f}x")
    overhead = (times["b"] - times["a"]) / episodes
    print(f"(b) over (a): {100 * (times['b'] / times['a'] - 1):+.1f}% "
          f"({1e3 * overhead:+.2f} ms per episode; target <= 10%)")  # fmt: skip
    if "d" in times:
        print(f"Ray vs local, 2 workers: {times['c'] / times['d']:.2f}x with ray.init, "
              f"{times['c'] / times['d_warm']:.2f}x with the instance warm")  # fmt: skip
    print(f"load average after: {os.getloadavg()[0]:.2f} (other work on the machine skews this)")
    navground_side_by_side()


def navground_side_by_side() -> None:
    """navground 0.7 (optional) and snod-mujoco on the same 5-agent 20 s crossing
    (`bench_navground.py`, which says what differs)."""
    from bench_navground import AGENTS, DURATION, navground_rate, snod_rate

    try:
        ng = navground_rate(20)
    except ImportError:
        print("navground: not installed (pip install navground), comparison skipped")
        return
    ours = snod_rate(10, "snod")
    print(
        f"{AGENTS} agents, {DURATION:.0f} s crossing: navground HL {ng:.1f} episodes/s, "
        f"snod-mujoco S-NOD {ours:.2f} episodes/s ({ng / ours:.0f}x; bench_navground.py)"
    )


if __name__ == "__main__":
    main()
