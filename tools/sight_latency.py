"""Decision latency after first sight, per variant, from a campaign's results folder.

    python tools/sight_latency.py DIR [--against VARIANT]

For every variant of the campaign in DIR (`snod campaign ... --out`; its rows), over the
episodes run under a perception that scans (`perception = { type = "sensed" }`: their metrics
carry `tracking`): success with its 95 % Wilson interval, and each robot's `sight_to_decision`
[s] (sim/tracking_audit.py: from the first human's first visibility to the robot's first decision
event after it): its median with a 95 % bootstrap interval (scipy.stats.bootstrap, fixed seed),
and the share of robots that saw someone and never decided. With `--against VARIANT`, a second
table pairs every variant's robots with VARIANT's on the same samples where both decided:
how often VARIANT decided earlier, later or in the same control period, the mean difference
[s], and a two-sided sign test (scipy.stats.binomtest) over the pairs that differ. The
blind-corner study of issue 22 (S-NOD against the NOD Ku sweep) is these tables on the
`blind_corner` family.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy import stats

from snod_mujoco.campaign.results import read_rows


def _wilson(k: int, n: int) -> str:
    if not n:
        return "-"
    ci = stats.binomtest(k, n).proportion_ci(method="wilson")
    return f"{100 * k / n:.1f} [{100 * ci.low:.1f}, {100 * ci.high:.1f}]"


def _median(values: list[float]) -> str:
    if len(values) < 2:
        return "-" if not values else f"{values[0]:.2f}"
    res = stats.bootstrap((np.asarray(values),), np.median, random_state=0, n_resamples=2000)
    lo, hi = res.confidence_interval
    return f"{np.median(values):.2f} [{lo:.2f}, {hi:.2f}]"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--against", default=None)
    args = ap.parse_args()
    per_sample: dict[tuple[str, int, int], float] = {}
    ok: dict[str, list[bool]] = defaultdict(list)
    latency: dict[str, list[float]] = defaultdict(list)
    silent: dict[str, list[bool]] = defaultdict(list)
    for row in read_rows(args.folder):
        if row["status"] != "ok":
            continue
        metrics = json.loads(row["metrics_json"])
        robots = metrics["robots"]
        if not robots or "tracking" not in robots[0]:
            continue
        v = row["variant"]
        ok[v].append(bool(metrics["success"]))
        for i, r in enumerate(robots):
            tr = r["tracking"]
            if tr["first_sight"] is None:
                continue
            if tr["sight_to_decision"] is None:
                silent[v].append(True)
            else:
                silent[v].append(False)
                latency[v].append(tr["sight_to_decision"])
                per_sample[(v, int(row["sample"]), i)] = tr["sight_to_decision"]
    print("| variant | n | success | sight to decision, median [s] | saw and never decided |")
    print("|---|--:|--:|--:|--:|")
    for v in sorted(ok):
        quiet = silent[v]
        share = f"{100 * sum(quiet) / len(quiet):.1f} %" if quiet else "-"
        print(
            f"| {v} | {len(ok[v])} | {_wilson(sum(ok[v]), len(ok[v]))} | {_median(latency[v])} "
            f"| {share} |"
        )
    if args.against:
        _paired(per_sample, args.against, sorted(ok))
    return 0


def _paired(per_sample: dict, ref: str, variants: list[str]) -> None:
    """`ref` against every other variant on the robots where both decided (module docstring)."""
    print(f"\n| {ref} against | pairs | earlier | same period | later | mean difference [s] | p |")
    print("|---|--:|--:|--:|--:|--:|--:|")
    for v in variants:
        if v == ref:
            continue
        d = [
            t - per_sample[(v, s, i)]
            for (w, s, i), t in per_sample.items()
            if w == ref and (v, s, i) in per_sample
        ]
        earlier = sum(x < -1e-9 for x in d)
        later = sum(x > 1e-9 for x in d)
        p = stats.binomtest(earlier, earlier + later).pvalue if earlier + later else 1.0
        mean = f"{np.mean(d):+.2f}" if d else "-"
        same = len(d) - earlier - later
        print(f"| {v} | {len(d)} | {earlier} | {same} | {later} | {mean} | {p:.2g} |")


if __name__ == "__main__":
    raise SystemExit(main())
