"""The command line as a new user meets it: --version, help with defaults, exit statuses a
script can test, a closed pipe, the seed, the table's legend, progress only on a terminal."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from snod_mujoco import __version__, cli
from snod_mujoco.cli.run import FAILURE_STATUS
from snod_mujoco.core.errors import install_hint
from snod_mujoco.parallel.progress import terminal_progress

SNOD = [sys.executable, "-m", "snod_mujoco"]


def test_version_prints_the_package_version(capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        cli.main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"snod {__version__}"


def test_help_starts_with_what_the_tool_does_for_a_user(capsys) -> None:
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = capsys.readouterr().out
    description = " ".join(text.split("\n\n")[1].split())  # after the usage lines
    assert description.startswith("Robots that decide how to pass people: S-NOD")
    for command in ("snod run", "snod compare", "snod campaign", "snod figures"):
        assert f"`{command}`" in description
    assert "argparse" not in text  # the developer's note stays in the module docstring
    assert "argparse front end" in cli.__doc__


def test_install_hints_name_the_wheel_and_nothing_says_only_pip_install_e() -> None:
    hint = install_hint("figures")
    assert hint.startswith("pip install 'snod-mujoco[figures]'")
    package = Path(cli.__file__).parent
    offenders = [str(p.relative_to(package)) for p in package.rglob("*.py")
                 if "pip install -e" in p.read_text() and p.name != "errors.py"]  # fmt: skip
    assert offenders == []  # every hint goes through errors.install_hint


def test_run_help_shows_the_defaults_and_what_the_seed_does(capsys) -> None:
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert "(default: sharp_turn)" in text
    assert "default: runs/<scenario>_<controller>_seed<seed>.rrd" in text
    assert "30 s for sharp_turn" in text
    assert "changes nothing unless the scenario sets controller_params.noise > 0" in text
    assert "3 FAILURE" in text and "relative to the working directory" in text


def test_exit_status_is_0_on_success_and_3_on_failure(capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert FAILURE_STATUS == 3
    assert cli.main(["run", "head_on", "--no-record"]) == 0
    assert "SUCCESS" in capsys.readouterr().out
    assert cli.main(["run", "head_on", "--controller", "goal", "--no-record"]) == FAILURE_STATUS
    out = capsys.readouterr().out
    assert "FAILURE" in out and "collisions (contact onsets)" in out  # the legend
    assert not (tmp_path / "runs").exists()


def test_the_seed_used_is_printed_with_whether_it_matters(capsys) -> None:
    cli.main(["run", "empty", "--no-record", "--duration", "0.5", "--seed", "4"])
    out = capsys.readouterr().out
    assert "seed:    4 (changes nothing here: controller_params.noise = 0)" in out


def test_a_closed_pipe_ends_quietly_with_141() -> None:
    # The reader is gone before the first line is written: every print meets a closed pipe.
    proc = subprocess.Popen([*SNOD, "run", "empty", "--no-record", "--duration", "0.5"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    proc.stdout.close()
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 141
    assert err == b""  # no BrokenPipeError traceback, no "Exception ignored" line


def _on_a_terminal(args: list[str]) -> tuple[int, str, str]:
    """Run `snod ARGS` with stderr on a pseudo-terminal; (status, stdout, what the terminal got)."""
    master, slave = os.openpty()
    proc = subprocess.Popen([*SNOD, *args], stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the process closed its end
            break
        if not chunk:
            break
        seen += chunk
    os.close(master)
    out, _ = proc.communicate(timeout=120)
    return proc.returncode, out.decode(), seen.decode()


def test_compare_shows_progress_on_a_terminal_and_is_quiet_when_piped() -> None:
    code, out, tty = _on_a_terminal(["compare", "empty"])
    assert code == 0 and out.count("empty") == 3
    assert "\rcompare: 0/3 runs (0%)" in tty and "compare: 3/3 runs (100%)" in tty
    piped = subprocess.run([*SNOD, "compare", "empty"], capture_output=True, text=True, check=True)
    assert piped.stderr == "" and piped.stdout == out


def test_terminal_progress_counts_on_a_terminal_and_is_none_elsewhere(tmp_path: Path) -> None:
    master, slave = os.openpty()
    with open(slave, "w", closefd=True) as tty:
        tick = terminal_progress("figures", "figures", stream=tty)
        assert tick is not None
        for done in range(4):
            tick(done, 3)
            time.sleep(0.21)  # a terminal line is rewritten at most every 0.2 s
    text = os.read(master, 65536).decode()
    os.close(master)
    assert "\rfigures: 0/3 figures (0%)" in text and "figures: 3/3 figures (100%)" in text
    with open(tmp_path / "log.txt", "w") as file:
        assert terminal_progress("figures", "figures", stream=file) is None


def test_a_video_without_its_encoder_is_one_clear_line_and_exit_2(tmp_path: Path) -> None:
    # A process in which imageio-ffmpeg cannot be imported, as without the `video` extra.
    code = (
        "import sys; sys.modules['imageio_ffmpeg'] = None\n"
        "from snod_mujoco.cli import main\n"
        "raise SystemExit(main(['run', 'empty', '--no-record', '--video', 'v.mp4']))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)  # fmt: skip
    assert res.returncode == 2 and res.stdout == ""
    # The wheel's command, and (this test runs from a checkout) the checkout's, pinned.
    hint = "pip install 'snod-mujoco[video]' (in a checkout: pip install -e '.[video]' -c "
    hint += "requirements-lock.txt)"
    assert install_hint("video") == hint
    assert res.stderr == f"error: v.mp4: --video: writing .mp4 needs imageio-ffmpeg: {hint}\n"
    assert list(tmp_path.iterdir()) == []


def test_times_in_the_expectation_verdict_print_rounded() -> None:
    from snod_mujoco.scenario.expect import Expectation, check

    robot = {"name": "robot0", "reached_goal": True, "time_to_goal": 20.200000000000003,
             "min_clearance_human": 1.0, "collisions": {"human": 0, "robot": 0, "wall": 0},
             "spikes": {"directions": []}}  # fmt: skip
    problems = check({"success": True, "robots": [robot]}, Expectation(max_time_to_goal=20.0))
    assert problems == ["robot0: time to goal 20.20 s, expected <= 20.0"]
