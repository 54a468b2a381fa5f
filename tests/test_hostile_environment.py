"""A hostile environment around the `snod` command: an output encoding that cannot write the
user's paths (ASCII), a HOME where Matplotlib cannot keep its cache. The command prints what it
always prints, escaped where it must be (`caf\\xe9.toml`), and no traceback nor library
warning lines."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = """\
family = "head_on"
samples = 1
[base]
duration = 1.0
[[variants]]
name = "goal"
controller = "goal"
"""


def _snod(args: list[str], cwd: Path, **env: str) -> subprocess.CompletedProcess:
    full = {**os.environ, "PYTHONPATH": str(ROOT), **env}
    for name in [k for k, v in env.items() if v == ""]:  # "" : unset it
        del full[name]
    return subprocess.run([sys.executable, "-m", "snod_mujoco", *args], cwd=cwd, env=full,
                          capture_output=True, text=True, encoding="utf-8",
                          timeout=300)  # fmt: skip


ASCII = {"LANG": "C", "LC_ALL": "C", "PYTHONIOENCODING": "ascii"}


@pytest.mark.parametrize(
    ("args", "status", "shown"),
    [
        (["run", "café.toml", "--no-record", "--duration", "0.5"], 3, "caf\\xe9"),
        (["scenario", "check", "café.toml"], 0, "valid scenario 'caf\\xe9'"),
        (
            ["campaign", "cafè_c.toml", "--out", "résultats", "--no-progress"],
            0,
            "results: r\\xe9sultats/caf\\xe8_c",
        ),
        (["run", "no_é.toml", "--no-record"], 2, "error: no_\\xe9.toml: scenario: no such file"),
        (["campaign", "cafè_c.toml", "--workers", "0"], 2, "error: snod campaign: --workers"),
    ],
    ids=["run", "scenario check", "campaign", "missing file", "bad flag"],
)
def test_an_ascii_output_encoding_escapes_paths_instead_of_a_traceback(
    args, status, shown, tmp_path
) -> None:
    (tmp_path / "café.toml").write_text((ROOT / "scenarios" / "head_on.toml").read_text())
    (tmp_path / "cafè_c.toml").write_text(CAMPAIGN)
    res = _snod(args, tmp_path, **ASCII)
    out = res.stdout + res.stderr
    assert "Traceback" not in out and "UnicodeEncodeError" not in out, out
    assert res.returncode == status, out
    assert shown in out, out
    assert all(ord(c) < 128 for c in out)  # what an ASCII terminal can show


def test_a_home_matplotlib_cannot_write_to_gives_no_warning_lines(tmp_path) -> None:
    """HOME is a file (so ~/.config cannot be made, even by root): Matplotlib would log that it
    made a temporary cache folder, twice per process; the command uses its own, quietly, and
    removes it at exit."""
    pytest.importorskip("matplotlib")
    home = tmp_path / "home"
    home.write_text("not a directory")
    (tmp_path / "c.toml").write_text(CAMPAIGN)
    env = {"HOME": str(home), "XDG_CONFIG_HOME": "", "XDG_CACHE_HOME": "", "MPLCONFIGDIR": "",
           "TMPDIR": str(tmp_path)}  # fmt: skip
    for args, figure in (
        (["map", "--grid", "3", "--t-end", "10", "--workers", "1", "--out", "map"],
         tmp_path / "map" / "freqmap.png"),
        (["campaign", "c.toml", "--out", "runs", "--no-progress"],
         tmp_path / "runs" / "c" / "success_collisions.png"),
    ):  # fmt: skip
        res = _snod([*args, "--no-progress"] if args[0] == "map" else args, tmp_path, **env)
        assert res.returncode == 0, res.stderr
        assert figure.stat().st_size > 0
        assert "matplotlib" not in res.stderr.lower() and "mkdir" not in res.stderr, res.stderr
    assert not list(tmp_path.glob("snod-matplotlib-*"))  # removed at exit


def test_a_mujoco_gl_that_mujoco_refuses_is_one_line(tmp_path) -> None:
    """MuJoCo's import raises RuntimeError for an unknown MUJOCO_GL: one line, exit 2."""
    res = _snod(["run", "head_on", "--no-record", "--duration", "0.5"], tmp_path,
                MUJOCO_GL="vulkan")  # fmt: skip
    assert res.returncode == 2 and res.stderr == (
        "error: MUJOCO_GL: environment: 'vulkan' is not a value MuJoCo accepts (egl, osmesa, "
        "glfw, disable; or unset it)\n"
    ), res.stderr
