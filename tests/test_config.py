"""Scenario files: every shipped one loads; every kind of bad input is one clear line, exit 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from snod_mujoco import cli
from snod_mujoco.core.errors import InputError
from snod_mujoco.scenario.load import load_scenario, scenario_names

GOOD = """
description = "one robot, no humans"
world = "open"
duration = 5.0
[physics]
timestep = 0.002
control_period = 0.02
[[robots]]
start = [0.0, 0.0]
heading = 0.0
goal = [3.0, 0.0]
"""


def test_every_shipped_scenario_loads_with_a_description() -> None:
    names = scenario_names()
    for required in ("sharp_turn", "team_agree", "team_disagree", "head_on", "crossing",
                     "overtaking", "corridor", "empty"):  # fmt: skip
        assert required in names
    for name in names:
        sc = load_scenario(name)
        assert sc.description and "\n" not in sc.description
        assert sc.duration > 0 and sc.robots


def test_a_minimal_file_loads_with_defaults(tmp_path: Path) -> None:
    path = tmp_path / "mini.toml"
    path.write_text(GOOD)
    sc = load_scenario(str(path))
    assert sc.name == "mini" and sc.physics.substeps == 10
    assert sc.robots[0].goal == (3.0, 0.0)
    assert sc.controller == "snod" and sc.humans == ()


BAD = {
    "unknown_field": ("bogus = 1\n" + GOOD, "bogus", "unknown field"),
    "unknown_robot_field": (GOOD + "\nbogus = 1\n", "robots[0].bogus", "unknown field"),
    "unknown_nested_field": (
        GOOD.replace("timestep = 0.002", "timestep = 0.002\nsubsteps = 3"),
        "physics.substeps",
        "unknown field",
    ),
    "wrong_type": (GOOD.replace("duration = 5.0", 'duration = "long"'), "duration", "number"),
    "negative_timestep": (
        GOOD.replace("timestep = 0.002", "timestep = -0.002"),
        "physics.timestep",
        "out of range",
    ),
    "period_not_multiple": (
        GOOD.replace("control_period = 0.02", "control_period = 0.005"),
        "physics.control_period",
        "whole multiple",
    ),
    "missing_goal": (GOOD.replace("goal = [3.0, 0.0]", ""), "robots[0].goal", "missing"),
    "malformed": (GOOD.replace("[3.0, 0.0]", "[3.0, 0.0"), "toml", "malformed"),
    "unknown_world": (GOOD.replace('"open"', '"moon"'), "world", "unknown world"),
    "bad_goal_arity": (GOOD.replace("[3.0, 0.0]", "[3.0]"), "robots[0].goal", "2 numbers"),
    "bad_param_range": (
        GOOD + "\n[controller_params]\ntau_z = 0.0\n",
        "controller_params.tau_z",
        "out of range",
    ),
    "bad_human_type": (
        GOOD + '\n[[humans]]\ntype = "ghost"\n',
        "humans[0].type",
        "not one of",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_file_is_one_line_exit_2_and_writes_nothing(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, field, what = BAD[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    metrics, rrd = tmp_path / "out" / "m.json", tmp_path / "out" / "r.rrd"
    code = cli.main(["run", str(path), "--metrics", str(metrics), "--save", str(rrd)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {path}: {field}: "), lines[0]
    assert what in lines[0]
    assert not (tmp_path / "out").exists()


def test_unknown_scenario_name_lists_the_valid_ones() -> None:
    with pytest.raises(InputError) as info:
        load_scenario("no_such_scenario")
    assert info.value.field == "scenario" and "sharp_turn" in info.value.what


def test_cli_bad_input_has_no_traceback_in_a_real_process(tmp_path: Path) -> None:
    path = tmp_path / "x.toml"
    path.write_text(GOOD + "\nbogus = 1\n")
    proc = subprocess.run(
        [sys.executable, "-m", "snod_mujoco", "run", str(path), "--no-record"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--controller", "bogus"],
        ["run", "--seed", "x"],
        ["run", "--duration", "-1", "--no-record"],
        ["run", "no_such_scenario"],
        ["run", "head_on", "--save", "out.txt"],
        ["run", "head_on", "--metrics", "out.csv", "--no-record"],
        [],
    ],
)
def test_bad_command_line_is_one_line_and_exit_2(
    argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        raise SystemExit(cli.main(argv))
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ")
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_snod_list_prints_every_scenario_with_its_description(capsys) -> None:
    assert cli.main(["list"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == scenario_names()
    for line, name in zip(lines, scenario_names(), strict=True):
        assert load_scenario(name).description in line
