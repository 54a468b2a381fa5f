"""Every output says what made it: versions, commit and machine (issue: numbers anyone can
reproduce). Real runs, real recordings, real Parquet; only the recorded versions of one part are
rewritten by hand, to make a folder whose rows come from two MuJoCo releases."""

from __future__ import annotations

import json
import platform
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pyarrow.parquet as pq
import pytest
import scipy
from PIL import Image

import snod_mujoco
from snod_mujoco import cli
from snod_mujoco.campaign import load_campaign
from snod_mujoco.campaign import run as crun
from snod_mujoco.campaign.results import ROWS, made_with, read_rows
from snod_mujoco.core.provenance import mismatch, provenance
from snod_mujoco.maps.output import read_map_provenance
from snod_mujoco.recording import read_properties

REPO = Path(__file__).resolve().parent.parent
TINY = """\
family = "head_on"
samples = 2
seed = 3

[base]
duration = 20.0

[[variants]]
name = "snod"
controller = "snod"
"""


def _expected_versions(prov: dict) -> None:
    """`prov` names the versions this process really runs (not a copy of some run's output)."""
    assert prov["snod_mujoco"] == snod_mujoco.__version__
    assert prov["mujoco"] == mujoco.__version__
    assert prov["numpy"] == np.__version__
    assert prov["scipy"] == scipy.__version__
    assert prov["python"] == platform.python_version()
    assert prov["platform"] == platform.platform() and prov["machine"] == platform.machine()


def test_provenance_names_the_running_versions_and_the_checkout_commit() -> None:
    prov = provenance()
    _expected_versions(prov)
    if (REPO / ".git").exists():
        head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()  # fmt: skip
        assert prov["git_commit"] in (head, f"{head}+dirty")


def test_mismatch_reports_only_the_keys_that_differ() -> None:
    a = provenance()
    b = {**a, "mujoco": "9.9.9", "platform": "elsewhere"}  # the platform string is not a key
    assert mismatch([a, a]) == {}
    assert mismatch([a, b, a]) == {"mujoco": [a["mujoco"], "9.9.9"]}
    assert mismatch([a, None])["mujoco"] == [a["mujoco"], "unrecorded"]


def test_metrics_json_and_recording_properties_carry_the_provenance(tmp_path, capsys) -> None:
    rrd, metrics = tmp_path / "r.rrd", tmp_path / "m.json"
    argv = ["run", "empty", "--duration", "2", "--save", str(rrd), "--metrics", str(metrics)]
    assert cli.main(argv) in (0, 3)
    _expected_versions(json.loads(metrics.read_text())["provenance"])
    props = read_properties(rrd)["provenance"]
    _expected_versions(props)
    assert props["rerun_sdk"] == __import__("rerun").__version__


def test_a_map_file_and_figure_carry_the_provenance(tmp_path) -> None:
    argv = ["map", "--grid", "4", "--t-end", "100", "--dt", "0.5", "--workers", "1",
            "--out", str(tmp_path), "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    _expected_versions(read_map_provenance(tmp_path / "freqmap.parquet"))
    text = Image.open(tmp_path / "freqmap.png").text
    _expected_versions(json.loads(text["Comment"]))
    assert f"mujoco {mujoco.__version__}" in text["Software"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    base = tmp_path_factory.mktemp("prov")
    path = base / "tiny.toml"
    path.write_text(TINY)
    return crun.run_campaign(load_campaign(path), out_dir=base / "out", progress=False)


def test_rows_manifest_and_summary_carry_the_provenance(folder) -> None:
    rows = read_rows(folder)
    assert len(rows) == 2
    for row in rows:
        _expected_versions(json.loads(row["provenance"]))
    _expected_versions(json.loads((folder / "manifest.json").read_text())["provenance"])
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["version_warning"] is None
    assert [m["rows"] for m in summary["made_with"]] == [2]
    assert f"mujoco {mujoco.__version__}" in (folder / "summary.md").read_text()


def test_summary_warns_when_rows_come_from_different_versions(folder, tmp_path) -> None:
    import shutil

    mixed = tmp_path / "mixed"
    shutil.copytree(folder, mixed)
    part = next((mixed / ROWS).glob("part-*.parquet"))
    table = pq.read_table(part)
    rows = table.to_pylist()
    other = {**json.loads(rows[1]["provenance"]), "mujoco": "0.0.1"}
    rows[1]["provenance"] = json.dumps(other)  # row 1 as if made by another MuJoCo release
    pq.write_table(type(table).from_pylist(rows, schema=table.schema), part)
    _, warning = made_with(read_rows(mixed))
    assert warning and "mujoco" in warning and "0.0.1 (1 rows)" in warning
    res = subprocess.run([sys.executable, "-m", "snod_mujoco", "campaign", "summary", str(mixed)],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr
    warn = [line for line in res.stderr.splitlines() if line.startswith("warning:")]
    assert len(warn) == 1 and "different versions" in warn[0] and "0.0.1" in warn[0]
    assert "**Warning:**" in (mixed / "summary.md").read_text()
    assert json.loads((mixed / "summary.json").read_text())["version_warning"] == warning
