"""A campaign folder's summary, written whole: `summary.md`, `summary.json` and the figures
(`plots.FIGURES`, when matplotlib is installed) describe the same rows, always.

`write_summary` computes the groups (`results.summarise`), draws the figures, writes every file
to a temporary beside its path and renames them all at the end (`outputs.OutputSet`): a failure
anywhere (a figure that raises, a full disk, an interrupt) replaces none of them. A figure this
summary does not draw (`ku_sweep.png` without NOD variants, every figure without matplotlib) is
removed after the renames, so no figure from earlier rows sits beside the new summary.

Failed episodes (rows whose status is not "ok") are listed: all of them in `summary.json`
(`failed`: sample, variant, error), the first `FAILED_SHOWN` in `summary.md` with the first
line of their error, and how many more there are.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from snod_mujoco.campaign import plots
from snod_mujoco.campaign.results import (
    MANIFEST,
    made_with,
    made_with_markdown,
    read_manifest,
    read_rows,
    summarise,
    summary_markdown,
)
from snod_mujoco.campaign.store import DamagedManifest
from snod_mujoco.core.errors import OutputError, one_line
from snod_mujoco.io.outputs import OutputSet

SUMMARY_MD, SUMMARY_JSON = "summary.md", "summary.json"
FIELD = "results"  # how errors name these outputs
FAILED_SHOWN = 20  # failed episodes listed in summary.md (summary.json lists every one)


def failed_episodes(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """(sample, variant, error) of every row that did not finish, in row order."""
    return [
        {"sample": r["sample"], "variant": r["variant"], "error": r.get("error") or ""}
        for r in rows
        if r["status"] != "ok"
    ]


def failed_markdown(failed: Sequence[dict[str, Any]]) -> str:
    """The "Failed episodes" list of summary.md: the first FAILED_SHOWN, then a count."""
    lines = [f"Failed episodes ({len(failed)}):", ""]
    for f in failed[:FAILED_SHOWN]:
        first = one_line((f["error"].splitlines() or ["(no error recorded)"])[0])
        lines.append(f"- sample {f['sample']}, variant {f['variant']}: {first}")
    if len(failed) > FAILED_SHOWN:
        lines.append(f"- ... and {len(failed) - FAILED_SHOWN} more ({SUMMARY_JSON} lists all)")
    return "\n".join(lines) + "\n"


def _finite(obj: Any) -> Any:
    """nan and infinities -> None, everywhere in obj (JSON has no nan)."""
    return json.loads(json.dumps(obj), parse_constant=lambda _: None)


_TYPES = {"campaign": str, "variants": list, "skipped": dict}  # the manifest's fields used here


def _manifest(folder: Path) -> dict[str, Any]:
    """The folder's manifest, its fields used here of the right JSON type (`DamagedManifest`,
    one line, for an edited or foreign one: not a traceback)."""
    manifest = read_manifest(folder)
    for key, kind in _TYPES.items():
        value = manifest.get(key, kind())
        if kind is not str and isinstance(value, kind):  # its entries are names too
            entries = value.values() if isinstance(value, dict) else value
            value = next((v for v in entries if not isinstance(v, str)), value)
        if not isinstance(value, kind):
            want = {str: "a string", list: "a list of names", dict: "an object of names"}[kind]
            raise DamagedManifest(
                str(folder / MANIFEST),
                "manifest",
                f"{key}: expected {want}, got {type(value).__name__} {one_line(value, 40)}",
            )
    return manifest


def write_summary(
    folder: str | os.PathLike,
    rows: Sequence[dict[str, Any]] | None = None,
    *,
    name: str | None = None,
    variants: Sequence[str] | None = None,
) -> list[dict]:
    """Write `summary.md`, `summary.json` and the figures into `folder`, together (module
    docstring); rows, name (also the figures' title) and variant order: from the folder's rows
    and manifest unless given. Returns the groups. `OutputError` (field "results") when a file
    cannot be written; whatever a figure raises, with nothing replaced."""
    folder = Path(folder)
    manifest = _manifest(folder)
    rows = read_rows(folder) if rows is None else rows
    name = name or manifest.get("campaign", folder.name)
    variants = manifest.get("variants", []) if variants is None else variants
    groups = summarise(rows, variants)
    made, warning = made_with(rows)  # what made the rows, and whether they disagree
    text = summary_markdown(name, groups)
    # Variants the last run skipped for a missing extra (the manifest's `skipped`), unless
    # an earlier run left rows of them.
    missing = manifest.get("skipped", {})
    skipped = [v for v in missing if v not in {g["variant"] for g in groups}]
    if skipped:
        extras = ", ".join(sorted({missing[v] for v in skipped}))
        text += f"\nSkipped: {', '.join(skipped)} (extra not installed: {extras})\n"
    failed = failed_episodes(rows)
    if failed:
        text += "\n" + failed_markdown(failed)
    text += "\n" + "\n\n".join(made_with_markdown(made, warning))
    summary = {
        "campaign": name,
        "groups": groups,
        "skipped": skipped,
        "failed": failed,
        "made_with": made,
        "version_warning": warning,
    }
    drawn = plots.figures(groups, name) if plots.unavailable() is None else {}
    with OutputSet() as outs:
        outs.write_json(folder / SUMMARY_JSON, FIELD, _finite(summary))
        target = folder / SUMMARY_MD
        try:
            outs.reserve(target, FIELD).write_text(text + "\n", "utf-8")
            for file_name, fig in drawn.items():
                target = folder / file_name
                fig.savefig(outs.reserve(target, FIELD), dpi=plots.DPI, format="png")
        except OSError as err:
            raise OutputError(str(target), FIELD, f"write failed: {err.strerror or err}") from None
    for file_name in plots.FIGURES:
        if file_name not in drawn:
            try:
                (folder / file_name).unlink(missing_ok=True)
            except OSError as err:
                raise OutputError(
                    str(folder / file_name),
                    FIELD,
                    f"cannot remove the figure of earlier rows: {err.strerror or err}",
                ) from None
    return groups
