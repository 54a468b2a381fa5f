"""Re-run some rows of a results folder on this install and check they come out bit-identical.

    snod campaign verify DIR [--samples K] [--workers N]

For each campaign folder under DIR (a folder with `rows/`, or a folder of them, as for
`snod campaign summary`), the first K samples (default 3) are run again with every variant they
have rows for, exactly as the campaign ran them (`campaign.run.run_task`), and each new row is
compared with the stored one (`diff.compare_rows`: equal metrics but wall time and provenance).
The same scenario, seed and versions give the same numbers; when they do not, the report names
the first difference and the versions that made the rows against this install's, so a user can
tell a new release or another CPU from a bug.

The campaign file is found through the folder's manifest: its own copy of the text (written
since provenance was recorded), else the file it names, else a shipped campaign of that name;
each only if its sha256 is the one the rows were made from.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from snod_mujoco.baselines import missing_extra, missing_extra_message
from snod_mujoco.campaign.diff import VariantDiff, compare_rows
from snod_mujoco.campaign.results import MANIFEST, read_manifest, read_rows, row_provenance
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.provenance import differs_from_here
from snod_mujoco.io.resources import scenarios_dir


@dataclass(frozen=True)
class Verdict:
    """The re-run of one folder's rows.

    Attributes:
        folder: the campaign folder; samples: the sample indexes re-run.
        diffs: per variant, how the new rows compare with the stored ones.
        versions: version keys on which the stored rows' provenance differs from this install
            (key -> (theirs, ours)); {} when they agree or the rows recorded none.
        recorded: whether the stored rows recorded their provenance.
        skipped: variants not re-run because their extra is not installed here (a navground
            peer without navground), each with the number of its rows left unchecked.
    """

    folder: Path
    samples: tuple[int, ...]
    diffs: list[VariantDiff]
    versions: dict[str, tuple[str, str]]
    recorded: bool
    skipped: dict[str, int]

    @property
    def rows(self) -> int:
        return sum(d.pairs for d in self.diffs)

    @property
    def identical(self) -> bool:
        return all(d.identical == d.pairs for d in self.diffs)


def campaign_text(folder: Path, manifest: dict[str, Any]) -> tuple[str, str]:
    """(path, text) of the campaign file the folder's rows were made from (module docstring)."""
    digest = manifest.get("campaign_sha256")
    name = manifest.get("campaign", folder.name)
    tried = []
    if manifest.get("campaign_toml") is not None:
        text = manifest["campaign_toml"]
        if hashlib.sha256(text.encode("utf-8")).hexdigest() == digest:
            return manifest.get("file", f"{name}.toml"), text
        tried.append("the manifest's copy")
    candidates = [Path(manifest["file"])] if manifest.get("file") else []
    candidates.append(scenarios_dir() / "campaigns" / f"{name}.toml")
    for path in candidates:
        if path.is_file():
            data = path.read_bytes()
            if hashlib.sha256(data).hexdigest() == digest:
                return str(path), data.decode("utf-8")
        tried.append(str(path))
    raise InputError(
        str(folder),
        "campaign",
        f"no campaign file with the rows' sha256 {str(digest)[:12]} (tried {', '.join(tried)})",
    )


def verify_folder(folder: str | Path, *, samples: int = 3, workers: int = 1) -> Verdict:
    """Re-run the first `samples` samples of a campaign folder (every variant with a row) and
    compare the rows (module docstring)."""
    from snod_mujoco.campaign.run import TASK_RETRY, Task, run_task
    from snod_mujoco.parallel.loop import open_pool

    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise InputError(str(folder), "DIR", f"has no {MANIFEST}: not a campaign folder")
    manifest = read_manifest(folder)
    file, text = campaign_text(folder, manifest)
    stored = read_rows(folder)
    indexes = tuple(sorted({r["sample"] for r in stored})[:samples])
    chosen = [r for r in stored if r["sample"] in indexes]
    skipped: dict[str, int] = {}
    for row in chosen:  # a peer without navground cannot be re-run here: say so, not "differ"
        if missing_extra(row["controller"]):
            skipped[row["variant"]] = skipped.get(row["variant"], 0) + 1
    chosen = [r for r in chosen if r["variant"] not in skipped]
    tasks = [
        Task(
            file,
            text,
            manifest["campaign_sha256"],
            i,
            tuple(r["variant"] for r in chosen if r["sample"] == i),
        )
        for i in indexes
    ]
    fresh: list[dict[str, Any]] = []

    def sink(task: Task, result: list[dict] | BaseException) -> None:
        if isinstance(result, BaseException):
            raise result
        fresh.extend(result)

    with open_pool("local", workers) as pool:
        pool.run(run_task, tasks, sink, TASK_RETRY)
    theirs = next((row_provenance(r) for r in chosen if r.get("provenance")), None)
    versions = differs_from_here(theirs) if theirs else {}
    diffs = compare_rows(chosen, fresh)
    return Verdict(folder, indexes, diffs, versions, theirs is not None, skipped)


def report(verdict: Verdict) -> str:
    """A few lines a user reads: the count, then each difference and the versions."""
    n = len(verdict.samples)
    head = f"verify {verdict.folder}: {verdict.rows} rows ({n} samples x their variants): "
    same = sum(d.identical for d in verdict.diffs)
    note = ""
    if verdict.skipped:
        names = ", ".join(f"{v} ({n} rows)" for v, n in verdict.skipped.items())
        note = f"\n  not re-run: {names}: {missing_extra_message()}"
    if verdict.identical:
        return head + "all bit-identical" + note
    lines = [head + f"{same} bit-identical, {verdict.rows - same} differ"]
    for d in verdict.diffs:
        for s in d.flipped:
            lines.append(f"  {d.variant} sample {s}: the outcome changed")
        for s, where in d.changed:
            lines.append(f"  {d.variant} sample {s}: same outcome, {where}")
    if verdict.versions:
        what = ", ".join(f"{k} {a} (rows) vs {b} (here)" for k, (a, b) in verdict.versions.items())
        lines.append(f"  the rows were made with other versions: {what}")
    elif verdict.recorded:
        lines.append(
            "  the rows were made with the versions installed here: a change of code, "
            "of CPU, or a bug"
        )
    else:
        lines.append("  the rows recorded no versions: compare with requirements-lock.txt")
    return "\n".join(lines) + note


__all__ = ["Verdict", "campaign_text", "report", "verify_folder"]
