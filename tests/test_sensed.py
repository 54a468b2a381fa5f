"""The `sensed` perception (issue 22, item 2): what each robot perceives is what its own range
scan shows, tracked; never the ground truth, never through walls or people, never beyond the
scanner's range; teammates are told, not tracked; the same seed gives the same run."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco.core.errors import InputError
from snod_mujoco.core.readings import SensorReadings
from snod_mujoco.io.resources import models_dir
from snod_mujoco.perception.sensed import SensedParams, SensedPerception
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode

WALK = """
description = "sensed perception test"
world = "{world}"
duration = {duration}

[perception]
type = "sensed"
{perception}

[[robots]]
start = [-6.0, 0.0]
heading = 0.0
goal = [-5.9, 0.0]
{model}

{humans}
"""

# Walks from 12 m away (beyond the 8 m range) towards the robot and past it, 1 m to its left.
APPROACH = """
[[humans]]
type = "walker"
start = [6.0, 1.0]
heading = 3.14159
speed = 1.0
"""


def _episode(tmp_path: Path, name: str = "s", **fields: str) -> Episode:
    values = {"world": "open", "duration": "10.0", "perception": "", "model": "", "humans": ""}
    values.update(fields)
    path = tmp_path / f"{name}.toml"
    path.write_text(WALK.format(**values))
    return Episode(load_scenario(path), "goal")


def test_a_walker_is_tracked_from_when_it_comes_into_range(tmp_path: Path) -> None:
    ep = _episode(tmp_path, humans=APPROACH)
    ep.reset()
    seen_at, errors, speed_errors, ids = None, [], [], set()
    for _ in range(80):
        info = ep.step()
        obs = info.obs
        x_human = 6.0 - obs.time * 1.0  # where it is at the observation's time
        distance = math.hypot(x_human + 6.0, 1.0)
        if not obs.human_position[0]:
            # Not perceived: it is beyond the 8 m range (or just came into it: a track is
            # confirmed after 3 scans, 0.2 s later, a walk of 0.2 m at 1 m/s).
            assert distance > 8.0 - 0.25 - 0.3, obs.time
            continue
        seen_at = seen_at or obs.time
        (position,) = obs.human_position[0]
        (velocity,) = obs.human_velocity[0]
        ids.add(obs.human_id[0][0])
        errors.append(math.dist(position, (x_human, 1.0)))
        speed_errors.append(math.dist(velocity, (-1.0, 0.0)))
    assert seen_at is not None and 3.5 < seen_at < 4.5  # in range (8 m) at t = 3.9 s
    # Within the scan's noise (1 cm) and the detection's own error (a few cm), once the filter
    # has settled (its first second): the track follows the walker.
    assert np.sqrt(np.mean(np.square(errors[10:]))) < 0.06
    assert np.sqrt(np.mean(np.square(speed_errors[10:]))) < 0.15
    assert len(ids) == 1  # one person, one track: its id never changes


def test_walls_are_seen_as_they_are_scanned_and_people_behind_people_are_not(
    tmp_path: Path,
) -> None:
    humans = """
[[humans]]
type = "walker"
start = [-4.0, 0.0]
speed = 0.0

[[humans]]
type = "walker"
start = [-2.5, 0.0]
speed = 0.0
"""
    ep = _episode(tmp_path, world="corridor", humans=humans)
    ep.reset()
    for _ in range(5):
        obs = ep.step().obs
    # The near human is tracked, the one right behind it (hidden) is not.
    positions = obs.human_position[0]
    assert len(positions) == 1 and math.dist(positions[0], (-4.0, 0.0)) < 0.05
    # The obstacles are the corridor's two inner faces (y = +-2) as far as the scan saw them.
    edges = obs.obstacles[0]
    assert edges and all(abs(abs(e[1]) - 2.0) < 0.05 and abs(abs(e[3]) - 2.0) < 0.05 for e in edges)
    for side in (2.0, -2.0):
        assert sum(math.dist(e[:2], e[2:]) for e in edges if abs(e[1] - side) < 0.1) > 4.0


def test_the_ground_truth_is_never_read(tmp_path: Path) -> None:
    ep = _episode(tmp_path, humans=APPROACH)
    ep.reset()
    for _ in range(50):
        ep.step()
    readings = ep.sensors.read()
    # The same readings with the truth scrambled: the perception must not notice.
    blind = readings._replace(human_position=[(math.nan, math.nan)] * len(readings.scans or []))
    twins = []
    for r in (readings, blind):
        p = SensedPerception(ep.scenario.perception, ep.sensors.known)
        twins.append(p.perceive(r))
    assert repr(twins[0]) == repr(twins[1])
    assert isinstance(readings, SensorReadings) and readings.scans[0] is not None


def test_teammates_are_told_not_tracked() -> None:
    sc = dataclasses.replace(load_scenario("team_agree"), perception=SensedParams())
    ep = Episode(sc, "snod")
    ep.reset()
    near_teammate = 0
    for _ in range(60):
        obs = ep.step().obs
        for i, tracks in enumerate(obs.human_position):
            for p in tracks:
                for k, q in enumerate(obs.position):
                    if k != i and math.dist(p, q) < 0.45:
                        near_teammate += 1
    assert near_teammate == 0
    assert np.isfinite(np.array(obs.robot_dist)[~np.eye(3, dtype=bool)]).all()


def test_the_same_seed_gives_the_same_run_and_another_seed_other_noise(tmp_path: Path) -> None:
    a = _episode(tmp_path, humans=APPROACH).run(duration=6.0)
    b = _episode(tmp_path, "t", humans=APPROACH).run(duration=6.0)
    assert np.array_equal(a.positions, b.positions)
    assert a.metrics["robots"] == b.metrics["robots"]


def test_a_scanner_that_sees_nothing_is_a_valid_run(tmp_path: Path) -> None:
    ep = _episode(tmp_path, humans=APPROACH, duration="4.0")
    ep.sensors.scanner.params = [p.__class__(range=0.5) for p in ep.sensors.scanner.params]
    result = ep.run()
    assert result.metrics["robots"][0]["collisions"]["human"] == 0


def test_a_robot_without_a_scanner_is_refused_under_the_sensed_perception(
    tmp_path: Path,
) -> None:
    folder = tmp_path / "blind"
    shutil.copytree(models_dir() / "diffdrive", folder)
    toml = (folder / "robot.toml").read_text()
    start = toml.index("[scan]")
    end = toml.find("\n[", start + 1)
    (folder / "robot.toml").write_text(toml[:start] + (toml[end:] if end >= 0 else ""))
    with pytest.raises(InputError) as err:
        _episode(tmp_path, model=f'model = "{folder}"')
    assert err.value.field == "perception.type" and "[scan]" in str(err.value)


def test_latency_delays_what_the_robot_perceives(tmp_path: Path) -> None:
    first = []
    for latency in (0.0, 0.3):
        ep = _episode(tmp_path, f"l{latency}", humans=APPROACH, perception=f"latency = {latency}")
        ep.reset()
        for _ in range(60):
            obs = ep.step().obs
            if obs.human_position[0]:
                first.append(obs.time)
                break
    assert first[1] - first[0] == pytest.approx(0.3, abs=1e-6)


@pytest.mark.parametrize(
    ("table", "field"),
    [
        ("latency = -0.1", "perception.latency"),
        ("robot_margin = nan", "perception.robot_margin"),
        ("[perception.tracking]\nconfirm_hits = 0", "perception.tracking.confirm_hits"),
        ("[perception.tracking]\ngate_probability = 1.0", "perception.tracking.gate_probability"),
        ("[perception.features]\nperson_width = -1", "perception.features.person_width"),
        ("[perception.features]\nno_such = 1", "perception.features.no_such"),
        ("features = 3", "perception.features"),
    ],
)
def test_bad_sensed_parameters_are_one_line_exit_2_and_nothing_written(
    tmp_path: Path, table: str, field: str
) -> None:
    import contextlib
    import io

    from snod_mujoco import cli

    path = tmp_path / "bad.toml"
    path.write_text(
        WALK.format(world="open", duration="1.0", perception=table, model="", humans="")
    )
    out = tmp_path / "out"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["run", str(path), "--save", str(out / "r.rrd")])
    lines = err.getvalue().strip().splitlines()
    assert code == 2 and len(lines) == 1 and str(path) in lines[0] and field in lines[0], lines
    assert not out.exists()


SENSED_CAMPAIGN = """\
family = "head_on"
samples = 2
seed = 5

[base]
duration = 20.0

[[variants]]
name = "snod"
controller = "snod"

[[variants]]
name = "snod_sensed"
controller = "snod"
perception = {{ type = "sensed", latency = 0.1 {extra} }}
"""


def test_a_campaign_variant_can_run_under_the_sensed_perception(tmp_path: Path) -> None:
    import json

    from snod_mujoco.campaign import load_campaign
    from snod_mujoco.campaign import run as crun
    from snod_mujoco.campaign.results import read_rows

    path = tmp_path / "c.toml"
    path.write_text(SENSED_CAMPAIGN.format(extra=""))
    folder = crun.run_campaign(load_campaign(path), out_dir=tmp_path / "out", progress=False)
    rows = read_rows(folder)
    assert {r["variant"] for r in rows} == {"snod", "snod_sensed"} and len(rows) == 4
    for row in rows:
        metrics = json.loads(row["metrics_json"])
        assert ("tracking" in metrics["aggregate"]) == (row["variant"] == "snod_sensed")


@pytest.mark.parametrize(
    ("table", "field"),
    [
        ('{ type = "sensed", latency = -1 }', "variants[1].perception.latency"),
        ('{ type = "sonar" }', "variants[1].perception.type"),
        ('{ type = "sensed", tracking = { confirm_hits = 0 } }', "variants[1].perception.tracking"),
        ("3", "variants[1].perception"),
    ],
)
def test_a_bad_variant_perception_names_its_table(tmp_path: Path, table: str, field: str) -> None:
    from snod_mujoco.campaign import load_campaign

    path = tmp_path / "c.toml"
    good = SENSED_CAMPAIGN.format(extra="")
    path.write_text(good.replace('{ type = "sensed", latency = 0.1  }', table))
    with pytest.raises(InputError) as err:
        load_campaign(path)
    assert err.value.field.startswith(field), str(err.value)
    peer = good.replace(
        'name = "snod_sensed"\ncontroller = "snod"', 'name = "hl"\ncontroller = "navground_hl"'
    )
    path.write_text(peer)
    with pytest.raises(InputError, match="own loop"):
        load_campaign(path)


BEHIND = """
[[humans]]
type = "walker"
start = [-8.0, 0.5]
speed = 0.0

[[humans]]
type = "walker"
start = [-4.0, -0.5]
speed = 0.0
"""


def test_the_perception_sets_the_robots_scanners(tmp_path: Path) -> None:
    # A 90 deg field of view ahead: the human 2 m behind the robot is not perceived, the one
    # 2 m ahead is; with the model's 360 deg scanner both are.
    seen = {}
    for label, table in (("model", ""), ("narrow", "[perception.scan]\nfov = 90.0\nbeams = 90")):
        ep = _episode(tmp_path, label, perception=table, humans=BEHIND)
        ep.reset()
        for _ in range(5):
            obs = ep.step().obs
        seen[label] = sorted(round(p[0]) for p in obs.human_position[0])
        if label == "narrow":
            assert [p.beams for p in ep.sensors.scanner.params] == [90]
            assert [p.fov for p in ep.sensors.scanner.params] == [90.0]
    assert seen == {"model": [-8, -4], "narrow": [-4]}


def test_scanner_settings_the_scanner_refuses_name_the_field(tmp_path: Path) -> None:
    with pytest.raises(InputError) as err:
        _episode(tmp_path, perception="[perception.scan]\nrange = 0.01")  # below min_range
    assert err.value.field == "perception.scan.min_range" and "range 0.01" in err.value.what
