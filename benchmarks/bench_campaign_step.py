"""Campaign episodes per second at the campaigns' physics step and at a coarser one, beside
navground's rate on the same samples.

    python benchmarks/bench_campaign_step.py [--step S] [--samples N] [--repeats R] [--families a,b]

For each family (default: every shipped campaign), the first N samples (default 6) x the
variants S-NOD, the best NOD (Ku 0.4) and goal-only run in one process in a plain loop (every
variant on the sample's world, `Episode.load`, no rows or files), once at `CAMPAIGN_TIMESTEP`
(2 ms) and once at `--step` (default 5 ms: what a coarser step would buy; docs/design.md says
why campaigns keep 2 ms); then navground's HL runs the same
samples (`baselines.run_peer`, kinematic, 10 Hz). Configurations alternate in rounds and the
fastest repeat of each counts (noise only adds time). Prints episodes/s per family and overall,
the speed-up of `--step` over the campaigns' step and navground's rate as a multiple of ours
(at the campaigns' step).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from snod_mujoco.baselines import navground_available, run_peer
from snod_mujoco.campaign import load_campaign, sample
from snod_mujoco.campaign.sampling import CAMPAIGN_TIMESTEP
from snod_mujoco.io.resources import scenarios_dir
from snod_mujoco.scenario.controller_tables import set_fields
from snod_mujoco.sim import Episode

VARIANTS = (("snod", {}), ("nod", {"Ku": 0.4}), ("goal", {}))


def scenarios(family: str, n: int, step: float) -> list:
    """The first n samples of a shipped campaign x VARIANTS, at physics step `step` [s]."""
    campaign = load_campaign(scenarios_dir() / "campaigns" / f"{family}.toml")
    out = []
    for i in range(n):
        s = sample(campaign, i).scenario
        s = dataclasses.replace(s, physics=dataclasses.replace(s.physics, timestep=step))
        for controller, params in VARIANTS:
            cp = set_fields(s.controller_params, controller, params)
            out.append(dataclasses.replace(s, controller=controller, controller_params=cp))
    return out


def run_ours(batch: list) -> float:
    """Seconds to run `batch` back to back on one reused world."""
    start, episode = time.perf_counter(), None
    for s in batch:
        episode = Episode(s) if episode is None else episode.load(s)
        episode.run()
    return time.perf_counter() - start


def run_navground(batch: list) -> float:
    start = time.perf_counter()
    for s in batch[:: len(VARIANTS)]:  # one peer run per sample
        run_peer(s, "navground_hl")
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--step", type=float, default=0.005, help="[s] the coarser step")
    p.add_argument("--samples", type=int, default=6)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--families", default=None, help="comma-separated (default: all shipped)")
    args = p.parse_args()
    shipped = sorted(f.stem for f in Path(scenarios_dir() / "campaigns").glob("*.toml"))
    families = args.families.split(",") if args.families else shipped
    print(f"campaign step {CAMPAIGN_TIMESTEP * 1e3:g} ms vs {args.step * 1e3:g} ms; "
          f"{args.samples} samples x {len(VARIANTS)} variants per family; "
          f"fastest of {args.repeats}")  # fmt: skip
    print(f"{'family':14s} {'campaign':>10s} {'--step':>10s} {'speed-up':>9s} "
          f"{'navground ep/s':>15s} {'navground/ours':>15s}")  # fmt: skip
    totals = {"fine": 0.0, "step": 0.0, "ng": 0.0, "n": 0, "n_ng": 0}
    for family in families:
        fine = scenarios(family, args.samples, CAMPAIGN_TIMESTEP)
        coarse = scenarios(family, args.samples, args.step)
        best = {"fine": float("inf"), "step": float("inf"), "ng": float("inf")}
        run_ours(fine[:1]), navground_available() and run_navground(coarse[:1])  # warm: imports
        for _ in range(args.repeats):
            best["fine"] = min(best["fine"], run_ours(fine))
            best["step"] = min(best["step"], run_ours(coarse))
            if navground_available():
                best["ng"] = min(best["ng"], run_navground(fine))
        n, n_ng = len(fine), args.samples
        ng = n_ng / best["ng"] if navground_available() else float("nan")
        ours = n / best["fine"]
        print(f"{family:14s} {ours:10.2f} {n / best['step']:10.2f} "
              f"{best['fine'] / best['step']:8.2f}x {ng:15.1f} {ng / ours:14.0f}x")  # fmt: skip
        for key in ("fine", "step", "ng"):
            totals[key] += best[key]
        totals["n"] += n
        totals["n_ng"] += n_ng
    ours_fine, ours = totals["n"] / totals["fine"], totals["n"] / totals["step"]
    ng = totals["n_ng"] / totals["ng"] if navground_available() else float("nan")
    print(f"{'all':14s} {ours_fine:10.2f} {ours:10.2f} {ours / ours_fine:8.2f}x {ng:15.1f} "
          f"{ng / ours_fine:14.0f}x")  # fmt: skip


if __name__ == "__main__":
    main()
