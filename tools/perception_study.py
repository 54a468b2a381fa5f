"""S-NOD under the oracle against S-NOD under the sensed perception, on the shipped families.

    python tools/perception_study.py [FAMILY ...] [--samples N] [--workers N] [--out DIR]

For each family (default: every shipped campaign in scenarios/campaigns/), it writes a campaign
file next to the results, `DIR/<family>.toml`: the shipped campaign's family, seed and family
parameters, with two variants, `snod` (the scenario's perception: the oracle) and
`snod_sensed` (`perception = { type = "sensed" }`: robot.toml's 10 Hz, 360-beam scanner,
features and tracking), runs it with `snod campaign` (--samples of each, default 60), and
prints one line per family and variant: success, human collisions and wall contacts with
their 95 % Wilson intervals, from the campaign's own summary.json. This is how the README's
sensed-perception table was made (issue 22's targets: >= 97 % success, <= 1 % human
collisions on the single-human families; the crowd within 3 points of its oracle figures).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tomllib
from pathlib import Path

from snod_mujoco.io.resources import scenarios_dir
from snod_mujoco.scenario.write import inline, key

VARIANTS = (
    ("snod", 'controller = "snod"'),
    ("snod_sensed", 'controller = "snod"\nperception = { type = "sensed" }'),
)


def campaign_text(family: str) -> str:
    """The study's campaign file for a shipped family (module docstring)."""
    doc = tomllib.loads((scenarios_dir() / "campaigns" / f"{family}.toml").read_text())
    lines = [
        f"description = {inline(f'{family}: S-NOD under the oracle and the sensed perception')}"
    ]
    for k in ("family", "samples", "seed"):
        lines.append(f"{k} = {inline(doc[k])}")
    for table in ("base", "family_params"):
        if table in doc:
            lines.append(f"[{table}]")
            lines += [f"{key(a)} = {inline(b)}" for a, b in doc[table].items()]
    for name, body in VARIANTS:
        lines += ["", "[[variants]]", f'name = "{name}"', body]
    return "\n".join(lines) + "\n"


def main() -> int:
    shipped = sorted(p.stem for p in (scenarios_dir() / "campaigns").glob("*.toml"))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("families", nargs="*", default=shipped)
    ap.add_argument("--samples", type=int, default=60)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("runs/perception_study"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for family in args.families:
        path = args.out / f"{family}.toml"
        path.write_text(campaign_text(family))
        cmd = [sys.executable, "-m", "snod_mujoco", "campaign", str(path), "--samples"]
        cmd += [str(args.samples), "--workers", str(args.workers), "--out", str(args.out)]
        subprocess.run([*cmd, "--no-progress"], check=True, stdout=subprocess.DEVNULL)
        summary = json.loads((args.out / family / "summary.json").read_text())
        for group in summary["groups"]:
            print(_line(family, group))
    return 0


def _line(family: str, group: dict) -> str:
    """One variant's rates [%] with their 95 % Wilson intervals."""

    def rate(name: str) -> str:
        r = group[name]
        return f"{100 * r['rate']:5.1f} [{100 * r['lo']:.1f}, {100 * r['hi']:.1f}]"

    cells = [
        f"{k.split('_')[-1]} {rate(k)}" for k in ("success", "collision_human", "collision_wall")
    ]
    return f"{family:13s} {group['variant']:12s} n={group['n']:>4}  " + "  ".join(cells)


if __name__ == "__main__":
    raise SystemExit(main())
