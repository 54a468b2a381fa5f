"""The campaigns' physics step: every sample runs at `CAMPAIGN_TIMESTEP` unless the campaign file
sets one, single runs keep 2 ms, and an exported sample carries its step, so `snod run` of the
export gives exactly its row."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from snod_mujoco import cli
from snod_mujoco.campaign import export_toml, load_campaign, sample
from snod_mujoco.campaign import run as crun
from snod_mujoco.campaign.diff import first_difference
from snod_mujoco.campaign.results import read_rows
from snod_mujoco.campaign.sampling import CAMPAIGN_TIMESTEP
from snod_mujoco.io.resources import scenarios_dir
from snod_mujoco.scenario.load import Physics, load_scenario, scenario_names

TINY = """\
family = "sharp_turn"
samples = 2
seed = 11
{base}
[[variants]]
name = "snod"
controller = "snod"

[[variants]]
name = "nod"
controller = "nod"
"""


def _campaign(tmp_path: Path, base: str = "") -> Path:
    path = tmp_path / "step.toml"
    path.write_text(TINY.format(base=base))
    return path


def test_samples_run_at_the_campaign_step_and_single_runs_at_2_ms(tmp_path) -> None:
    assert Physics().timestep == 0.002
    for name in scenario_names():
        assert load_scenario(name).physics.timestep == 0.002, name
    for path in sorted((scenarios_dir() / "campaigns").glob("*.toml")):
        assert sample(load_campaign(path), 0).scenario.physics.timestep == CAMPAIGN_TIMESTEP
    fine = load_campaign(_campaign(tmp_path, "[base.physics]\ntimestep = 0.001\n"))
    assert sample(fine, 1).scenario.physics.timestep == 0.001


@pytest.mark.parametrize("base", ["", "[base.physics]\ntimestep = 0.002\n"])
def test_snod_run_of_an_export_gives_exactly_its_row(tmp_path, base, capsys) -> None:
    path = _campaign(tmp_path, base)
    folder = crun.run_campaign(load_campaign(path), out_dir=tmp_path / "out", progress=False)
    rows = {(r["sample"], r["variant"]): r for r in read_rows(folder)}
    text = export_toml(sample(load_campaign(path), 1))
    exported = tmp_path / "sample1.toml"
    exported.write_text(text)
    step = tomllib.loads(text)["physics"]["timestep"]
    assert step == (0.002 if base else CAMPAIGN_TIMESTEP)
    for variant, controller in (("snod", "snod"), ("nod", "nod")):
        metrics = tmp_path / f"{variant}.json"
        argv = ["run", str(exported), "--controller", controller, "--no-record",
                "--metrics", str(metrics)]  # fmt: skip
        assert cli.main(argv) in (0, 3)
        ran = json.loads(metrics.read_text())
        row = json.loads(rows[1, variant]["metrics_json"])
        for m in (ran, row):
            m.pop("wall_time"), m.pop("provenance"), m.pop("scenario")
        assert first_difference(row, ran) is None
    capsys.readouterr()
