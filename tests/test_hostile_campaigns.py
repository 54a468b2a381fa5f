"""Hostile campaign files (issue 20): what no sample could run is refused when the file is
loaded, in one line naming the field, fast; sweeps name every variant apart; the cap on variants
and episodes holds before anything is expanded."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from snod_mujoco import cli
from snod_mujoco.campaign import load_campaign, sample
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.limits import MAX_EPISODES, MAX_VARIANTS

HEAD = 'family = "head_on"\nsamples = 4\n'
SNOD = '[[variants]]\nname = "snod"\ncontroller = "snod"\n'


def _nod(sweep: str, params: str = "") -> str:
    extra = f"params = {{ {params} }}\n" if params else ""
    return f'[[variants]]\nname = "nod"\ncontroller = "nod"\n{extra}sweep = {{ {sweep} }}\n'


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _refused(tmp_path: Path, text: str) -> InputError:
    with pytest.raises(InputError) as caught:
        load_campaign(_write(tmp_path, text))
    return caught.value


def _values(n: int, start: float) -> str:
    return ", ".join(repr(start + i / 1000) for i in range(n))


# --- the cap on variants and episodes --------------------------------------------------------


def test_a_million_variant_sweep_is_refused_in_well_under_a_second(tmp_path) -> None:
    sweep = ", ".join(f"{k} = [{_values(100, lo)}]" for k, lo in
                      (("nod_Ku", 0.4), ("u0", 0.5), ("k_z", 1.0)))  # fmt: skip
    path = _write(tmp_path, HEAD + _nod(sweep))
    load_campaign("head_on")  # imports done: the time below is the check's
    start = time.perf_counter()
    with pytest.raises(InputError) as caught:
        load_campaign(path)
    assert time.perf_counter() - start < 0.5
    err = caught.value
    assert err.field == "variants[0].sweep"
    assert err.what == f"100 x 100 x 100 = 1000000 variants: a campaign has at most {MAX_VARIANTS}"


def test_variants_are_counted_across_tables_and_episodes_capped(tmp_path) -> None:
    tables = "".join(f'[[variants]]\nname = "v{i}"\ncontroller = "goal"\n' for i in range(999))
    ok = load_campaign(_write(tmp_path, HEAD + tables + _nod("nod_Ku = [0.4]")))
    assert len(ok.variants) == MAX_VARIANTS  # exactly at the cap: accepted
    err = _refused(tmp_path, HEAD + tables + _nod("nod_Ku = [0.4, 0.6]"))
    assert err.field == "variants" and "1001 variants after sweep expansion by variants[999]" in (
        err.what
    )
    many = HEAD.replace("samples = 4", "samples = 100000") + _nod(f"nod_Ku = [{_values(11, 1)}]")
    err = _refused(tmp_path, many)
    assert err.field == "samples"
    assert err.what == (f"100000 samples x 11 variants = 1100000 episodes: a campaign has at "
                        f"most {MAX_EPISODES}")  # fmt: skip


# --- sweeps ----------------------------------------------------------------------------------


def test_sweep_values_that_print_alike_get_names_apart(tmp_path) -> None:
    c = load_campaign(_write(tmp_path, HEAD + _nod("nod_Ku = [0.4, 0.40000001, 16.0, 1e-05]")))
    assert [v.name for v in c.variants] == ["nod_Ku0.4", "nod_Ku0.40000001", "nod_Ku16",
                                            "nod_Ku1e-05"]  # fmt: skip
    assert [v.params["nod_Ku"] for v in c.variants] == [0.4, 0.40000001, 16.0, 1e-05]


@pytest.mark.parametrize(
    ("sweep", "params", "field", "what"),
    [
        ("nod_Ku = [0.4, 0.6, 0.4]", "", "variants[0].sweep.nod_Ku[2]",
         "0.4 repeats variants[0].sweep.nod_Ku[0] = 0.4: each value of a sweep once"),
        ("nod_Ku = [0.0, -0.0]", "", "variants[0].sweep.nod_Ku[1]", "-0.0 repeats"),
        ("nod_Ku = [0.4, 0.6]", "nod_Ku = 1.0", "variants[0].sweep.nod_Ku",
         "is also set in params: set it or sweep it, not both"),
        ("nod_Ku = [nan]", "", "variants[0].sweep.nod_Ku[0]", "nan is not a finite number"),
        ("nod_Ku = [0.4]", "u0 = " + "9" * 400, "variants[0].params.u0", "too large a number"),
        ("ode_dt = [0.1, 0.0001]", "", "variants[0].sweep.ode_dt",
         "0.0001 s gives 1000 RK4 steps per control period (0.1 s; at most 100)"),
    ],
    ids=["repeated value", "0 and -0", "params and sweep", "nan", "huge integer", "ode_dt"],
)  # fmt: skip
def test_hostile_sweeps_are_one_line(tmp_path, sweep, params, field, what) -> None:
    err = _refused(tmp_path, HEAD + _nod(sweep, params))
    assert err.field == field and what in err.what, str(err)


# --- [randomize] against what every sample must be --------------------------------------------

RANDOMIZE = [
    ('"robots[0].heading" = { uniform = [-1e9, 1e9] }', '"robots[0].heading"',
     "lower end -1e+09 is out of range: must be a number >= -1000 and <= 1000"),
    ('"robots[0].start[0]" = { uniform = [1e5, 1e6] }', '"robots[0].start[0]"',
     "must be a number >= -10000 and <= 10000"),
    ('"robots[0].start[0]" = { uniform = [-30.0, 0.0] }', '"robots[0].start[0]"',
     "draws x = [-30, 0] m, off the floor of world 'open': x in [-20, 20] m"),
    ('"robots[0].goal[1]" = { choice = [0.0, 25.0] }', '"robots[0].goal[1]"',
     "draws y = [0, 25] m, off the floor of world 'open': y in [-20, 20] m"),
    ('"robots[0].goal[1]" = { uniform = [-6.0, 6.0] }\nworld = { choice = ["open", "corridor"] }',
     '"robots[0].goal[1]"', "off the floor of world 'corridor': y in [-4, 4] m"),
    ('"physics.timestep" = { uniform = [0.001, 0.004] }', '"physics.timestep"',
     "a uniform draws timesteps that almost never divide the control period: use choice"),
    ('"physics.timestep" = { choice = [0.002, 0.003] }', '"physics.timestep"',
     "a timestep of 0.003 s does not divide the control period of 0.1 s"),
    ('"physics.control_period" = { choice = [0.1, 0.07] }', '"physics.control_period"',
     "30 s is not a whole number of control periods (0.07 s)"),  # the family's duration
    ("duration = { normal = [25.0, 2.0], min = 20.0, max = 30.0 }", "duration",
     "a normal draws durations that are almost never a whole number of control periods"),
    ("duration = { choice = [20.0, 20.05] }", "duration",
     "20.05 s is not a whole number of control periods (0.1 s): use 20 or 20.1"),
    ('"physics.control_period" = { choice = [0.1, 0.5] }\n'
     '"controller_params.ode_dt" = 0.001', '"controller_params.ode_dt"',
     "0.001 s gives 500 RK4 steps per control period (0.5 s; at most 100)"),
    ('"robots[0].model" = { choice = ["diffdrive", "tank"] }', '"robots[0].model"',
     "'tank': unknown robot model"),
    ("seed = -1", "seed", "-1 is out of range: must be an integer >= 0 and <= 9223372036854775807"),
    ('"humans[0].turns[0][0]" = { uniform = [-1.0, 1.0] }', '"humans[0].turns[0][0]"',
     "lower end -1 is out of range: must be a number >= 0 and <= 1e+06"),
    ('"controller_params.k_z" = { normal = [-1.0, 0.0] }', '"controller_params.k_z"',
     "-1.0 is out of range: must be a number >= 0"),
]  # fmt: skip


@pytest.mark.parametrize(("entry", "field", "what"), RANDOMIZE,
                         ids=[f"{i}: {e[:40]}" for i, (e, *_) in enumerate(RANDOMIZE)])  # fmt: skip
def test_randomize_that_no_sample_could_run_is_refused_at_load(tmp_path, entry, field, what):
    err = _refused(tmp_path, HEAD + SNOD + "[randomize]\n" + entry + "\n")
    assert err.field == f"randomize.{field}" and what in err.what, str(err)
    assert "\n" not in str(err)


def test_base_world_and_base_physics_are_what_randomize_is_checked_against(tmp_path) -> None:
    corridor = HEAD + SNOD + '[base]\nworld = "corridor"\n[randomize]\n'
    err = _refused(tmp_path, corridor + '"robots[0].start[1]" = { uniform = [-5.0, 5.0] }\n')
    assert "off the floor of world 'corridor': y in [-4, 4] m" in err.what
    slow = HEAD + SNOD + "[base.physics]\ntimestep = 0.004\n[randomize]\n"
    err = _refused(tmp_path, slow + '"physics.control_period" = { choice = [0.1, 0.05] }\n')
    assert "a timestep of 0.004 s does not divide the control period of 0.05 s" in err.what


def test_randomize_that_every_sample_can_run_loads_and_draws(tmp_path) -> None:
    text = (
        HEAD
        + SNOD
        + (
            "[randomize]\n"
            '"physics.timestep" = { choice = [0.002, 0.004] }\n'
            '"physics.control_period" = { choice = [0.1, 0.2] }\n'
            "duration = { choice = [20.0, 30.0] }\n"
            '"robots[0].start[1]" = { uniform = [-0.5, 0.5] }\n'
            '"controller_params.k_z" = { normal = [1.5, 0.0] }\n'  # std 0: a constant
        )
    )
    c = load_campaign(_write(tmp_path, text))
    drawn = [sample(c, i).scenario for i in range(4)]
    assert {s.controller_params.steering.k_z for s in drawn} == {1.5}
    assert all(-0.5 <= s.robots[0].start[1] <= 0.5 for s in drawn)
    assert {s.physics.timestep for s in drawn} <= {0.002, 0.004}


def test_the_command_line_refuses_them_with_one_line(tmp_path, capsys) -> None:
    path = _write(tmp_path, HEAD + SNOD + '[randomize]\n"robots[0].heading" = '
                  "{ uniform = [-1e9, 1e9] }\n")  # fmt: skip
    assert cli.main(["campaign", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f'error: {path}: randomize."robots[0].heading"')
    assert not (tmp_path / "out").exists()


def test_a_campaign_path_that_is_not_a_regular_file_says_so(tmp_path) -> None:
    import os

    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)  # reading it would block: it is refused before any read
    with pytest.raises(InputError) as caught:
        load_campaign(fifo)
    assert caught.value.field == "campaign"
    assert caught.value.what.startswith("is not a regular file, and no shipped campaign")
