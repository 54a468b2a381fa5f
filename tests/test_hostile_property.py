"""Property: random documents fed to the scenario and campaign loaders, as parsed TOML and as
TOML text in a file, raise nothing but the package's `InputError` (whose text is one line)."""

from __future__ import annotations

import dataclasses
import math
import tempfile
from pathlib import Path

from conftest import toml_text
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from snod_mujoco.campaign.spec import load_campaign, parse_campaign
from snod_mujoco.control import COMPONENTS, NetworkParams, controller_class, controller_names
from snod_mujoco.core.errors import InputError
from snod_mujoco.humans.scripts import ConstantVelocityWalker, WaypointWalker
from snod_mujoco.scenario.expect import Expectation
from snod_mujoco.scenario.load import Physics, RobotPlacement, load_scenario, parse_scenario

# Every name a scenario or campaign file knows, so that random tables hit real fields.
OWN = [controller_class(n).Params for n in controller_names() if controller_class(n).Params]
NAMES = sorted(
    {f.name for c in (*COMPONENTS.values(), *OWN, NetworkParams, Physics, RobotPlacement,
                      WaypointWalker, ConstantVelocityWalker, Expectation)
     for f in dataclasses.fields(c) if f.init}
    | {"description", "world", "duration", "seed", "controller", "physics", "controller_params",
       "controllers", "nod_Ku", "network", "robots", "humans", "expect", "type", "snod", "nod",
       "goal", "family",
       "samples", "family_params", "base", "randomize", "variants", "name", "params", "sweep",
       "uniform", "choice", "normal", "min", "max"}
)  # fmt: skip
SCALARS = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([10**400, -(10**400), 2**63, 0, 1, -1]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([5e-324, 1e-300, 1e308, -0.0, 0.1, 0.5, 3.0, 12.0]),
    st.booleans(),
    st.text(max_size=6),
    st.sampled_from(["walker", "waypoints", "open", "corridor", "snod", "nod", "agree", "RL",
                     "head_on", "diffdrive", "controller_params.k_z", "robots[0].heading"]),
)  # fmt: skip
KEYS = st.one_of(st.sampled_from(NAMES), st.text(max_size=4))
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(KEYS, inner, max_size=4)),
    max_leaves=20,
)
TABLES = st.dictionaries(KEYS, VALUES, max_size=6)
ROBOT = {"start": [0.0, 0.0], "heading": 0.0, "goal": [5.0, 0.0]}


@st.composite
def scenarios(draw: st.DrawFn) -> dict:
    """A valid scenario with random tables written over some of its parts."""
    doc: dict = {"world": "open", "duration": 2.0, "robots": [dict(ROBOT)]}
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.sampled_from(["physics", "controller_params", "network", "robot",
                                      "humans", "expect", "top"]))  # fmt: skip
        table = draw(TABLES)
        if where == "robot":
            doc["robots"][0].update(table)
        elif where == "humans":
            kind = draw(st.sampled_from(["walker", "waypoints"]))
            doc["humans"] = [{"type": kind, "start": [3.0, 3.0], **table}]
        elif where == "expect":
            doc["expect"] = {"snod": table}
        elif where == "top":
            doc.update(table)
        else:
            doc[where] = table
    return doc


@st.composite
def campaigns(draw: st.DrawFn) -> dict:
    """A valid campaign with random values for some of its keys."""
    family = draw(st.sampled_from(["sharp_turn", "head_on", "crowd"]))
    doc: dict = {"family": family, "variants": [{"name": "a", "controller": "snod"}]}
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.sampled_from(["family_params", "base", "randomize", "variants",
                                      "samples", "seed", "description"]))  # fmt: skip
        value = draw(VALUES)
        if where == "variants":
            doc["variants"].append({**value, "name": "b"} if isinstance(value, dict) else value)
        else:
            doc[where] = value
    return doc


def _only_input_errors(parse, doc: dict) -> None:
    try:
        parse(doc)
    except InputError as err:
        assert "\n" not in str(err)


def _as_file(load, doc: dict, suffix: str = ".toml") -> None:
    try:
        text = toml_text(doc)
    except TypeError:  # a key TOML cannot hold: nothing to write
        return
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"doc{suffix}"
        path.write_text(text, encoding="utf-8")
        _only_input_errors(lambda _: load(str(path)), doc)


PROPERTY = settings(
    max_examples=150,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@PROPERTY
@given(st.one_of(TABLES, scenarios()))
def test_the_scenario_loader_raises_only_input_errors(doc: dict) -> None:
    _only_input_errors(lambda d: parse_scenario(d, "random.toml", "random"), doc)
    _as_file(load_scenario, doc)


@PROPERTY
@given(st.one_of(TABLES, campaigns()))
def test_the_campaign_loader_raises_only_input_errors(doc: dict) -> None:
    _only_input_errors(lambda d: parse_campaign(d, "random.toml", "random"), doc)
    _as_file(load_campaign, doc)


def test_the_strategies_reach_valid_documents() -> None:
    """The property tests do not only exercise rejections: the base documents are valid."""
    parse_scenario({"world": "open", "duration": 2.0, "robots": [dict(ROBOT)]}, "f", "f")
    parse_campaign({"family": "head_on", "variants": [{"name": "a", "controller": "snod"}]},
                   "f", "f")  # fmt: skip
    assert math.isfinite(ROBOT["goal"][0])
