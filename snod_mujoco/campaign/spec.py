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
    k_z = 3.0                            `[controllers.<name>]`, `[network]`; the family owns
                                         robots and humans)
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
    params = { u0 = 0.7 }                optional: the variant's controller's fields, by their
                                         `[controller_params]` names (a peer takes only
                                         `baselines.PEER_PARAMS`: cruise_speed, goal_tolerance)
    sweep = { nod_Ku = [0.4, 0.6] }      optional: one variant per value (per combination, if
                                         several fields), named <name>_<field><value>, the name
                                         once: nod_Ku0.4, nod_Ku0.6; snod + Kus -> snod_Kus16

A sample is the family's document, then `[base]` (scalars replace, tables merge key by key), then
`[randomize]` in file order (`sampling.sample`). Without `seed` in `[base]`, each sample gets its
own opinion-noise seed. A `[randomize]` path is checked against the scenario fields when the file
is loaded (names, indexes into fixed-size arrays, the field's range against the distribution's
support), and so is what every sample must pass (`randomize` module: timing, the floor, robot
models); that an indexed robot or human exists is checked per sample. `[[variants]]` are the
`variants` module's. At most `limits.MAX_VARIANTS` variants and `limits.MAX_EPISODES` samples x
variants. Every problem is an `InputError(file, field, what)` with the dotted field, e.g.
`randomize."controller_params.k_z".normal`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snod_mujoco.baselines import missing_extra
from snod_mujoco.campaign.distributions import (
    Distribution,
    parse_distribution,
)
from snod_mujoco.campaign.families import FAMILIES
from snod_mujoco.campaign.randomize import (
    Randomized,
    check_randomized,
    family_fixed,
    parse_randomized,
)
from snod_mujoco.campaign.variants import Variant, parse_variants
from snod_mujoco.core.errors import InputError
from snod_mujoco.core.limits import MAX_EPISODES, MAX_SAMPLES, MAX_SEED
from snod_mujoco.io.resources import scenarios_dir
from snod_mujoco.scenario.load import parse_scenario, read_toml
from snod_mujoco.scenario.write import key

_TOP = (
    "description",
    "family",
    "samples",
    "seed",
    "family_params",
    "base",
    "randomize",
    "variants",
)
_BASE = (
    "description",
    "world",
    "duration",
    "seed",
    "controller",
    "physics",
    "controller_params",
    "controllers",
    "network",
)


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
                raise InputError(
                    self.source,
                    field,
                    f"no variant {name!r} in {self.name} (valid: {valid}{sweeps})",
                )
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
            raise InputError(
                file, f"base.{key(name)}", f"not allowed{hint} (valid: {', '.join(_BASE)})"
            )
    probe = {"world": "open", "duration": 1.0, **raw}
    probe["robots"] = [{"start": [0.0, 0.0], "heading": 0.0, "goal": [1.0, 0.0]}]
    try:
        parse_scenario(probe, file, "base")
    except InputError as err:
        raise InputError(file, f"base.{err.field}", err.what) from None
    return dict(raw)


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
        parse_randomized(path, value, file)
        for path, value in _table(data, "randomize", file).items()
    )
    fparams = _family_params(_table(data, "family_params", file), family, file)
    for r in randomize:
        if r.path in fparams:
            raise InputError(
                file,
                f"randomize.{key(r.path)}",
                f"clashes with the {family} parameter of that name",
            )
    samples = _int(data, "samples", 200, 1, MAX_SAMPLES, file)
    variants = parse_variants(data.get("variants"), base, file)
    if samples * len(variants) > MAX_EPISODES:
        raise InputError(
            file,
            "samples",
            f"{samples} samples x {len(variants)} variants = "
            f"{samples * len(variants)} episodes: a campaign has at most "
            f"{MAX_EPISODES}",
        )
    check_randomized(randomize, base, variants, family_fixed(FAMILIES[family], fparams), file)
    return Campaign(
        name=name,
        family=family,
        samples=samples,
        seed=_int(data, "seed", 0, 0, MAX_SEED, file),
        variants=variants,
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
        what = (
            "is a directory"
            if path.is_dir()
            else "is not a regular file"
            if path.exists()
            else "no such file"
        )
        valid = ", ".join(campaign_names())
        raise InputError(
            str(campaign),
            "campaign",
            f"{what}, and no shipped campaign of that name (shipped: {valid})",
        )
    return parse_campaign(read_toml(path), str(path), path.stem)
