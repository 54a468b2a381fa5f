"""Hostile input: a corpus of malformed scenario files over every field of every table, the
checks of a scenario as a whole (docs/design.md, input validation), hostile campaign files,
and hostile command-line arguments. Every case is one line `error: <file>: <field>: ...` and
exit status 2, or a valid scenario (that then runs without a traceback); never a traceback,
a hang or a silent exit 0.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import pytest
from conftest import toml_text

from snod_mujoco import cli
from snod_mujoco.campaign import load_campaign
from snod_mujoco.control import NetworkParams, controller_class, controller_fields
from snod_mujoco.core import limits
from snod_mujoco.core.errors import InputError, SnodError
from snod_mujoco.humans.scripts import ConstantVelocityWalker, WaypointWalker
from snod_mujoco.perception.scan_features import FeatureParams
from snod_mujoco.perception.sensed import ScanSettings, SensedParams
from snod_mujoco.perception.tracking import TrackerParams
from snod_mujoco.scenario.expect import Expectation
from snod_mujoco.scenario.load import Physics, RobotPlacement, load_scenario, scenario_notes
from snod_mujoco.sim import Episode

GOOD = {
    "description": "hostile-input base",
    "world": "open",
    "duration": 1.0,
    "robots": [{"start": [0.0, 0.0], "heading": 0.0, "goal": [6.0, 0.0]}],
    "humans": [
        {"type": "waypoints", "start": [6.0, 0.4], "waypoints": [[3.0, 0.4]], "speeds": [1.0]},
        {"type": "walker", "start": [6.0, -3.0], "heading": 2.0, "turns": [[0.5, 1.0]]},
    ],
    "expect": {"snod": {"max_spikes": 3}},
}
# Values of every type TOML has, and the numbers that broke the loader before.
HOSTILE = [
    "text", "", True, [], {}, [[[1.0]]], {"a": {"b": 1}},
    math.nan, math.inf, -math.inf, 10**400, -(10**400), 2**63, -1, 0, 5e-324, 1e308, -1e308,
]  # fmt: skip


def _names_of(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.init]


# Each table of a scenario file, where it sits in GOOD, and its field names: GOOD's controller
# is S-NOD, whose `[controller_params]` holds its own fields and its components'.
TABLES = [
    ("physics", _names_of(Physics)),
    ("controller_params", list(controller_fields(controller_class("snod")))),
    ("controllers.nod", _names_of(controller_class("nod").Params)),
    ("network", _names_of(NetworkParams)),
    ("robots[0]", _names_of(RobotPlacement)),
    ("humans[0]", _names_of(WaypointWalker)),
    ("humans[1]", _names_of(ConstantVelocityWalker)),
    ("expect.snod", _names_of(Expectation)),
]
# The sensed perception's tables, on GOOD with `[perception] type = "sensed"` (its own tables
# `features` and `tracking` are hostile values in the first table's cases too).
SENSED = {**GOOD, "perception": {"type": "sensed"}}
SENSED_TABLES = [
    ("perception", _names_of(SensedParams)),
    ("perception.features", _names_of(FeatureParams)),
    ("perception.tracking", _names_of(TrackerParams)),
    ("perception.scan", _names_of(ScanSettings)),
]
TOP = ["description", "world", "duration", "seed", "controller", "physics", "controller_params",
       "controllers", "network", "robots", "humans", "expect"]  # fmt: skip


def _table(doc: dict, where: str) -> dict:
    node: dict = doc
    for part in where.split("."):
        name, _, index = part.partition("[")
        node = node.setdefault(name, {})
        if index:
            node = node[int(index[:-1])]
    return node


def corpus() -> list[tuple[str, dict, str]]:
    """(case id, document, the dotted field an error must name or lie under)."""
    cases = []
    bases = [(GOOD, w, f) for w, f in TABLES] + [(SENSED, w, f) for w, f in SENSED_TABLES]
    for base, where, fields in bases:
        names = list(fields)
        if where.startswith("humans"):
            names.append("type")
        for name in names:
            for k, value in enumerate(HOSTILE):
                doc = copy.deepcopy(base)
                _table(doc, where)[name] = value
                cases.append((f"{where}.{name}-{k}", doc, f"{where}.{name}"))
    for name in TOP:
        for k, value in enumerate(HOSTILE):
            doc = copy.deepcopy(GOOD)
            doc[name] = value
            cases.append((f"{name}-{k}", doc, name))
    for base, where, _ in bases:  # an unknown field in every table
        doc = copy.deepcopy(base)
        _table(doc, where)["no_such_field\n"] = 1.0
        cases.append((f"{where}.unknown", doc, f"{where}.no_such_field\n"))
    return cases


CORPUS = corpus()


def _one_line(err: BaseException) -> str:
    text = str(err)
    assert "\n" not in text and "\r" not in text and len(text) < 2000, text[:300]
    return text


def _names(err: InputError, where: str) -> bool:
    """The error names the field that was changed, or a field of the same table whose check
    involves it (z_off must be below z_on; a control period, whole timesteps)."""
    field = err.field
    if field == where or field.startswith((f"{where}.", f"{where}[")):
        return True
    table, _, name = where.rpartition(".")
    words = {name, name.replace("_", " ")}
    return field.startswith(table) and any(w in err.what for w in words)


def test_the_corpus_covers_every_field_of_every_table() -> None:
    fields = sum(len(names) for _, names in TABLES)
    assert fields > 50 and len(CORPUS) >= (fields + len(TOP)) * len(HOSTILE) > 1000


def test_every_malformed_file_is_one_located_line_or_a_scenario_that_runs(tmp_path) -> None:
    accepted = []
    for case, doc, where in CORPUS:
        path = tmp_path / f"{case.replace('/', '_')}.toml"
        path.write_text(toml_text(doc), encoding="utf-8")
        try:
            scenario = load_scenario(str(path))
        except InputError as err:
            text = _one_line(err)
            assert text.startswith(f"{path}: "), (case, text)
            assert _names(err, where), (case, text)
            continue
        accepted.append((case, scenario))
    assert len(accepted) < len(CORPUS) / 3  # most hostile values are refused
    for case, scenario in accepted:  # and what is accepted builds and runs
        try:
            Episode(scenario).run(duration=0.2)
        except SnodError as err:
            _one_line(err)
        except Exception as err:  # pragma: no cover - the failure message names the case
            raise AssertionError(f"{case}: {type(err).__name__}: {err}") from err


def _write(tmp_path: Path, doc: dict, name: str = "case") -> str:
    path = tmp_path / f"{name}.toml"
    path.write_text(toml_text(doc), encoding="utf-8")
    return str(path)


def _with(changes: dict) -> dict:
    doc = copy.deepcopy(GOOD)
    for where, value in changes.items():
        head, _, name = where.rpartition(".")
        (_table(doc, head) if head else doc)[name] = value
    return doc


TWO_ROBOTS = [{"start": [0.0, 0.0], "heading": 0.0, "goal": [6.0, 0.0]},
              {"start": [0.3, 0.0], "heading": 0.0, "goal": [6.0, 2.0]}]  # fmt: skip
CORRIDOR_ROBOT = {"start": [-8.0, 0.0], "heading": 0.0, "goal": [8.0, 0.0]}

# (case, changes to GOOD, field named, words in the message); rejected when the file is
# loaded, or (sim.placement) when the scene is built.
SEMANTIC = [
    ("duration shorter than a period", {"duration": 0.05}, "duration", "shorter than one"),
    ("duration not whole periods", {"duration": 0.15}, "duration", "use 0.1 or 0.2"),
    ("duration beyond the cap", {"duration": 1e9}, "duration", "at most 3600 s"),
    ("too many physics steps", {"duration": 3600.0, "physics": {"timestep": 0.0001}},
     "duration", "physics steps"),
    ("too many control periods", {"duration": 3600.0, "physics": {"control_period": 0.002}},
     "duration", "control periods"),
    ("too many RK4 steps", {"controller_params": {"ode_dt": 0.0001}},
     "controller_params.ode_dt", "RK4 steps per control period"),
    ("timestep that overflows mj_step", {"physics": {"timestep": 1e-12}}, "physics.timestep",
     ">= 0.0001"),
    ("period of 1e-300 s", {"physics": {"timestep": 1e-300, "control_period": 1e-300}},
     "physics.timestep", "out of range"),
    ("seed below 0", {"seed": -1}, "seed", "out of range"),
    ("seed beyond int64", {"seed": 2**63}, "seed", "out of range"),
    ("17 robots", {"robots": [{"start": [float(i), 5.0], "heading": 0.0, "goal": [i, 9.0]}
                               for i in range(17)]}, "robots", "at most 16"),
    ("65 humans", {"humans": [{"type": "walker", "start": [5.0, 0.1 * j]} for j in range(65)]},
     "humans", "at most 64"),
    ("1001 waypoints", {"humans": [{"type": "waypoints", "start": [6.0, 3.0],
                                    "waypoints": [[6.0, 3.0]] * 1001, "speeds": [1.0] * 1001}]},
     "humans[0].waypoints", "at most 1000"),
    ("unhashable human type", {"humans": [{"type": ["walker"], "start": [6.0, 3.0]}]},
     "humans[0].type", "is not one of"),
    ("table as human type", {"humans": [{"type": {"a": 1}, "start": [6.0, 3.0]}]},
     "humans[0].type", "is not one of"),
    ("human without type", {"humans": [{"start": [6.0, 3.0]}]}, "humans[0].type", "missing"),
    ("401-digit integer", {"controller_params": {"k_z": 10**400}}, "controller_params.k_z",
     "too large"),
    ("Hill exponent overflow", {"controller_params": {"att_power": 1e4}},
     "controller_params.att_power", "<= 64"),
    ("cruise speed 1e308", {"controller_params": {"cruise_speed": 1e308}},
     "controller_params.cruise_speed", "<= 10"),
    ("k_theta 1e308", {"controller_params": {"k_theta": 1e308}}, "controller_params.k_theta",
     "<= 100"),
    ("denormal ode_dt", {"controller_params": {"ode_dt": 5e-324}}, "controller_params.ode_dt",
     ">= 0.0001"),
    ("far-away start", {"robots": [{"start": [1e300, 0.0], "heading": 0.0, "goal": [1.0, 0.0]}]},
     "robots[0].start", "out of range"),
    ("human speed 1e300", {"humans": [{"type": "walker", "start": [6.0, 3.0], "speed": 1e300}]},
     "humans[0].speed", "<= 10"),
    ("two robots on one point", {"robots": TWO_ROBOTS}, "robots[1].start", "overlaps robots[0]"),
    ("robot outside the floor", {"robots": [{"start": [30.0, 0.0], "heading": 0.0,
                                             "goal": [6.0, 0.0]}]},
     "robots[0].start", "outside the world's floor"),
    ("goal outside the floor", {"robots": [{"start": [0.0, 0.0], "heading": 0.0,
                                            "goal": [0.0, -25.0]}]},
     "robots[0].goal", "outside the world's floor"),
    ("robot inside a wall", {"world": "corridor", "humans": [],
                             "robots": [{**CORRIDOR_ROBOT, "start": [-8.0, 2.0]}]},
     "robots[0].start", "inside the wall 'wall_left'"),
    ("goal inside a wall", {"world": "corridor", "humans": [],  # 0.25 m deep, tolerance 0.1 m
                            "controller_params": {"goal_tolerance": 0.1},
                            "robots": [{**CORRIDOR_ROBOT, "goal": [8.0, -2.05]}]},
     "robots[0].goal", "inside the wall 'wall_right'"),
    ("human starting on a robot", {"humans": [{"type": "walker", "start": [0.2, 0.1]}]},
     "humans[0].start", "on robots[0] at t = 0"),
    ("human walking through a wall", {"world": "corridor", "robots": [CORRIDOR_ROBOT],
                                      "humans": [{"type": "walker", "start": [0.0, 2.05]}]},
     "humans[0]", "runs into a wall"),
]  # fmt: skip


@pytest.mark.parametrize(("changes", "field", "words"), [c[1:] for c in SEMANTIC],
                         ids=[c[0] for c in SEMANTIC])  # fmt: skip
def test_a_scenario_that_cannot_make_sense_is_refused_with_the_field(
    tmp_path, changes, field, words
) -> None:
    path = _write(tmp_path, _with(changes))
    with pytest.raises(InputError) as caught:
        Episode(load_scenario(path))
    err = caught.value
    assert err.file == path and err.field == field and words in err.what, str(err)
    _one_line(err)


def test_accepted_on_purpose_say_so_or_are_plain(tmp_path) -> None:
    # A goal on the start: the robot is parked all run (tests use it); said in a note.
    parked = load_scenario(_write(tmp_path, _with({"robots": [
        {"start": [1.0, 1.0], "heading": 0.0, "goal": [1.0, 1.0]}]}), "parked"))  # fmt: skip
    assert [n.split(": ", 2)[1] for n in scenario_notes(parked)] == ["robots[0].goal"]
    Episode(parked)  # builds
    # Humans off the floor and on each other (outside the corridor, along its wall): scripts,
    # not bodies. (Through a wall is refused: SEMANTIC.)
    humans = [
        {"type": "walker", "start": [0.0, 3.0]},
        {"type": "walker", "start": [0.0, 3.0]},
        {"type": "walker", "start": [30.0, 9.0], "heading": 3.0},
    ]
    changes = {"world": "corridor", "robots": [CORRIDOR_ROBOT], "humans": humans}
    free = load_scenario(_write(tmp_path, _with(changes), "free"))
    assert scenario_notes(free) == []
    Episode(free).run(duration=0.5)


def test_a_file_with_a_byte_order_mark_loads(tmp_path) -> None:
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + toml_text(GOOD).encode())
    assert load_scenario(str(path)).world == "open"


@pytest.mark.parametrize(
    ("text", "field", "words"),
    [
        ("x = " + "[" * 1000 + "]" * 1000, "toml", "nested too deeply"),
        ("x = " + "9" * 5000, "toml", "malformed TOML"),
        ('world = "open"\nduration = 1.0\n\x00', "toml", "malformed TOML"),
        ("a = 1\na = 2\n", "toml", "malformed TOML"),
    ],
    ids=["nested 1000 deep", "5000-digit integer", "NUL byte", "duplicate key"],
)
def test_malformed_toml_is_one_line(tmp_path, text, field, words) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load_scenario(str(path))
    assert caught.value.field == field and words in caught.value.what
    _one_line(caught.value)


def test_unreadable_files_are_one_line(tmp_path) -> None:
    big = tmp_path / "big.toml"
    big.write_bytes(b"# " + b"x" * limits.MAX_FILE_BYTES + b"\n")
    latin = tmp_path / "latin.toml"
    latin.write_bytes('description = "caf\xe9"\n'.encode("latin-1"))
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    cases = [(big, "file", "larger than"), (latin, "file", "cannot read"),
             (folder, "scenario", "is a directory"), (tmp_path, "scenario", "is a directory"),
             (tmp_path / "none.toml", "scenario", "no such file")]  # fmt: skip
    for path, field, words in cases:
        with pytest.raises(InputError) as caught:
            load_scenario(str(path))
        assert caught.value.field == field and words in caught.value.what, str(caught.value)


CAMPAIGN = """
family = "head_on"
samples = 3
seed = 1
[[variants]]
name = "snod"
controller = "snod"
"""

LIST_CONTROLLER = CAMPAIGN.replace('controller = "snod"', 'controller = ["snod"]')


@pytest.mark.parametrize(
    ("text", "field"),
    [
        (CAMPAIGN.replace('family = "head_on"', 'family = ["head_on"]'), "family"),
        (CAMPAIGN.replace("samples = 3", "samples = 1000000000"), "samples"),
        (CAMPAIGN.replace("seed = 1", "seed = " + "9" * 401), "seed"),
        (CAMPAIGN.replace("seed = 1", "seed = -1"), "seed"),
        (CAMPAIGN + "[base]\nduration = 1e9\n", "base.duration"),
        (CAMPAIGN + '[base.physics]\ntimestep = 1e-12\n', "base.physics.timestep"),
        (LIST_CONTROLLER, "variants[0].controller"),
        ("\ufeff" + CAMPAIGN + "[base]\nduration = [[[[]]]]\n", "base.duration"),
    ],
    ids=["unhashable family", "1e9 samples", "401-digit seed", "negative seed",
         "base duration", "base timestep", "unhashable controller", "BOM, nested duration"],
)  # fmt: skip
def test_hostile_campaign_files_are_one_line(tmp_path, text, field) -> None:
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    code, err = _cli(["campaign", "export", str(path), "0"])
    assert code == 2 and len(err) == 1 and err[0].startswith("error: "), err
    assert f": {field}" in err[0], err


def _cli(argv: list[str]) -> tuple[int, list[str]]:
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as exit_:  # argparse
            code = exit_.code
    return int(code), err.getvalue().strip().splitlines()


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["run", "--no-record", "--seed", "-1"], "--seed: -1 is out of range"),
        (["run", "--no-record", "--seed", str(10**300)], "--seed: a 997-bit integer"),
        (["compare", "empty", "--seed", "-1"], "--seed: -1 is out of range"),
        (["run", "--no-record", "--duration", "1e12"], "--duration: 1e+12 s is out of range"),
        (["run", "--no-record", "--duration", "0.15"], "not a whole number of control periods"),
        (["run", "--no-record", "--duration", "nan"], "--duration: nan must be a finite"),
        (["run", "--save", ""], "--save: is empty"),
        (["run", "--no-record", "--metrics", ""], "--metrics: is empty"),
        (["run", "--save", "x" * 300 + ".rrd"], "is too long"),
        (["run", "scenarios"], "scenario: is a directory"),
        (["map", "--grid", "100000"], "--grid: 100000 must be <= 2000"),
        (["map", "--t-end", "inf"], "--t-end: inf must be a finite number"),
        (["map", "--t-end", "1e12"], "steps of --dt"),
        (["map", "--b", "0", "inf"], "--b: LO=0 must be below HI=inf, both finite"),
        (["map", "--workers", "100000"], "--workers: 100000 must be <= 1024"),
        (["campaign", "head_on", "--workers", "100000"], "--workers: 100000 must be <= 1024"),
    ],
    ids=lambda v: " ".join(v)[:40] if isinstance(v, list) else None,
)
def test_hostile_arguments_are_one_line_and_exit_2(argv, words, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(Path(__file__).resolve().parents[1] if argv[-1] == "scenarios" else tmp_path)
    code, err = _cli(argv)
    assert code == 2 and len(err) == 1 and err[0].startswith("error: ") and words in err[0], err
    assert not list(tmp_path.iterdir())  # nothing written


def test_output_folders_that_are_files_are_refused_before_any_work(tmp_path) -> None:
    afile = tmp_path / "afile"
    afile.write_text("keep")
    for argv in (["figures", "--out", str(afile)], ["map", "--out", str(afile)],
                 ["campaign", "head_on", "--out", str(afile)]):  # fmt: skip
        code, err = _cli(argv)
        assert code == 2 and len(err) == 1 and "is not a directory" in err[0], (argv, err)
    assert afile.read_text() == "keep" and sorted(tmp_path.iterdir()) == [afile]


def test_a_shipped_campaign_still_loads() -> None:
    assert load_campaign("head_on").samples == 200
