"""Which campaign runs, and which of its variants: shipped campaigns by name from any directory,
`--variants`, and variants whose extra is missing (navground's peers in a plain install)
skipped with a note and listed in the summary. Real MuJoCo episodes; navground is made
unavailable the way a missing package is (an import that fails)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from snod_mujoco import cli
from snod_mujoco.baselines import missing_extra_message
from snod_mujoco.campaign import campaign_names, campaigns_dir, load_campaign
from snod_mujoco.campaign.results import MANIFEST, read_rows
from snod_mujoco.core.errors import InputError

# A process in which `import navground` fails, as in an install without the `navground` extra.
NO_NAVGROUND = "import sys; sys.modules['navground'] = None\n"
SHORT = """\
family = "head_on"
samples = 3
seed = 3

[base]
duration = 4.0

[[variants]]
name = "snod"
controller = "snod"

[[variants]]
name = "nod"
controller = "nod"
sweep = { nod_Ku = [0.6, 1.2] }

[[variants]]
name = "hl"
controller = "navground_hl"

[[variants]]
name = "orca"
controller = "navground_orca"
"""


@pytest.fixture
def short(tmp_path: Path) -> Path:
    path = tmp_path / "short.toml"
    path.write_text(SHORT)
    return path


def snod_without_navground(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """`snod ARGV` in a process where navground cannot be imported."""
    code = NO_NAVGROUND + f"from snod_mujoco.cli import main\nraise SystemExit(main({argv!r}))\n"
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True,
                          text=True, timeout=300)  # fmt: skip


def test_without_navground_its_variants_are_skipped_and_listed(short, tmp_path) -> None:
    out = tmp_path / "out"
    res = snod_without_navground(["campaign", str(short), "--samples", "1", "--out", str(out),
                                  "--no-progress"], tmp_path)  # fmt: skip
    assert res.returncode == 0, res.stderr
    notes = [line for line in res.stderr.splitlines() if line.startswith("note:")]
    assert notes == [f"note: skipping variants hl, orca: {missing_extra_message()}"]
    assert "the navground extra is not installed: pip install 'snod-mujoco[navground]'" in notes[0]
    folder = out / "short"
    assert {r["variant"] for r in read_rows(folder)} == {"snod", "nod_Ku0.6", "nod_Ku1.2"}
    assert json.loads((folder / MANIFEST).read_text())["skipped"] == {
        "hl": "navground",
        "orca": "navground",
    }
    assert json.loads((folder / "summary.json").read_text())["skipped"] == ["hl", "orca"]
    skipped = "Skipped: hl, orca (extra not installed: navground)"
    assert skipped in (folder / "summary.md").read_text() and skipped in res.stdout
    # Summarised again (here, with navground): the skipped variants are still listed.
    (folder / "summary.md").unlink()
    assert cli.main(["campaign", "summary", str(folder)]) == 0
    assert skipped in (folder / "summary.md").read_text()


def test_a_campaign_of_peers_only_without_navground_is_one_error_line(short, tmp_path) -> None:
    res = snod_without_navground(["campaign", str(short), "--variants", "hl,orca", "--out",
                                  str(tmp_path / "out")], tmp_path)  # fmt: skip
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert res.stderr.startswith(f"error: {short}: --variants: nothing to run: hl, orca cannot "
                                 "run here, the navground extra is not installed")  # fmt: skip
    assert not (tmp_path / "out").exists()


def test_variants_picks_names_and_a_sweeps_table_name(short, tmp_path, capsys) -> None:
    out = tmp_path / "out"
    argv = ["campaign", str(short), "--samples", "2", "--out", str(out), "--no-progress"]
    assert cli.main([*argv, "--variants", "nod,snod"]) == 0
    rows = read_rows(out / "short")
    assert [(r["sample"], r["variant"]) for r in rows] == [
        (0, "nod_Ku0.6"), (0, "nod_Ku1.2"), (0, "snod"),
        (1, "nod_Ku0.6"), (1, "nod_Ku1.2"), (1, "snod"),
    ]  # fmt: skip
    assert all(r["status"] == "ok" for r in rows)
    capsys.readouterr()
    # Another variant later: only its rows are added, the folder's summary has all of them.
    assert cli.main([*argv, "--variants", "nod_Ku0.6"]) == 0  # already done: nothing runs
    assert len(read_rows(out / "short")) == 6
    groups = json.loads((out / "short" / "summary.json").read_text())["groups"]
    assert [g["variant"] for g in groups] == ["snod", "nod_Ku0.6", "nod_Ku1.2"]


@pytest.mark.parametrize("value", ["nod_Ku9", "snod,", "Snod"])
def test_an_unknown_variant_is_one_line_listing_the_valid_names(short, value, tmp_path,
                                                                capsys) -> None:  # fmt: skip
    out = tmp_path / "out"
    assert cli.main(["campaign", str(short), "--variants", value, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--variants" in err
    if value != "snod,":
        assert f"no variant {value!r} in short (valid: snod, nod_Ku0.6, nod_Ku1.2, hl, orca; " \
               "or a sweep's table: nod)" in err  # fmt: skip
    assert not out.exists()


def test_shipped_campaigns_are_found_by_name_from_any_directory(tmp_path, capsys,
                                                                monkeypatch) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sharp_turn").mkdir()  # a results folder of that name (`--out .`) is no file
    assert load_campaign("sharp_turn").source == str(campaigns_dir() / "sharp_turn.toml")
    assert cli.main(["campaign", "export", "sharp_turn", "3"]) == 0
    by_name = capsys.readouterr().out
    assert cli.main(["campaign", "export", str(campaigns_dir() / "sharp_turn.toml"), "3"]) == 0
    assert capsys.readouterr().out == by_name and "sharp_turn" in by_name
    argv = ["campaign", "sharp_turn", "--samples", "1", "--variants", "goal", "--out", "res",
            "--no-progress"]  # fmt: skip
    assert cli.main(argv) == 0
    (row,) = read_rows(tmp_path / "res" / "sharp_turn")
    assert row["variant"] == "goal" and row["status"] == "ok"


@pytest.mark.parametrize("given", ["none.toml", "sub/sharp_turn", "sharp_turn.toml", "nonesuch"])
def test_a_missing_campaign_is_one_line_listing_the_names(given, tmp_path, capsys,
                                                         monkeypatch) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    assert cli.main(["campaign", given, "--out", "res"]) == 2
    err = capsys.readouterr().err
    assert err == (f"error: {given}: campaign: no such file, and no shipped campaign of that "
                   f"name (shipped: {', '.join(campaign_names())})\n")  # fmt: skip
    assert "sharp_turn" in campaign_names() and not (tmp_path / "res").exists()
    with pytest.raises(InputError):
        load_campaign(given)


def test_verify_without_navground_skips_the_peer_rows_instead_of_calling_them_changed(
    short, tmp_path, capsys
) -> None:
    out = tmp_path / "out"
    assert (
        cli.main(["campaign", str(short), "--samples", "1", "--out", str(out), "--no-progress"])
        == 0
    )  # fmt: skip  (with navground: peer rows too)
    capsys.readouterr()
    res = snod_without_navground(["campaign", "verify", str(out / "short"), "--samples", "1"],
                                 tmp_path)  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    assert "all bit-identical" in res.stdout
    assert "not re-run: hl (1 rows), orca (1 rows): the navground extra is not installed" in (
        res.stdout
    )
