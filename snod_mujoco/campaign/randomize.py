"""A campaign file's `[randomize]` table, checked at load against what every sample must be.

    [randomize]
    "robots[0].heading" = { uniform = [-0.2, 0.2] }
    "physics.timestep" = { choice = [0.002, 0.004] }

Each entry names one scenario field by its dotted path (`field_paths.scenario_field`: names,
indexes into fixed-size arrays, the field's range, including the ranges `__post_init__`
checks: positions within +-10 km, headings within +-1000 rad) and its distribution's support
must stay in that range (`Domain.problem`). Then `check_randomized` refuses what would fail
every sample that draws it, instead of leaving a campaign of failed rows:

- timing: the physics timestep must divide the control period, the duration be a whole number
  of control periods within the caps (`limits.run_periods`), a period take at most
  `limits.MAX_RK4_STEPS` RK4 steps of `ode_dt`. A continuous distribution over any of these
  almost never does: refused (use choice). Every combination of the choices with the fixed
  values (`[base]`, the campaign timestep, the defaults; the first `_COMBINATIONS`) is checked.
- robot starts and goals that leave the floor of the campaign's world (each `world` choice,
  else `[base] world`, else the family's): its plane geoms' extent, as `sim.placement`
  checks a scenario's.

The family's world and duration are those its generator writes (`family_fixed`: no shipped
family draws them).
- robot models that do not exist.

That an indexed robot or human exists, and what depends on the family's own draws (a human
starting on the robot), is checked per sample.
"""

from __future__ import annotations

import functools
import itertools
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from snod_mujoco.campaign.distributions import (
    Distribution,
    Domain,
    Normal,
    Uniform,
    parse_distribution,
)
from snod_mujoco.campaign.families import Draws, Family
from snod_mujoco.campaign.field_paths import scenario_field
from snod_mujoco.campaign.timestep import CAMPAIGN_TIMESTEP
from snod_mujoco.campaign.variants import Variant
from snod_mujoco.control import ControllerParams
from snod_mujoco.core.errors import FieldError, InputError
from snod_mujoco.core.limits import check_rk4_steps, run_periods
from snod_mujoco.scenario.controller_tables import read_tables
from snod_mujoco.scenario.load import DEFAULT_CONTROLLER, Physics, parse_world
from snod_mujoco.scenario.write import key
from snod_mujoco.world.worlds import world_label

_TIMING = ("physics.timestep", "physics.control_period", "duration", "controller_params.ode_dt")
_COMBINATIONS = 100_000  # timing combinations checked at most (choices of a 4 MiB file)


@dataclass(frozen=True)
class Randomized:
    """A `[randomize]` entry: the path as written, its parsed keys, distribution and domain."""

    path: str
    keys: tuple[str | int, ...]
    dist: Distribution
    domain: Domain

    @property
    def where(self) -> str:
        """The entry's field in the campaign file, e.g. `randomize."robots[0].heading"`."""
        return f"randomize.{key(self.path)}"


def parse_randomized(path: str, value: Any, file: str) -> Randomized:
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


def _span(dist: Distribution) -> tuple[float, float]:
    """The least and the largest number `dist` can draw."""
    support = dist.support()
    if isinstance(dist, Uniform | Normal):
        return support[0], support[1]
    return min(support), max(support)


def _continuous(dist: Distribution) -> bool:
    lo, hi = _span(dist) if isinstance(dist, Uniform | Normal) else (0.0, 0.0)
    return lo < hi


def family_fixed(family: Family, dists: Mapping[str, Distribution]) -> dict[str, Any]:
    """The `world` and `duration` the family's generator writes, from one draw of `dists`
    (empty if that draw fails: then the samples say what is wrong)."""
    import numpy as np

    draws = Draws(np.random.default_rng(0), dists, family, ControllerParams().task.cruise_speed)
    try:
        part = family.generate(draws)
    except InputError:
        return {}
    return {k: part[k] for k in ("world", "duration") if k in part}


def check_randomized(
    randomize: Sequence[Randomized],
    base: Mapping[str, Any],
    variants: Sequence[Variant],
    family: Mapping[str, Any],
    file: str,
) -> None:
    """Refuse what no sample could pass (module docstring); `family`: `family_fixed`.
    InputError naming the field."""
    _timing(randomize, {**family, **base}, variants, file)
    _floor(randomize, {**family, **base}, file)
    for r in randomize:
        if r.keys[0] == "robots" and r.keys[2:] == ("model",):
            from snod_mujoco.world.robots import robot_folder

            for model in r.dist.support():
                try:
                    robot_folder(str(model))
                except InputError as err:
                    raise InputError(file, r.where, f"{model!r}: {err.what}") from None


_CONTINUOUS = {
    "physics.timestep": "draws timesteps that almost never divide the control period",
    "physics.control_period": "draws control periods that are almost never a whole number of "
    "timesteps",
    "duration": "draws durations that are almost never a whole number of control periods",
    "controller_params.ode_dt": "",  # any ode_dt works: only its RK4 steps are checked
}


def _timing(
    randomize: Sequence[Randomized], base: Mapping[str, Any], variants: Sequence[Variant], file: str
) -> None:
    """Every combination of timestep, control period, duration and ode_dt a sample or a variant
    may have is one a scenario accepts."""
    physics = base.get("physics", {})
    opinion = read_tables(base, base.get("controller", DEFAULT_CONTROLLER), file).opinion
    fixed = {
        "physics.timestep": physics.get("timestep", CAMPAIGN_TIMESTEP),
        "physics.control_period": physics.get("control_period", Physics().control_period),
        "duration": base.get("duration"),  # None: the family's draw failed
        "controller_params.ode_dt": opinion.ode_dt,
    }
    options: dict[str, list[tuple[Any, str | None]]] = {k: [(v, None)] for k, v in fixed.items()}
    for r in randomize:
        if r.path in _TIMING:
            if _CONTINUOUS[r.path] and _continuous(r.dist):
                kind = type(r.dist).__name__.lower()
                raise InputError(file, r.where, f"a {kind} {_CONTINUOUS[r.path]}: use choice")
            options[r.path] = [(v, r.where) for v in sorted(set(r.dist.support()))]
    own = [
        (v.params["ode_dt"], f"{v.where}.{'sweep' if 'ode_dt' in v.swept else 'params'}.ode_dt")
        for v in variants
        if "ode_dt" in v.params
    ]
    if own:  # the base's ode_dt only for the variants that do not set their own
        keep = len(own) < len(variants)
        options["controller_params.ode_dt"] = own + options["controller_params.ode_dt"] * keep
    if all(w is None for opts in options.values() for _, w in opts):
        return  # the base alone: `spec._base` checked it as a scenario
    combos = itertools.product(*(options[k] for k in _TIMING))
    for (ts, ts_w), (period, cp_w), (duration, d_w), (ode, ode_w) in itertools.islice(
        combos, _COMBINATIONS
    ):
        if ts_w is cp_w is d_w is ode_w is None:
            continue
        try:
            substeps = Physics(timestep=ts, control_period=period).substeps
        except FieldError:
            what = f"a timestep of {ts:g} s does not divide the control period of {period:g} s"
            raise InputError(file, ts_w or cp_w or "", what) from None
        if duration is not None and (d_w or cp_w or ts_w):
            run_periods(duration, period, substeps, file, d_w or cp_w or ts_w or "")
        if ode_w or cp_w:
            check_rk4_steps(period, ode, file, ode_w or cp_w or "")


@functools.cache
def _shipped_floor(world: str) -> tuple[float, float, float, float] | None:
    import mujoco

    from snod_mujoco.world.extent import floor_extent
    from snod_mujoco.world.worlds import world_path

    model = mujoco.MjModel.from_xml_path(str(world_path(world)))
    return floor_extent(types.SimpleNamespace(model=model))  # it reads the model only


def floor_of(world: Any, file: str = "") -> tuple[float, float, float, float] | None:
    """(x_min, x_max, y_min, y_max) [m] of a world's floor: a shipped world's (`placement.
    floor_extent` of the world compiled alone; None when it has no floor of finite size), or a
    `[world]` table's (its world type's layout, no MuJoCo)."""
    if isinstance(world, Mapping):
        return parse_world(world, file).layout().floor  # type: ignore[no-any-return]
    return _shipped_floor(str(world))


def _floor(randomize: Sequence[Randomized], base: Mapping[str, Any], file: str) -> None:
    """Robot starts and goals drawn within the floor of every world a sample may have."""
    placed = [r for r in randomize if r.keys[0] == "robots" and r.keys[2] in ("start", "goal")]
    if not placed:
        return
    chosen = next((r.dist for r in randomize if r.path == "world"), None)
    worlds = chosen.support() if chosen else (base.get("world"),)
    for world in filter(None, worlds):
        extent = floor_of(world, file)
        if extent is None:
            continue
        for r in placed:
            axis = int(r.keys[3])
            lo, hi = extent[2 * axis], extent[2 * axis + 1]
            a, b = _span(r.dist)
            if a < lo or b > hi:
                c, drawn = "xy"[axis], f"{a:g}" if a == b else f"[{a:g}, {b:g}]"
                raise InputError(
                    file,
                    r.where,
                    f"draws {c} = {drawn} m, off the floor of world "
                    f"{world_label(world)!r}: {c} in [{lo:g}, {hi:g}] m",
                )
