"""The perception component on real MuJoCo scenes: the oracle against an independent computation
from the sensors over whole runs, the registry and the `[perception]` table, and the observation
fields that nobody reads skipped, with runs bit-identical."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
import types
from pathlib import Path

import numpy as np
import pytest

from snod_mujoco import perception
from snod_mujoco.core.contracts import Observations
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.perception import make_perception, perception_class, perception_names
from snod_mujoco.perception import oracle as oracle_module
from snod_mujoco.perception.base import OPTIONAL_FIELDS, OWN_FIELDS
from snod_mujoco.perception.oracle import OracleParams, OraclePerception
from snod_mujoco.scenario.load import load_scenario, parse_scenario, scenarios_dir
from snod_mujoco.scenario.reference import perception_tables
from snod_mujoco.scenario.write import scenario_toml
from snod_mujoco.sim import Episode

TWO_PI = 2 * math.pi


def sensor(scene, name: str) -> np.ndarray:
    """A sensor's values, looked up by name in sensordata (not through `world.sensors`)."""
    m = scene.model
    s = m.sensor(name)
    adr, dim = int(m.sensor_adr[s.id]), int(m.sensor_dim[s.id])
    return scene.data.sensordata[adr : adr + dim].copy()


class Reference:
    """What the oracle must give, computed here from the sensors' values with numpy: the
    geometry by rotating into each robot's frame, eta_h by its definition, the humans' headings
    from the finite difference of their sensed positions."""

    def __init__(self, scene, min_speed: float = 0.05) -> None:
        self.scene, self.min_speed = scene, min_speed
        self.prev: tuple[float, np.ndarray] | None = None
        m = scene.n_humans
        self.vel = np.zeros((m, 2))
        self.heading = np.full(m, np.nan)

    def observe(self) -> dict:
        sc = self.scene
        t = float(sc.data.time)
        p = np.array([sensor(sc, f"{n}/pos")[:2] for n in sc.robot_names]).reshape(-1, 2)
        axis = np.array([sensor(sc, f"{n}/xaxis")[:2] for n in sc.robot_names]).reshape(-1, 2)
        h = np.array([sensor(sc, f"{n}/pos")[:2] for n in sc.human_names]).reshape(-1, 2)
        if self.prev is not None and t > self.prev[0]:
            self.vel = (h - self.prev[1]) / (t - self.prev[0])
            moving = np.hypot(*self.vel.T) > self.min_speed
            self.heading[moving] = np.arctan2(self.vel[moving, 1], self.vel[moving, 0])
        self.prev = (t, h)
        th = np.arctan2(axis[:, 1], axis[:, 0])
        rot = np.stack([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]]).transpose(2, 0, 1)
        d_h = h[None, :, :] - p[:, None, :]  # (R, M, 2) world frame
        rel_h = np.einsum("rij,rmj->rmi", rot, d_h)
        d_r = p[None, :, :] - p[:, None, :]
        rel_r = np.einsum("rij,rkj->rki", rot, d_r)
        eye = np.eye(len(p), dtype=bool)
        rel_r[eye] = np.nan
        rho = np.hypot(d_h[..., 0], d_h[..., 1])
        r_sum = sc.robot_radius[:, None] + sc.human_radius[None, :]
        to_robot = np.arctan2(-d_h[..., 1], -d_h[..., 0])  # atan2(p_robot - p_human)
        dist_r = np.hypot(d_r[..., 0], d_r[..., 1])
        dist_r[eye] = np.nan
        n = len(p)

        def per_robot(a: np.ndarray) -> np.ndarray:  # every robot perceives every human
            return np.broadcast_to(a, (n, *np.shape(a)))

        return {
            "time": t,
            "position": p,
            "heading": th,
            "speed": [sensor(sc, f"{n}/vel")[0] for n in sc.robot_names],
            "yaw_rate": [sensor(sc, f"{n}/gyro")[2] for n in sc.robot_names],
            "goal": sc.goals,
            "human_position": per_robot(h),
            "human_id": per_robot(np.arange(len(h))),
            "human_rel": rel_h,
            "rho": rho,
            "rho_surface": rho - r_sum,
            "eta": np.arctan2(rel_h[..., 1], rel_h[..., 0]),
            "eta_h": self.heading[None, :] - to_robot,
            "human_heading": per_robot(self.heading),
            "human_heading_known": per_robot(~np.isnan(self.heading)),
            "human_velocity": per_robot(self.vel),
            "robot_rel": rel_r,
            "robot_dist": dist_r,
            "robot_bearing": np.arctan2(rel_r[..., 1], rel_r[..., 0]),
            "radius": sc.robot_radius,
            # These scenes are on the open floor: no wall, nothing to see (tests/test_walls.py
            # checks the edges of the corridor's walls).
            "obstacles": [[] for _ in range(len(sc.robot_radius))],
        }


ANGLES = {"heading", "eta", "eta_h", "human_heading", "robot_bearing"}


def assert_matches(obs: Observations, ref: dict) -> None:
    for name in Observations._fields:
        got, want = np.asarray(getattr(obs, name), dtype=float), np.asarray(ref[name], dtype=float)
        want = want.reshape(got.shape)  # (R, 0) and (R, 0, 2) rows for a scene without humans
        if name in ANGLES:  # the same angle, whichever side of +-pi
            assert np.array_equal(np.isnan(got), np.isnan(want)), name
            diff = np.remainder(np.nan_to_num(got - want) + math.pi, TWO_PI) - math.pi
            np.testing.assert_allclose(diff, 0.0, atol=1e-9, err_msg=name)
        else:
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=name)


def same(a: object, b: object) -> bool:
    """Bit for bit (repr of floats is exact; NaN equals NaN)."""
    return repr(a) == repr(b)


@pytest.mark.parametrize("name", ["sharp_turn", "crossing", "team_agree"])
def test_the_oracle_is_the_sensors_geometry_over_a_run(name: str) -> None:
    sc = load_scenario(name)
    ep = Episode(sc)
    ep.reset()
    full = make_perception(sc.perception, ep.sensors.known)  # every field
    ref = Reference(ep.scene)
    known_at_some_point = False
    for _ in range(min(200, round(sc.duration / sc.physics.control_period))):
        obs = full.perceive(ep.sensors.read())
        assert_matches(obs, ref.observe())
        known_at_some_point |= any(obs.human_heading_known[0])
        info = ep.step()
        # The loop's own observations: the fields it computes are the same bits, the rest None.
        for f in Observations._fields:
            value = getattr(info.obs, f)
            if f in ep.perception.reads or f in OWN_FIELDS:
                assert same(value, getattr(obs, f)), f
            else:
                assert value is None, f
    assert known_at_some_point  # the tracker was exercised


def test_the_loop_computes_only_what_the_controller_reads() -> None:
    ep = Episode(load_scenario("team_agree"))
    reads = set(ep.controller.reads)
    assert ep.perception.reads == reads
    assert set(OWN_FIELDS) <= set(Observations._fields)
    assert {"human_rel", "eta", "robot_rel", "robot_bearing", "human_heading"}.isdisjoint(reads)
    needed = {"rho", "rho_surface", "eta_h", "human_velocity", "robot_dist", "obstacles"}
    assert set(OPTIONAL_FIELDS) & reads == needed


def counting_math(counts: dict[str, int]) -> types.SimpleNamespace:
    """`math` for the oracle module, counting its atan2 and hypot calls in `counts`."""

    def atan2(y: float, x: float) -> float:
        counts["atan2"] += 1
        return math.atan2(y, x)

    def hypot(*a: float) -> float:
        counts["hypot"] += 1
        return math.hypot(*a)

    return types.SimpleNamespace(atan2=atan2, hypot=hypot, nan=math.nan)


def test_skipped_fields_are_not_computed(monkeypatch: pytest.MonkeyPatch) -> None:
    ep = Episode(load_scenario("team_agree"))  # 3 robots, 2 humans
    for _ in range(20):  # the humans walk: their headings are known
        ep.step()
    before = ep.sensors.read()
    ep.step()
    readings = ep.sensors.read()
    counts = {}
    for label, reads in (("lean", ep.controller.reads), ("full", None)):
        p = make_perception(OracleParams(), ep.sensors.known, reads)
        p.perceive(before)  # first readings: no finite difference yet
        counts[label] = {"atan2": 0, "hypot": 0}
        monkeypatch.setattr(oracle_module, "math", counting_math(counts[label]))
        obs = p.perceive(readings)
        monkeypatch.setattr(oracle_module, "math", math)
    n_r, n_h = 3, 2
    # Skipped: eta (one atan2 a robot-human pair) and the robot bearings (one a robot pair).
    assert counts["full"]["atan2"] - counts["lean"]["atan2"] == n_r * n_h + n_r * (n_r - 1)
    assert counts["full"]["hypot"] == counts["lean"]["hypot"]  # distances: needed either way
    # What remains: each robot's heading, eta_h of each pair with a known human heading, the
    # heading of each human walking faster than min_speed.
    known = sum(obs.human_heading_known[0])
    moving = sum(math.hypot(*v) > OracleParams().min_speed for v in obs.human_velocity[0])
    assert known > 0 and moving > 0
    assert counts["lean"]["atan2"] == n_r + n_r * known + moving


class _AllFields:
    """An observer of the caller's that declares no `reads`: it is given every field."""

    def __init__(self) -> None:
        self.seen: list[Observations] = []

    def start(self, episode) -> None: ...

    def step(self, episode, info) -> None:
        self.seen.append(info.obs)

    def close(self, episode) -> None: ...


class _Eta(_AllFields):
    reads = ("eta",)


def _clean(metrics: dict) -> dict:
    volatile = {"wall_time", "real_time_factor", "provenance", "versions"}
    if isinstance(metrics, dict):
        return {k: _clean(v) for k, v in metrics.items() if k not in volatile}
    if isinstance(metrics, list):
        return [_clean(v) for v in metrics]
    return metrics


def assert_same_run(a, b) -> None:
    """Bit-identical metrics (but the scenario's name and the wall time) and histories."""
    assert {**_clean(a.metrics), "scenario": ""} == {**_clean(b.metrics), "scenario": ""}
    for f in ("t", "positions", "z", "us", "u"):
        assert getattr(a, f).tobytes() == getattr(b, f).tobytes(), f


@pytest.mark.parametrize("name", ["team_disagree", "sharp_turn"])
def test_runs_with_and_without_the_skipped_fields_are_bit_identical(name: str) -> None:
    ep = Episode(load_scenario(name))
    lean = ep.run()
    every, eta = _AllFields(), _Eta()
    full = ep.run(observers=[every])
    assert ep.perception.reads == set(Observations._fields)
    assert all(all(getattr(o, f) is not None for f in Observations._fields) for o in every.seen)
    assert_same_run(lean, full)
    again = ep.run(observers=[eta])
    assert ep.perception.reads == {*ep.controller.reads, "eta"}
    assert eta.seen[-1].eta is not None and eta.seen[-1].robot_rel is None
    assert_same_run(lean, again)
    assert_same_run(lean, ep.run())  # back to the controller's fields only
    assert ep.perception.reads == set(ep.controller.reads)


def test_an_observer_that_reads_no_such_field_is_refused() -> None:
    class Typo(_AllFields):
        reads = ("etah",)

    with pytest.raises(ValueError, match=r"Typo: reads etah: not an observation field \(valid: "):
        Episode(load_scenario("sharp_turn")).run(observers=[Typo()], duration=0.1)


def _scenario(extra: str) -> dict:
    text = (scenarios_dir() / "sharp_turn.toml").read_text() + "\n" + extra
    return tomllib.loads(text)


@pytest.mark.parametrize(
    ("table", "field", "what"),
    [
        ('type = "sonar"', "perception.type", "'sonar' is not one of 'oracle', 'sensed'"),
        ("type = 3", "perception.type", "3 is not one of 'oracle', 'sensed'"),
        ("range = 5.0", "perception.range", "unknown field (valid: min_speed, wall_range)"),
        ("min_speed = -1.0", "perception.min_speed", "-1.0 is out of range: must be >= 0"),
        ('min_speed = "fast"', "perception.min_speed", "expected a number, got str"),
    ],
)
def test_a_bad_perception_table_is_one_line_naming_the_field(table, field, what) -> None:
    with pytest.raises(InputError) as err:
        parse_scenario(_scenario(f"[perception]\n{table}\n"), "x.toml", "x")
    assert (err.value.field, err.value.what) == (field, what)
    assert str(err.value) == f"x.toml: {field}: {what}" and "\n" not in str(err.value)


def test_an_unknown_perception_type_by_name_lists_the_valid_ones() -> None:
    valid = "'oracle', 'sensed'"
    with pytest.raises(InputError, match=rf"^perception.type: 'sonar' is not one of {valid}$"):
        perception_class("sonar")
    assert perception_names()[0] == "oracle"
    with pytest.raises(InputError, match="perception: expected a table, got int"):
        parse_scenario({**_scenario(""), "perception": 3}, "x.toml", "x")


def test_no_perception_table_is_the_oracle_and_the_same_run_as_writing_it() -> None:
    plain = parse_scenario(_scenario(""), "x.toml", "x")
    assert plain.perception == OracleParams()
    written = parse_scenario(
        _scenario('[perception]\ntype = "oracle"\nmin_speed = 0.05\n'), "x.toml", "x"
    )
    assert written == plain
    assert_same_run(Episode(plain).run(duration=10.0), Episode(written).run(duration=10.0))
    back = tomllib.loads(scenario_toml(plain))["perception"]
    assert back == {"type": "oracle", "min_speed": 0.05, "wall_range": 5.0}
    slow = parse_scenario(_scenario("[perception]\nmin_speed = 0.5\n"), "x.toml", "x")
    assert Episode(slow).perception.params.min_speed == 0.5


# A perception type of a test's own: the oracle, counting its calls, with a parameter of its own.
@pytest.fixture
def counting_type(monkeypatch: pytest.MonkeyPatch) -> type:
    from dataclasses import dataclass

    perception.perception_names()  # the shipped types first
    monkeypatch.setattr(perception._TYPES, "_types", dict(perception._TYPES._types))

    @dataclass(frozen=True)
    class CountingParams:
        """The counting oracle's parameters."""

        min_speed: float = param(0.05, ge=0, unit="m/s", doc="as the oracle's")
        wall_range: float = param(5.0, gt=0, unit="m", doc="as the oracle's")
        start: int = param(0, ge=0, doc="the count at a reset")

        def __post_init__(self) -> None:
            check_ranges(self)

    class CountingOracle(OraclePerception):
        name = "counting_oracle"
        summary = "The oracle, counting its calls"
        rank = 90
        Params = CountingParams

        def reset(self) -> None:
            super().reset()
            self.calls = self.params.start

        def perceive(self, readings):
            self.calls += 1
            return super().perceive(readings)

    return perception.register(CountingOracle)


def test_a_perception_registered_in_a_test_file_is_found_by_name(counting_type, tmp_path) -> None:
    assert "counting_oracle" in perception_names()
    assert perception_class("counting_oracle") is counting_type
    assert any("counting_oracle" in heading for heading, *_ in perception_tables())
    doc = _scenario('[perception]\ntype = "counting_oracle"\nstart = 7\n')
    sc = parse_scenario(doc, "x.toml", "x")
    assert tomllib.loads(scenario_toml(sc))["perception"]["type"] == "counting_oracle"
    path = Path(tmp_path, "counting.toml")
    path.write_text(scenario_toml(sc))
    ep = Episode(load_scenario(str(path)))
    assert isinstance(ep.perception, counting_type)
    result = ep.run(duration=5.0)
    assert ep.perception.calls == 7 + 50  # every control period, once
    assert_same_run(result, Episode(load_scenario("sharp_turn")).run(duration=5.0))
    valid = "'oracle', 'sensed', 'counting_oracle'"
    with pytest.raises(InputError, match=rf"'sonar' is not one of {valid}$"):
        parse_scenario(_scenario('[perception]\ntype = "sonar"\n'), "x.toml", "x")


def test_a_perception_type_is_declared_once() -> None:
    class Nameless(OraclePerception):
        name = ""

    class Twin(OraclePerception):
        name = "oracle_twin"

    with pytest.raises(ValueError, match="needs a non-empty `name`"):
        perception.register(Nameless)
    with pytest.raises(ValueError, match="its Params is 'oracle''s already"):
        perception.register(Twin)
    with pytest.raises(ValueError, match="registered twice"):
        perception.register(type("Other", (), {"name": "oracle", "Params": int}))


def test_perception_imports_neither_mujoco_nor_the_world_nor_the_controllers() -> None:
    probe = (
        "import sys, json\nfrom snod_mujoco.perception import perception_names\n"
        "perception_names()\nprint(json.dumps(sorted(sys.modules)))"
    )
    res = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=60, check=True
    )
    loaded = json.loads(res.stdout.splitlines()[-1])
    assert "snod_mujoco.perception.oracle" in loaded  # the registry has been scanned
    assert not {"mujoco", "rerun"} & {m.split(".")[0] for m in loaded}
    assert not [m for m in loaded if m.startswith(("snod_mujoco.world", "snod_mujoco.control"))]
