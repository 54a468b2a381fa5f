"""The scenario reference (docs/scenarios.md) and `snod scenario check`: complete, up to date,
and the resolved scenario it prints is the scenario the loader builds."""

from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path

import pytest

from snod_mujoco import cli
from snod_mujoco.control import controller_class, controller_fields
from snod_mujoco.core.fields import field_doc
from snod_mujoco.humans import mover_class, mover_names
from snod_mujoco.scenario.controller_tables import owners
from snod_mujoco.scenario.load import Scenario, load_scenario, parse_scenario, scenario_names
from snod_mujoco.scenario.reference import init_fields, reference, tables, top_level_defaults
from snod_mujoco.scenario.reference_text import (
    DOC,
    EXAMPLE,
    FOLDED_TABLES,
    SCENARIO_DERIVED,
    SCENARIO_TABLES,
    TOP_LEVEL,
)
from snod_mujoco.scenario.write import scenario_toml

DOC_FILE = Path(__file__).resolve().parents[1] / "docs" / "scenarios.md"
REGENERATE = "python -m snod_mujoco.scenario.reference docs/scenarios.md"


def test_the_committed_reference_is_the_generated_one() -> None:
    assert DOC_FILE.read_text(encoding="utf-8") == reference(), f"stale: run `{REGENERATE}`"


@pytest.mark.parametrize("cls", sorted({t[2] for t in tables()}, key=lambda c: c.__name__))
def test_every_field_of_every_table_is_described_and_listed(cls: type) -> None:
    names = [f.name for f in init_fields(cls)]
    # Each field is described once: where it is declared (`param(doc=...)`), in its mover
    # type's own `field_doc`, or in DOC.
    declared = {f.name: field_doc(f) for f in init_fields(cls) if field_doc(f) is not None}
    own = getattr(cls, "field_doc", None) or {}
    listed = DOC.get(cls.__name__, {})
    described = [*declared, *own, *listed]
    assert sorted(described) == sorted(names), "one description per field, no other"
    assert all(m for _, m in [*declared.values(), *own.values(), *listed.values()])
    # Each field is a row of its table's section in the document.
    text = reference()
    for heading, _, table_cls, _ in tables():
        if table_cls is not cls:
            continue
        section = text.split(f"## {heading} ")[1].split("\n## ")[0]
        rows = re.findall(r"^\| `(\w+)` \|", section, flags=re.M)
        assert rows == names


def test_the_top_level_keys_and_tables_are_every_scenario_field() -> None:
    fields = {f.name for f in dataclasses.fields(Scenario)}
    assert set(TOP_LEVEL) | set(SCENARIO_DERIVED) | set(SCENARIO_TABLES) == fields
    assert set(FOLDED_TABLES.values()) <= fields
    # Defaults are the loader's own, and they are in the document.
    defaults = top_level_defaults()
    assert defaults == {"description": "", "seed": 0, "controller": "snod"}
    assert "| `seed` | integer | - | `0` |" in reference()
    every_table = {t[2] for t in tables()}
    movers = {mover_class(n) for n in mover_names()}
    assert movers <= every_table and len(every_table) == len(tables())
    assert not {c.__name__ for c in movers} & set(DOC)  # a mover type documents its own fields
    # Every controller's own parameters have their section, and so does every field they use.
    own = {controller_class(n).Params for n in owners()}
    assert own <= every_table
    documented = {f.name for table in every_table for f in init_fields(table)}
    for name in ("snod", "nod", "goal"):
        assert set(controller_fields(controller_class(name))) <= documented


def test_units_and_the_fields_a_newcomer_had_to_guess() -> None:
    text = reference()
    assert "| `heading` | number | rad | required |" in text  # robots: radians
    assert "| `speeds` | array of numbers | m/s |" in text and "one speed per segment" in text
    assert "| `turns` | array of [number, number] | s, rad |" in text
    assert "| `turn_rate` | number | rad/s | `3.0` |" in text
    assert '`"corridor"`, `"open"`' in text  # the valid worlds, with world
    assert "| `noise` | number | sqrt(s) | `0.0` |" in text
    assert "(the default)\n  every seed gives the same run" in text


def test_the_example_is_a_valid_scenario_using_every_table(tmp_path: Path) -> None:
    doc = tomllib.loads(EXAMPLE)
    s = parse_scenario(doc, "example.toml", "example")
    assert {type(h).name for h in s.humans} == set(mover_names())
    assert s.description and s.controller_params.opinion.noise > 0 and s.humans[1].turns
    assert s.controller_params.own(controller_class("nod")).Ku == 0.6
    assert set(doc) == (set(TOP_LEVEL) | set(SCENARIO_TABLES) | set(FOLDED_TABLES)) - {"network"}
    assert EXAMPLE.strip() in reference()


@pytest.mark.parametrize("name", scenario_names())
def test_the_resolved_scenario_loads_back_into_the_same_scenario(name: str) -> None:
    s = load_scenario(name)
    back = parse_scenario(tomllib.loads(scenario_toml(s)), s.source, s.name)
    assert back == s and back.expect == s.expect
    # Every field of every table is written out, defaults included.
    doc = tomllib.loads(scenario_toml(s))
    assert set(doc["controller_params"]) == set(controller_fields(controller_class(s.controller)))
    others = {n: set(controller_fields(controller_class(n))) for n in owners() if n != s.controller}
    assert {n: set(t) for n, t in doc["controllers"].items()} == {
        n: {f.name for f in init_fields(controller_class(n).Params)} for n in others
    }


def test_scenario_check_prints_the_resolved_scenario(tmp_path: Path, capsys) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(EXAMPLE)
    assert cli.main(["scenario", "check", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"# {path}: valid scenario 'mine'")
    assert parse_scenario(tomllib.loads(out), str(path), "mine") == load_scenario(str(path))
    assert "turn_rate = 3.0" in out and "[network]" in out  # defaults are printed too


def test_scenario_check_warns_of_degrees_and_says_when_the_seed_is_unused(
    tmp_path: Path, capsys
) -> None:
    path = tmp_path / "deg.toml"
    robot = "[[robots]]\nstart = [0.0, 0.0]\nheading = 90\ngoal = [5.0, 0.0]\n"
    path.write_text(f'world = "open"\nduration = 5.0\n{robot}')
    assert cli.main(["scenario", "check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "# warning: robots[0].heading: 90 rad is more than a full turn" in out
    assert "90 degrees would be 1.5708" in out
    assert "# note: seed 0 changes nothing: controller_params.noise = 0" in out


def test_scenario_check_of_a_bad_file_is_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(EXAMPLE.replace("speeds = [1.0, 1.0]", "speeds = [1.0]"))
    assert cli.main(["scenario", "check", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and "humans[0].speeds" in captured.err
