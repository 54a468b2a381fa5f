"""A campaign's results: the summary statistics of its rows, `summary.md` and `summary.json`.

The rows and their Parquet store are `campaign.store` (its names are re-exported here, where
callers have always found them). The summary also says what made the rows
(`made_with`: their provenance) and warns when they come from different versions.

Statistics: rates with 95 % Wilson score intervals, medians with 95 % percentile-bootstrap
intervals (fixed seed, so a summary is reproducible).
"""

from __future__ import annotations

import json
import math
import os
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from snod_mujoco.campaign.store import (
    COLUMNS,
    MANIFEST,
    ROWS,
    CampaignChanged,
    RowStore,
    base_row,
    episode_row,
    failed_row,
    metrics_columns,
    read_manifest,
    read_rows,
    write_parquet_atomic,
)
from snod_mujoco.events import COLLISION_KINDS
from snod_mujoco.outputs import atomic_path, write_json_atomic
from snod_mujoco.provenance import mismatch, versions_line

__all__ = [
    "COLUMNS", "MANIFEST", "ROWS", "CampaignChanged", "RowStore", "base_row", "bootstrap_median_ci",
    "episode_row", "failed_row", "made_with", "metrics_columns", "read_manifest", "read_rows",
    "row_provenance",
    "summarise", "summary_markdown", "wilson_interval", "write_parquet_atomic", "write_summary",
]  # fmt: skip


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n; (nan, nan) when n = 0."""
    if n == 0:
        return (math.nan, math.nan)
    z = statistics.NormalDist().inv_cdf(0.5 + confidence / 2)
    p, z2 = k / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def bootstrap_median_ci(
    values: Sequence[float], *, n_resamples: int = 2000, confidence: float = 0.95, seed: int = 0
) -> tuple[float, float, float]:
    """(median, low, high): the sample median and its percentile-bootstrap interval, drawn
    from `np.random.default_rng(seed)`; nans when there are no values."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return (math.nan, math.nan, math.nan)
    idx = np.random.default_rng(seed).integers(0, x.size, size=(n_resamples, x.size))
    medians = np.median(x[idx], axis=1)
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(medians, [tail, 100 - tail])
    return (float(np.median(x)), float(low), float(high))


def _rate(flags: Sequence[bool]) -> dict[str, float]:
    k, n = int(sum(flags)), len(flags)
    lo, hi = wilson_interval(k, n)
    return {"k": k, "n": n, "rate": k / n if n else math.nan, "lo": lo, "hi": hi}


def _median(values: Sequence[float]) -> dict[str, float]:
    median, lo, hi = bootstrap_median_ci(values)
    return {"n": len(values), "median": median, "lo": lo, "hi": hi}


def summarise(rows: Sequence[dict[str, Any]], variants: Sequence[str] = ()) -> list[dict]:
    """One group per (family, variant), in the order of `variants` (then first appearance):
    n finished episodes, failed ones, success and collision rates (>= 1 collision of the kind)
    with Wilson intervals, median time to goal over successful episodes and median minimum
    human clearance with bootstrap intervals."""
    order = {name: i for i, name in enumerate(variants)}
    groups: dict[tuple[str, str], list[dict]] = {}
    for row in rows:
        groups.setdefault((row["family"], row["variant"]), []).append(row)
    keys = sorted(groups, key=lambda k: (k[0], order.get(k[1], len(order)), k[1]))
    out = []
    for family, variant in keys:
        members = groups[family, variant]
        ok = [r for r in members if r["status"] == "ok"]
        clear = [r["min_clearance_human"] for r in ok if r["min_clearance_human"] is not None]
        group = {"family": family, "variant": variant, "controller": members[0]["controller"],
                 "controller_params": json.loads(members[0]["controller_params"] or "{}"),
                 "n": len(ok), "failed": len(members) - len(ok),
                 "success": _rate([r["success"] for r in ok])}  # fmt: skip
        for kind in COLLISION_KINDS:
            group[f"collision_{kind}"] = _rate([r[f"collisions_{kind}"] > 0 for r in ok])
        group["time_to_goal"] = _median([r["time_to_goal"] for r in ok if r["success"]])
        group["min_clearance_human"] = _median(clear)
        out.append(group)
    return out


def _pct(r: dict[str, float]) -> str:
    if not r["n"]:
        return "–"
    return f"{100 * r['rate']:.1f}% [{100 * r['lo']:.1f}, {100 * r['hi']:.1f}]"


def _med(m: dict[str, float], digits: int) -> str:
    if not m["n"]:
        return "–"
    return f"{m['median']:.{digits}f} [{m['lo']:.{digits}f}, {m['hi']:.{digits}f}]"


def summary_markdown(name: str, groups: Sequence[dict]) -> str:
    """The summary as Markdown: one table row per (family, variant)."""
    head = [
        f"# Campaign `{name}`",
        "",
        "Rates: fraction of episodes [95% Wilson interval]; collisions: episodes with >= 1 of "
        "the kind. Medians [95% bootstrap interval]: time to goal over successful episodes, "
        "smallest robot-human clearance over all episodes.",
        "",
        "| family | variant | controller | n | failed | success | human coll. | robot coll. "
        "| wall coll. | median time to goal [s] | median min clearance [m] |",
        "|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    lines = [
        f"| {g['family']} | {g['variant']} | {g['controller']} | {g['n']} | {g['failed']} | "
        f"{_pct(g['success'])} | {_pct(g['collision_human'])} | {_pct(g['collision_robot'])} | "
        f"{_pct(g['collision_wall'])} | {_med(g['time_to_goal'], 2)} | "
        f"{_med(g['min_clearance_human'], 3)} |"
        for g in groups
    ]
    return "\n".join(head + lines) + "\n"


def row_provenance(row: dict[str, Any]) -> dict[str, Any] | None:
    """The provenance a row was made with (None for rows written before it was recorded)."""
    text = row.get("provenance")
    return json.loads(text) if text else None


def made_with(rows: Sequence[dict[str, Any]]) -> tuple[list[dict[str, Any]], str | None]:
    """What made `rows`: each distinct provenance with its row count, in first-seen order, and
    a one-line warning when the rows disagree on a version (`provenance.mismatch`), else None."""
    records: dict[str, dict[str, Any]] = {}
    for row in rows:
        text = row.get("provenance") or "null"
        entry = records.setdefault(text, {"provenance": json.loads(text), "rows": 0})
        entry["rows"] += 1
    made = list(records.values())
    diff = mismatch(m["provenance"] for m in made)
    if not diff:
        return made, None
    counts = {}
    for m in made:
        for key in diff:
            value = "unrecorded" if m["provenance"] is None else str(m["provenance"].get(key))
            counts[key, value] = counts.get((key, value), 0) + m["rows"]
    what = "; ".join(
        f"{key} " + ", ".join(f"{v} ({counts[key, v]} rows)" for v in values)
        for key, values in diff.items()
    )
    return made, (
        f"the rows come from different versions: {what}. Their differences may be the "
        "versions', not the variants' (`snod campaign verify` re-runs rows on this install)"
    )


def _made_with_markdown(made: Sequence[dict[str, Any]], warning: str | None) -> list[str]:
    lines = []
    for m in made:
        prov = m["provenance"]
        if prov is None:
            lines.append(f"Made with: versions not recorded ({m['rows']} rows).")
            continue
        commit = prov.get("git_commit")
        where = f" at commit {commit[:12]}{'+dirty' if commit.endswith('+dirty') else ''}"
        lines.append(
            f"Made with: {versions_line(prov)}{where if commit else ''}; {prov.get('platform')}, "
            f"{prov.get('cpu')} ({m['rows']} rows)."
        )
    if warning:
        lines.append(f"**Warning:** {warning}.")
    return lines


def _finite(obj: Any) -> Any:
    """nan and infinities -> None, everywhere in obj (JSON has no nan)."""
    return json.loads(json.dumps(obj), parse_constant=lambda _: None)


def write_summary(
    folder: str | os.PathLike,
    rows: Sequence[dict[str, Any]] | None = None,
    *,
    name: str | None = None,
    variants: Sequence[str] | None = None,
) -> list[dict]:
    """Write `summary.md` and `summary.json` into `folder` (rows, name and variant order: from
    the folder's rows and manifest unless given); returns the groups."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    rows = read_rows(folder) if rows is None else rows
    name = name or manifest.get("campaign", folder.name)
    variants = manifest.get("variants", []) if variants is None else variants
    groups = summarise(rows, variants)
    made, warning = made_with(rows)
    text = summary_markdown(name, groups)
    # Variants the last run skipped for a missing extra (the manifest's `skipped`), unless
    # an earlier run left rows of them.
    missing = manifest.get("skipped", {})
    skipped = [v for v in missing if v not in {g["variant"] for g in groups}]
    if skipped:
        extras = ", ".join(sorted({missing[v] for v in skipped}))
        text += f"\nSkipped: {', '.join(skipped)} (extra not installed: {extras})\n"
    text += "\n" + "\n\n".join(_made_with_markdown(made, warning)) + "\n"
    with atomic_path(folder / "summary.md", "results") as tmp:
        tmp.write_text(text, encoding="utf-8")
    summary = _finite({"campaign": name, "groups": groups, "skipped": skipped,
                       "made_with": made, "version_warning": warning})  # fmt: skip
    write_json_atomic(folder / "summary.json", summary, "results")
    return groups
