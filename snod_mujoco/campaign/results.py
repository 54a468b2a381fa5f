"""A campaign's results: one row per (sample, variant), a Parquet store that survives a kill,
and the summary statistics.

Folder layout (`<out>/<campaign>/`):

    manifest.json      campaign name, file, sha256 of its bytes, variants (written first)
    rows/part-*.parquet  batches of rows, each written atomically (temporary file + os.replace)
    summary.md, summary.json

A row is a flat dict (`episode_row`, `failed_row`): the (sample, variant) key, the campaign's
identity, the run's metrics flattened (`metrics_columns`: per-robot values summed, or min/max;
every other scalar of the metrics JSON outside `robots`, nested keys dotted), the full metrics
JSON as `metrics_json`, and every drawn parameter as `param.<name>`. `read_rows` returns them
sorted by (sample, variant); a row written twice (a kill during compaction) is kept once.

Statistics: rates with 95 % Wilson score intervals, medians with 95 % percentile-bootstrap
intervals (fixed seed, so a summary is reproducible).
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from snod_mujoco.errors import InputError
from snod_mujoco.events import COLLISION_KINDS
from snod_mujoco.outputs import atomic_path, write_json_atomic

ROWS = "rows"
MANIFEST = "manifest.json"

# Fixed columns and their Arrow types; `param.<name>` columns follow, typed by their values.
COLUMNS: dict[str, pa.DataType] = {
    "campaign": pa.string(), "family": pa.string(), "campaign_sha256": pa.string(),
    "sample": pa.int64(), "variant": pa.string(), "controller": pa.string(),
    "variant_params": pa.string(), "controller_params": pa.string(),
    "status": pa.string(), "error": pa.string(),
    "seed": pa.int64(), "success": pa.bool_(), "sim_time": pa.float64(), "steps": pa.int64(),
    "wall_time": pa.float64(), "n_robots": pa.int64(), "all_reached": pa.bool_(),
    "time_to_goal": pa.float64(), "path_length": pa.float64(),
    "min_clearance_human": pa.float64(),
    **{f"collisions_{kind}": pa.int64() for kind in COLLISION_KINDS},
    "spikes_up": pa.int64(), "spikes_down": pa.int64(), "first_spike_time": pa.float64(),
    "metrics_json": pa.string(),
}  # fmt: skip


class CampaignChanged(InputError):
    """The results in a folder were written from another version of the campaign file."""


def metrics_columns(metrics: dict[str, Any]) -> dict[str, Any]:
    """The scalar columns of one run's metrics JSON: totals over robots, the slowest robot's
    time to goal (None unless every robot reached its goal), the smallest clearance."""
    robots = metrics["robots"]
    times = [r["time_to_goal"] for r in robots]
    clear = [r["min_clearance_human"] for r in robots if r["min_clearance_human"] is not None]
    spikes = [t for r in robots for t in r["spikes"]["times"]]
    return {
        "seed": int(metrics["seed"]),
        "success": bool(metrics["success"]),
        "sim_time": float(metrics["sim_time"]),
        "steps": int(metrics["steps"]),
        "wall_time": float(metrics["wall_time"]),
        "n_robots": len(robots),
        "all_reached": all(r["reached_goal"] for r in robots),
        "time_to_goal": max(times) if None not in times else None,
        "path_length": float(sum(r["path_length"] for r in robots)),
        "min_clearance_human": min(clear) if clear else None,
        **{
            f"collisions_{kind}": sum(r["collisions"][kind] for r in robots)
            for kind in COLLISION_KINDS
        },
        "spikes_up": sum(r["spikes"]["up"] for r in robots),
        "spikes_down": sum(r["spikes"]["down"] for r in robots),
        "first_spike_time": min(spikes) if spikes else None,
        "metrics_json": json.dumps(metrics),
    }


def _scalars(obj: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Every scalar of a JSON object outside `robots`, nested keys dotted; numbers as floats."""
    out: dict[str, Any] = {}
    for k, v in obj.items():
        if isinstance(v, dict):
            out.update(_scalars(v, f"{prefix}{k}."))
        elif k != "robots" and not isinstance(v, list):
            out[prefix + k] = _scalar(v)
    return out


def _scalar(value: Any) -> Any:
    """A value as a column value: bool, float, str, None, or JSON text for anything else."""
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int | float | np.integer | np.floating):
        return float(value)
    return json.dumps(value, default=float)


def base_row(identity: dict[str, Any], params: dict[str, Any] | None) -> dict[str, Any]:
    """A row with its key and identity columns set, metrics empty (None)."""
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(identity)
    for name, value in (params or {}).items():
        row[f"param.{name}"] = _scalar(value)
    return row


def episode_row(identity: dict[str, Any], params: dict, metrics: dict) -> dict[str, Any]:
    """The row of a finished episode (`identity`: campaign, family, campaign_sha256, sample,
    variant, controller, variant_params, controller_params)."""
    row = base_row(identity, params)
    row.update({k: v for k, v in _scalars(metrics).items() if k not in COLUMNS})
    row.update(metrics_columns(metrics), status="ok", error=None)
    return row


def failed_row(identity: dict[str, Any], params: dict | None, error: BaseException) -> dict:
    """The row of a (sample, variant) whose run raised, after its retries."""
    row = base_row(identity, params)
    row.update(status="failed", error=f"{type(error).__name__}: {error}")
    return row


def _table(rows: Sequence[dict[str, Any]]) -> pa.Table:
    names = list(COLUMNS) + sorted({k for r in rows for k in r if k not in COLUMNS})
    fields = []
    for name in names:
        dtype = COLUMNS.get(name)
        if dtype is None:  # a param or further metric: typed by its first value
            first = next((r[name] for r in rows if r.get(name) is not None), 0.0)
            dtype = {bool: pa.bool_(), str: pa.string()}.get(type(first), pa.float64())
        fields.append(pa.field(name, dtype))
    schema = pa.schema(fields)
    return pa.Table.from_pylist([{n: r.get(n) for n in names} for r in rows], schema=schema)


def write_parquet_atomic(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    """Write rows to a Parquet file that a reader sees whole or not at all (`OutputError`,
    field "results", when it cannot be written: a full disk)."""
    with atomic_path(path, "results") as tmp:
        pq.write_table(_table(rows), tmp)


def _parts(folder: Path) -> list[Path]:
    return sorted((folder / ROWS).glob("part-*.parquet"))


def read_rows(folder: str | os.PathLike) -> list[dict[str, Any]]:
    """Every row under `folder/rows/`, each (sample, variant) once, sorted by (sample, variant)."""
    attempts = 5  # a part may vanish under us (another run compacting): list again
    while True:
        rows: dict[tuple[int, str], dict[str, Any]] = {}
        try:
            for part in _parts(Path(folder)):
                for row in pq.read_table(part).to_pylist():
                    rows.setdefault((row["sample"], row["variant"]), row)
            return [rows[key] for key in sorted(rows)]
        except FileNotFoundError:
            attempts -= 1
            if not attempts:
                raise


class RowStore:
    """The rows of one campaign folder: which keys are done, and buffered atomic writes.

    `RowStore.open` checks the folder against the campaign (its sha256): results of another
    version of the file are refused (`InputError`, field `campaign`) unless `fresh`, which deletes
    them first. Rows are written every `batch_rows` rows or `flush_s` seconds and on `close()`,
    which also compacts the parts into one file.
    """

    def __init__(self, folder: Path, done: set, batch_rows: int, flush_s: float) -> None:
        self.folder = folder
        self.batch_rows = batch_rows
        self.flush_s = flush_s
        self.done = done  # (sample, variant) keys with a row
        self._buffer: list[dict[str, Any]] = []
        self._last = time.monotonic()
        self._seq = 0

    @classmethod
    def open(
        cls,
        folder: str | os.PathLike,
        manifest: dict[str, Any],
        *,
        fresh: bool = False,
        batch_rows: int = 64,
        flush_s: float = 10.0,
    ) -> RowStore:
        """The store of `folder` for the campaign that `manifest` describes (name, file,
        campaign_sha256, variants)."""
        folder = Path(folder)
        (folder / ROWS).mkdir(parents=True, exist_ok=True)
        for pattern in (".*.tmp", ".*.partial.parquet"):  # left by a kill during a write
            for stale in (folder / ROWS).glob(pattern):
                stale.unlink(missing_ok=True)
        if fresh:
            for old in [*_parts(folder), folder / MANIFEST, *folder.glob("summary.*")]:
                old.unlink(missing_ok=True)
        digest = manifest["campaign_sha256"]
        path = folder / MANIFEST
        old = json.loads(path.read_text()) if path.exists() else {}
        rows = read_rows(folder)
        digests = {old.get("campaign_sha256", digest)} | {r["campaign_sha256"] for r in rows}
        if digests != {digest}:
            raise CampaignChanged(
                manifest["file"],
                "campaign",
                f"changed since the results in {folder} were written (their sha256 "
                f"{sorted(digests - {digest})[0][:12]}, now {digest[:12]})",
            )
        write_json_atomic(path, manifest)
        done = {(r["sample"], r["variant"]) for r in rows}
        return cls(folder, done, batch_rows, flush_s)

    def add(self, rows: Iterable[dict[str, Any]]) -> None:
        """Buffer finished rows; write a part when the batch is full or `flush_s` has passed."""
        for row in rows:
            self._buffer.append(row)
            self.done.add((row["sample"], row["variant"]))
        full = len(self._buffer) >= self.batch_rows
        if full or time.monotonic() - self._last >= self.flush_s:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows as one new part (atomically)."""
        self._last = time.monotonic()
        if not self._buffer:
            return
        self._seq += 1
        name = f"part-{time.time_ns():020d}-{os.getpid()}-{self._seq:05d}.parquet"
        write_parquet_atomic(self.folder / ROWS / name, self._buffer)
        self._buffer = []

    def close(self, compact: bool = True) -> None:
        """Flush, then (when `compact`) merge the parts into one file."""
        self.flush()
        parts = _parts(self.folder)
        if compact and len(parts) > 1:
            merged = self.folder / ROWS / f"part-{time.time_ns():020d}-{os.getpid()}-all.parquet"
            write_parquet_atomic(merged, read_rows(self.folder))
            for part in parts:  # a kill here leaves duplicates, which read_rows drops
                part.unlink()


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
    manifest_path = folder / MANIFEST
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    rows = read_rows(folder) if rows is None else rows
    name = name or manifest.get("campaign", folder.name)
    variants = manifest.get("variants", []) if variants is None else variants
    groups = summarise(rows, variants)
    text = summary_markdown(name, groups)
    # Variants the last run skipped for a missing extra (the manifest's `skipped`), unless
    # an earlier run left rows of them.
    missing = manifest.get("skipped", {})
    skipped = [v for v in missing if v not in {g["variant"] for g in groups}]
    if skipped:
        extras = ", ".join(sorted({missing[v] for v in skipped}))
        text += f"\nSkipped: {', '.join(skipped)} (extra not installed: {extras})\n"
    with atomic_path(folder / "summary.md", "results") as tmp:
        tmp.write_text(text, encoding="utf-8")
    summary = _finite({"campaign": name, "groups": groups, "skipped": skipped})
    write_json_atomic(folder / "summary.json", summary, "results")
    return groups
