"""A damaged results folder: one line naming the damaged file (exit 2) for `summary` and
`verify`, and a resumed campaign that moves the damage aside (never deleting it), redoes only
the rows it held, and ends with every row. Real campaigns, real Parquet, real processes."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from snod_mujoco.campaign import load_campaign
from snod_mujoco.campaign import run as crun
from snod_mujoco.campaign.store import MANIFEST, QUARANTINE, ROWS, read_rows

TINY = """\
family = "head_on"
samples = 3
seed = 5

[base]
duration = 20.0

[[variants]]
name = "snod"
controller = "snod"

[[variants]]
name = "goal"
controller = "goal"
"""


def _key_rows(rows: list[dict]) -> dict:
    out = {}
    for r in rows:
        metrics = json.loads(r["metrics_json"])
        metrics.pop("wall_time")
        out[r["sample"], r["variant"]] = metrics
    return out


@pytest.fixture(scope="module")
def made(tmp_path_factory) -> tuple[Path, Path]:
    """A finished tiny campaign: (campaign file, results folder); two parts, kept apart."""
    base = tmp_path_factory.mktemp("damaged")
    path = base / "tiny.toml"
    path.write_text(TINY)
    campaign = load_campaign(path)
    out = base / "out"
    crun.run_campaign(campaign, out_dir=out, progress=False, samples=2)  # part 1: samples 0-1
    folder = crun.run_campaign(campaign, out_dir=out, progress=False)  # compacted: one part
    return path, folder


def _garbage(part: Path) -> None:
    part.write_bytes(b"\x00garbage, not Parquet\xff" * 50)


def _truncated(part: Path) -> None:
    part.write_bytes(part.read_bytes()[: part.stat().st_size // 2])


def _empty(part: Path) -> None:
    part.write_bytes(b"")


def _foreign(part: Path) -> None:
    pq.write_table(pa.table({"a": [1, 2], "b": ["x", "y"]}), part)


def _wrong_type(part: Path) -> None:
    table = pq.read_table(part)
    column = pa.array([str(v) for v in table.column("sample").to_pylist()])
    pq.write_table(table.set_column(table.schema.get_field_index("sample"), "sample", column), part)


DAMAGE = {"garbage": _garbage, "truncated": _truncated, "empty": _empty, "foreign": _foreign,
          "wrong_type": _wrong_type}  # fmt: skip


def _snod(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snod_mujoco", *argv], capture_output=True,
                          text=True, timeout=300)  # fmt: skip


@pytest.mark.parametrize("kind", [*DAMAGE, "extra_part"])
def test_a_damaged_part_is_one_line_then_resume_moves_it_aside_and_redoes_its_rows(
    made, tmp_path, kind
) -> None:
    path, original = made
    reference = _key_rows(read_rows(original))
    folder = tmp_path / "out" / original.name
    shutil.copytree(original, folder)
    (part,) = sorted((folder / ROWS).glob("part-*.parquet"))
    if kind == "extra_part":
        part = part.with_name("part-99999999999999999999-1-00001.parquet")
        _garbage(part)
    else:
        DAMAGE[kind](part)
    damaged_bytes = part.read_bytes()

    for argv in (["campaign", "summary", str(folder)], ["campaign", "verify", str(folder)]):
        res = _snod(*argv)
        assert res.returncode == 2, res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {part}: rows: "), res.stderr
        assert "Traceback" not in res.stderr

    res = _snod("campaign", str(path), "--out", str(tmp_path / "out"), "--no-progress")
    assert res.returncode == 0, res.stderr
    moved = folder / ROWS / QUARANTINE / part.name
    assert moved.read_bytes() == damaged_bytes  # moved aside, never deleted
    notes = [line for line in res.stderr.splitlines() if line.startswith("note:")]
    assert len(notes) == 1 and str(part) in notes[0] and str(moved) in notes[0], res.stderr
    assert _key_rows(read_rows(folder)) == reference  # every row back, and the same


def test_a_damaged_manifest_is_one_line_and_resume_writes_it_anew(made, tmp_path) -> None:
    path, original = made
    folder = tmp_path / "out" / original.name
    shutil.copytree(original, folder)
    (folder / MANIFEST).write_text("{ not json")
    res = _snod("campaign", "summary", str(folder))
    assert res.returncode == 2 and res.stderr.startswith(f"error: {folder / MANIFEST}: manifest:")
    res = _snod("campaign", str(path), "--out", str(tmp_path / "out"), "--no-progress")
    assert res.returncode == 0, res.stderr
    assert (folder / ROWS / QUARANTINE / MANIFEST).read_text() == "{ not json"
    assert json.loads((folder / MANIFEST).read_text())["campaign"] == "tiny"
    assert len(read_rows(folder)) == 6


@pytest.mark.parametrize(
    ("manifest", "what"),
    [
        ({"campaign": 5}, "campaign: expected a string, got int 5"),
        ({"variants": "snod"}, "variants: expected a list of names, got str snod"),
        ({"variants": ["snod", 1]}, "variants: expected a list of names, got int 1"),
        ({"skipped": ["navground_hl"]}, "skipped: expected an object of names, got list"),
        ({"skipped": {"navground_hl": 3}}, "skipped: expected an object of names, got int 3"),
    ],
)
def test_a_manifest_with_fields_of_the_wrong_type_is_one_line(made, manifest, what, tmp_path):
    """Valid JSON, wrong types (an edit by hand, another tool's file): `snod campaign summary`
    names the field in one line, exit 2 (it raised IndexError or TypeError)."""
    folder = tmp_path / made[1].name
    shutil.copytree(made[1], folder)
    (folder / MANIFEST).write_text(json.dumps({**json.loads((folder / MANIFEST).read_text()),
                                               **manifest}))  # fmt: skip
    res = _snod("campaign", "summary", str(folder))
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert res.stderr.startswith(f"error: {folder / MANIFEST}: manifest: {what}"), res.stderr
    assert res.stderr.count("\n") == 1
