"""Campaign files: a family of encounters, its distributions, and the controller variants.

A campaign file (TOML; shipped ones in `scenarios/campaigns/`, not listed by `snod list`):

    description = "..."                  optional
    family = "sharp_turn"                required: a key of `families.FAMILIES`
    samples = 200                        integer >= 1 (default 200)
    seed = 1                             integer >= 0 (default 0)

    [family_params]                      optional: override a family parameter's default
    speed = { uniform = [0.6, 1.5] }     distribution (`distributions` module docstring: uniform,
    side = "left"                        choice, normal with min/max, or a constant); it must stay
                                         in the parameter's domain (`FamilyParam.domain`)
    [base]                               optional: fixed scenario fields of every sample, as in a
    duration = 35.0                      scenario file (`description`, `world`, `duration`,
    [base.controller_params]             `seed`, `controller`, `[physics]`, `[controller_params]`,
    k_z = 3.0                            `[network]`; the family owns robots and humans)
    [randomize]                          optional: scenario fields drawn directly, by dotted path
    "controller_params.k_z" = { normal = [2.5, 0.3], min = 1.5, max = 3.5 }
    "robots[0].heading" = { uniform = [-0.2, 0.2] }
    "humans[0].start[1]" = { choice = [-0.5, 0.0, 0.5] }

    [[variants]]                         at least one; names unique, file order kept
    name = "nod"                         [A-Za-z0-9_.+-]+
    controller = "nod"                   a registered controller (`control.controller_names()`)
                                         or a peer planner (`baselines.PEERS`: navground_hl,
                                         navground_orca, navground_hrvo; extra `navground`,
                                         without which the runner skips the variant)
    params = { u0 = 0.7 }                optional: `ControllerParams` overrides (a peer takes
                                         only `baselines.PEER_PARAMS`: cruise_speed,
                                         goal_tolerance)
    sweep = { nod_Ku = [0.4, 0.6] }      optional: one variant per value (per combination, if
                                         several fields), named <name>_<field><value>, the name
                                         once: nod_Ku0.4, nod_Ku0.6; snod + Kus -> snod_Kus16

A sample is the family's document, then `[base]` (scalars replace, tables merge key by key), then
`[randomize]` in file order (`sampling.sample`). Without `seed` in `[base]`, each sample gets its
own opinion-noise seed. A `[randomize]` path is checked against the scenario fields when the file
is loaded (names, indexes into fixed-size arrays, the field's range against the distribution's
support); that an indexed robot or human exists is checked per sample. Every problem is an
`InputError(file, field, what)` with the dotted field, e.g.
`randomize."controller_params.k_z".normal`.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snod_mujoco.baselines import PEER_PARAMS, is_peer, missing_extra, peer_names
from snod_mujoco.campaign.distributions import (
    Distribution,
    Domain,
    parse_distribution,
    scenario_field,
)
from snod_mujoco.campaign.families import FAMILIES
from snod_mujoco.control import ControllerParams, controller_names
from snod_mujoco.errors import FieldError, InputError
from snod_mujoco.fields import range_problem
from snod_mujoco.limits import MAX_SAMPLES, MAX_SEED
from snod_mujoco.resources import scenarios_dir
from snod_mujoco.scenario import Scenario, parse_scenario, read_toml

_TOP = ("description", "family", "samples", "seed", "family_params", "base", "randomize",
        "variants")  # fmt: skip
_BASE = ("description", "world", "duration", "seed", "controller", "physics",
         "controller_params", "network")  # fmt: skip
_VARIANT = ("name", "controller", "params", "sweep")
_NAME = re.compile(r"[A-Za-z0-9_.+-]+")
_CP_FIELDS = {f.name: f for f in dataclasses.fields(ControllerParams)}


def key(k: str) -> str:
    """A TOML key as written in a field path: bare if it can be, else quoted."""
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else '"' + k.replace('"', '\\"') + '"'


@dataclass(frozen=True)
class Variant:
    """A controller and its parameter overrides, run on every sample of the campaign.

    Attributes:
        name: unique in the campaign, e.g. "nod_Ku0.6".
        controller: a registered controller name, or a peer's (`baselines.PEERS`).
        params: `ControllerParams` overrides, field -> value.
        source: the campaign file, and `where` the variant's table in it (for errors).
        table: the `name` of its [[variants]] table ("nod" for nod_Ku0.4; its own name when
            the table has no sweep).
    """

    name: str
    controller: str
    params: dict[str, float] = field(default_factory=dict, hash=False)
    source: str = ""
    where: str = ""
    table: str = ""

    def apply(self, scenario: Scenario) -> Scenario:
        """A copy of `scenario` run by this variant (controller, controller_params updated)."""
        try:
            cp = dataclasses.replace(scenario.controller_params, **self.params)
        except FieldError as err:
            what = f"{err.what} (variant {self.name} on {scenario.name})"
            raise InputError(self.source, f"{self.where}.params.{err.field}", what) from None
        return dataclasses.replace(scenario, controller=self.controller, controller_params=cp)


@dataclass(frozen=True)
class Randomized:
    """A `[randomize]` entry: the path as written, its parsed keys, distribution and domain."""

    path: str
    keys: tuple[str | int, ...]
    dist: Distribution
    domain: Domain


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file (module docstring).

    Attributes:
        name: the file stem. family: a key of FAMILIES. samples: >= 1. seed: >= 0.
        variants: in file order, sweeps expanded. source: the file's path.
        family_params: every parameter of the family -> its distribution (defaults resolved).
        base: the `[base]` table. randomize: the `[randomize]` entries, in file order.
    """

    name: str
    family: str
    samples: int
    seed: int
    variants: tuple[Variant, ...]
    source: str
    description: str
    family_params: Mapping[str, Distribution] = field(hash=False)
    base: Mapping[str, Any] = field(hash=False)
    randomize: tuple[Randomized, ...]

    def variant(self, name: str) -> Variant:
        """The variant called `name` (InputError listing the names if there is none)."""
        for v in self.variants:
            if v.name == name:
                return v
        valid = ", ".join(v.name for v in self.variants)
        raise InputError(self.source, "variants", f"no variant {name!r} (valid: {valid})")

    def select(self, names: Sequence[str] | None, field: str = "variants") -> tuple[Variant, ...]:
        """The variants called `names` (None: all), in file order. A name is a variant's (after
        sweep expansion: nod_Ku0.4) or, when no variant has it, a [[variants]] table's: every
        variant of its sweep (nod: nod_Ku0.4, nod_Ku0.6, ...). An unknown name is an
        InputError (`field`) listing the valid ones."""
        if names is None:
            return self.variants
        own = {v.name for v in self.variants}
        chosen: set[str] = set()
        for name in names:
            members = {name} if name in own else {v.name for v in self.variants if v.table == name}
            if not members:
                tables = sorted({v.table for v in self.variants if v.table not in own})
                valid = ", ".join(v.name for v in self.variants)
                sweeps = f"; or a sweep's table: {', '.join(tables)}" if tables else ""
                raise InputError(self.source, field, f"no variant {name!r} in {self.name} "
                                 f"(valid: {valid}{sweeps})")  # fmt: skip
            chosen |= members
        return tuple(v for v in self.variants if v.name in chosen)

    def runnable(self, variants: Sequence[Variant]) -> tuple[tuple[Variant, ...], dict[str, str]]:
        """(the variants that can run here, {name: the missing extra} of those that cannot)."""
        missing = {v.name: extra for v in variants if (extra := missing_extra(v.controller))}
        return tuple(v for v in variants if v.name not in missing), missing


def _int(data: Mapping[str, Any], name: str, default: int, low: int, high: int, file: str) -> int:
    value = data.get(name, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(file, name, f"expected an integer, got {type(value).__name__}")
    if not low <= value <= high:
        shown = value if abs(value).bit_length() <= 80 else f"a {value.bit_length()}-bit integer"
        bound = f">= {low}" if value < low else f"<= {high}"
        raise InputError(file, name, f"{shown} is out of range: must be {bound}")
    return value


def _table(data: Mapping[str, Any], name: str, file: str) -> Mapping[str, Any]:
    value = data.get(name, {})
    if not isinstance(value, Mapping):
        raise InputError(file, name, f"expected a table, got {type(value).__name__}")
    return value


def _family_params(raw: Mapping[str, Any], family: str, file: str) -> dict[str, Distribution]:
    spec = FAMILIES[family]
    out = spec.defaults
    for name, value in raw.items():
        where = f"family_params.{key(name)}"
        if name not in spec.params:
            valid = ", ".join(spec.params)
            raise InputError(file, where, f"{family} has no such parameter (valid: {valid})")
        dist = parse_distribution(value, file, where)
        problem = spec.params[name].domain.problem(dist)
        if problem is not None:
            raise InputError(file, where, problem)
        out[name] = dist
    return out


def _base(raw: Mapping[str, Any], file: str) -> dict[str, Any]:
    for name in raw:
        if name not in _BASE:
            hint = " (the family sets robots and humans: use [randomize])" * (
                name in ("robots", "humans")
            )
            raise InputError(file, f"base.{key(name)}", f"not allowed{hint} (valid: "
                             f"{', '.join(_BASE)})")  # fmt: skip
    probe = {"world": "open", "duration": 1.0, **raw}
    probe["robots"] = [{"start": [0.0, 0.0], "heading": 0.0, "goal": [1.0, 0.0]}]
    try:
        parse_scenario(probe, file, "base")
    except InputError as err:
        raise InputError(file, f"base.{err.field}", err.what) from None
    return dict(raw)


def _randomized(path: str, value: Any, file: str) -> Randomized:
    """Parse and check one `[randomize]` entry against the scenario's fields."""
    where = f"randomize.{key(path)}"
    try:
        keys, domain = scenario_field(path)
    except ValueError as err:
        raise InputError(file, where, str(err)) from None
    dist = parse_distribution(value, file, where)
    problem = domain.problem(dist)
    if problem is not None:
        raise InputError(file, where, problem)
    return Randomized(path, keys, dist, domain)


def _swept_name(name: str, chosen: Mapping[str, float]) -> str:
    """nod + {nod_Ku: 0.4} -> nod_Ku0.4; snod + {Kus: 16} -> snod_Kus16 (the name once)."""
    out = name
    for k, v in chosen.items():
        out += (k[len(name) :] if k.startswith(f"{name}_") else f"_{k}") + f"{v:g}"
    return out


def _variants(raw: Any, base_cp: Mapping[str, Any], file: str) -> tuple[Variant, ...]:
    if not isinstance(raw, list) or not raw:
        raise InputError(file, "variants", "a campaign needs at least one [[variants]] table")
    out: list[Variant] = []
    for i, entry in enumerate(raw):
        where = f"variants[{i}]"
        if not isinstance(entry, Mapping):
            raise InputError(file, where, "expected a table [[variants]]")
        for k in entry:
            if k not in _VARIANT:
                raise InputError(file, f"{where}.{key(k)}", f"unknown field (valid: "
                                 f"{', '.join(_VARIANT)})")  # fmt: skip
        for k in ("name", "controller"):
            if not isinstance(entry.get(k), str):
                raise InputError(file, f"{where}.{k}", f"expected a string, got {entry.get(k)!r}")
        name, controller = entry["name"], entry["controller"]
        if not _NAME.fullmatch(name):
            raise InputError(file, f"{where}.name", f"{name!r}: use letters, digits, _ . + -")
        _check_controller(controller, file, f"{where}.controller")
        params = _numbers(entry.get("params", {}), file, f"{where}.params", single=True)
        sweep = _numbers(entry.get("sweep", {}), file, f"{where}.sweep", single=False)
        if is_peer(controller):
            _peer_fields(controller, params, sweep, file, where)
        combos = itertools.product(*sweep.values()) if sweep else [()]
        for combo in combos:
            chosen = dict(zip(sweep, combo, strict=True))
            variant = Variant(_swept_name(name, chosen), controller, {**params, **chosen},
                              file, where, name)  # fmt: skip
            try:
                ControllerParams(**{**base_cp, **variant.params})
            except FieldError as err:
                section = "sweep" if err.field in chosen else "params"
                raise InputError(file, f"{where}.{section}.{err.field}", err.what) from None
            out.append(variant)
    seen: set[str] = set()
    for v in out:
        if v.name in seen:
            raise InputError(file, f"{v.where}.name", f"duplicate variant name {v.name!r}")
        seen.add(v.name)
    return tuple(out)


def _check_controller(controller: str, file: str, where: str) -> None:
    """A variant's controller: one of ours or a peer's (a peer whose extra is missing is valid:
    the runner skips it, `Campaign.runnable`)."""
    valid = (*controller_names(), *peer_names())
    if controller not in valid:
        raise InputError(file, where, f"{controller!r} is not one of {', '.join(valid)}")


def _peer_fields(controller: str, params: Mapping[str, Any], sweep: Mapping[str, Any],
                 file: str, where: str) -> None:  # fmt: skip
    """A peer variant may set or sweep only the parameters a peer reads (`PEER_PARAMS`)."""
    for section, fields in (("params", params), ("sweep", sweep)):
        for name in fields:
            if name not in PEER_PARAMS:
                raise InputError(file, f"{where}.{section}.{key(name)}", f"the peer "
                                 f"{controller!r} uses only {', '.join(PEER_PARAMS)}")  # fmt: skip


def _numbers(raw: Any, file: str, where: str, *, single: bool) -> dict[str, Any]:
    """`params` (field -> number) or `sweep` (field -> non-empty array of numbers), checked."""
    if not isinstance(raw, Mapping):
        raise InputError(file, where, f"expected a table, got {type(raw).__name__}")
    out: dict[str, Any] = {}
    for name, value in raw.items():
        here = f"{where}.{key(name)}"
        if name not in _CP_FIELDS:
            valid = ", ".join(_CP_FIELDS)
            raise InputError(file, here, f"not a controller parameter (valid: {valid})")
        values = [value] if single else value
        if not single and (not isinstance(value, list) or not value):
            raise InputError(file, here, f"expected a non-empty array of numbers, got {value!r}")
        for j, v in enumerate(values):
            at = here if single else f"{here}[{j}]"
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise InputError(file, at, f"expected a number, got {v!r}")
            problem = range_problem(float(v), _CP_FIELDS[name].metadata)
            if problem is not None:
                raise InputError(file, at, problem)
        out[name] = float(value) if single else [float(v) for v in value]
    return out


def parse_campaign(data: Mapping[str, Any], file: str, name: str) -> Campaign:
    """Validate a parsed campaign document into a Campaign."""
    for k in data:
        if k not in _TOP:
            raise InputError(file, key(k), f"unknown field (valid: {', '.join(_TOP)})")
    family, valid = data.get("family"), ", ".join(FAMILIES)
    if family is None:
        raise InputError(file, "family", f"missing required field (valid: {valid})")
    if not isinstance(family, str) or family not in FAMILIES:
        raise InputError(file, "family", f"unknown family {family!r} (valid: {valid})")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError(file, "description", f"expected a string, got {description!r}")
    base = _base(_table(data, "base", file), file)
    randomize = tuple(
        _randomized(path, value, file) for path, value in _table(data, "randomize", file).items()
    )
    fparams = _family_params(_table(data, "family_params", file), family, file)
    for r in randomize:
        if r.path in fparams:
            raise InputError(file, f"randomize.{key(r.path)}", f"clashes with the {family} "
                             "parameter of that name")  # fmt: skip
    return Campaign(
        name=name,
        family=family,
        samples=_int(data, "samples", 200, 1, MAX_SAMPLES, file),
        seed=_int(data, "seed", 0, 0, MAX_SEED, file),
        variants=_variants(data.get("variants"), base.get("controller_params", {}), file),
        source=file,
        description=description,
        family_params=fparams,
        base=base,
        randomize=randomize,
    )


def campaigns_dir() -> Path:
    """The folder of the shipped campaign files (`scenarios/campaigns/`)."""
    return scenarios_dir() / "campaigns"


def campaign_names() -> list[str]:
    """Names of the shipped campaigns, sorted."""
    return sorted(p.stem for p in campaigns_dir().glob("*.toml"))


def load_campaign(campaign: str | Path) -> Campaign:
    """Load and validate a campaign file by path, or a shipped campaign by name (the file stem
    in `campaigns_dir()`, found from any working directory). Neither: an InputError (field
    `campaign`) listing the shipped names."""
    path = Path(campaign)
    if not path.is_file() and path.suffix != ".toml" and path.name == str(campaign):
        shipped = campaigns_dir() / f"{campaign}.toml"
        path = shipped if shipped.is_file() else path
    if not path.is_file():
        what = "is a directory" if path.is_dir() else "no such file"
        valid = ", ".join(campaign_names())
        raise InputError(str(campaign), "campaign", f"{what}, and no shipped campaign of that "
                         f"name (shipped: {valid})")  # fmt: skip
    return parse_campaign(read_toml(path), str(path), path.stem)
