"""Distributions declared in campaign files, and the domains they must stay inside.

A distribution is written in TOML as a one-kind table or a bare value:

    { uniform = [lo, hi] }                    a real number in [lo, hi], lo <= hi
    { choice = [a, b, ...] }                  one of the values, equally likely (numbers or strings)
    { normal = [mean, std], min = .., max = .. }
                                              a normal number; with bounds, *redrawn* within them
                                              (the truncated normal, drawn exactly by inverting the
                                              CDF: one uniform number, no clipping, no retries)
    0.8   or   "left"                         a constant

Each draw of a non-constant distribution consumes one number of the generator's stream; a
constant consumes none. A `Domain` says what a target accepts (real, integer or string values,
bounds, choices); `Domain.problem(dist)` rejects a distribution whose *support* leaves it, so a
bad campaign fails when it is loaded, not at sample 137 (`field_paths.scenario_field` gives the
domain of a scenario field named by a dotted path).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from snod_mujoco.core.errors import InputError

Value = float | int | str
KINDS = ("choice", "normal", "uniform")
_TINY = 5e-324  # the smallest positive float


@dataclass(frozen=True)
class Constant:
    """Always `value`."""

    value: Value

    def draw(self, rng: np.random.Generator) -> Value:
        """The constant (consumes nothing from `rng`)."""
        return self.value

    def support(self) -> tuple[Value, ...] | tuple[float, float]:
        """The values it can take: `(value,)`."""
        return (self.value,)


@dataclass(frozen=True)
class Uniform:
    """A real number uniform on [lo, hi]."""

    lo: float
    hi: float

    def draw(self, rng: np.random.Generator) -> float:
        """One draw in [lo, hi]."""
        return float(rng.uniform(self.lo, self.hi))

    def support(self) -> tuple[float, float]:
        """(lo, hi)."""
        return (self.lo, self.hi)


@dataclass(frozen=True)
class Choice:
    """One of `values`, each with probability 1 / len(values)."""

    values: tuple[Value, ...]

    def draw(self, rng: np.random.Generator) -> Value:
        """One of the values (the Python value itself, not a numpy scalar)."""
        return self.values[int(rng.integers(len(self.values)))]

    def support(self) -> tuple[Value, ...]:
        """The values."""
        return self.values


@dataclass(frozen=True)
class Normal:
    """Normal(mean, std), truncated to [min, max] (a bound may be absent: infinite)."""

    mean: float
    std: float
    min: float = -math.inf
    max: float = math.inf

    def draw(self, rng: np.random.Generator) -> float:
        """One draw within [min, max]: `scipy.stats.truncnorm`'s inverse CDF of one uniform
        number (exact in the far tails too; one number of the stream, as every distribution)."""
        from scipy.stats import truncnorm  # here: scipy costs 0.2-0.5 s to import

        u = max(float(rng.uniform()), _TINY)  # [0, 1) -> (0, 1): an open tail's ppf(0) is -inf
        if self.std == 0.0:
            return self.mean
        a, b = (self.min - self.mean) / self.std, (self.max - self.mean) / self.std
        if not a < b:  # min == max, or a range too narrow to tell apart at this scale
            return self.min
        x = float(truncnorm.ppf(u, a, b))
        return float(min(max(self.mean + self.std * x, self.min), self.max))

    def support(self) -> tuple[float, float]:
        """(min, max), infinite where unbounded; (mean, mean) for std 0, which always draws
        its mean (a constant that still takes one number of the stream)."""
        return (self.mean, self.mean) if self.std == 0.0 else (self.min, self.max)


Distribution = Constant | Uniform | Choice | Normal


def _shown(x: float) -> str:
    """A bound in words: an integer whole (2^63 - 1), a float as `:g` writes it."""
    return str(x) if isinstance(x, int) else f"{x:g}"


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def _finite_pair(value: Any, file: str, where: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2 or not all(map(_is_number, value)):
        raise InputError(file, where, f"expected two numbers, got {value!r}")
    if not all(math.isfinite(v) for v in value):
        raise InputError(file, where, f"expected finite numbers, got {value!r}")
    return float(value[0]), float(value[1])


def parse_distribution(value: Any, file: str, where: str) -> Distribution:
    """A distribution from its TOML form (module docstring); InputError naming `where`."""
    if isinstance(value, str) or _is_number(value):
        if _is_number(value) and not math.isfinite(value):
            raise InputError(file, where, f"{value!r} is not a finite number")
        return Constant(value)
    if not isinstance(value, Mapping):
        raise InputError(file, where, f"expected a distribution table or a constant, got {value!r}")
    kinds = [k for k in value if k in KINDS]
    for key in value:
        if key not in (*KINDS, "min", "max"):
            valid = ", ".join(KINDS)
            raise InputError(
                file,
                f"{where}.{key}",
                f"unknown distribution kind (valid: {valid}; normal also takes min and max)",
            )
    if len(kinds) != 1:
        raise InputError(file, where, f"give exactly one of {', '.join(KINDS)}, got {kinds}")
    kind = kinds[0]
    here = f"{where}.{kind}"
    if kind != "normal" and ("min" in value or "max" in value):
        bound = "min" if "min" in value else "max"
        raise InputError(file, f"{where}.{bound}", f"only a normal takes bounds, not a {kind}")
    if kind == "uniform":
        lo, hi = _finite_pair(value[kind], file, here)
        if lo > hi:
            raise InputError(file, here, f"lo {lo} > hi {hi}")
        return Uniform(lo, hi)
    if kind == "choice":
        options = value[kind]
        if not isinstance(options, list) or not options:
            raise InputError(file, here, f"expected a non-empty array, got {options!r}")
        numbers, strings = all(map(_is_number, options)), all(isinstance(o, str) for o in options)
        if not (numbers or strings):
            raise InputError(file, here, f"expected all numbers or all strings, got {options!r}")
        if numbers and not all(math.isfinite(o) for o in options):
            raise InputError(file, here, f"expected finite numbers, got {options!r}")
        return Choice(tuple(options))
    mean, std = _finite_pair(value[kind], file, here)
    if std < 0:
        raise InputError(file, here, f"std {std} < 0")
    bounds = {}
    for name in ("min", "max"):
        if name in value:
            b = value[name]
            if not _is_number(b) or not math.isfinite(b):
                raise InputError(file, f"{where}.{name}", f"expected a finite number, got {b!r}")
            bounds[name] = float(b)
    dist = Normal(mean, std, **bounds)
    if dist.min > dist.max:
        raise InputError(file, f"{where}.min", f"min {dist.min} > max {dist.max}")
    if std == 0 and not dist.min <= mean <= dist.max:
        raise InputError(file, here, f"std 0 and mean {mean} outside [min, max]")
    return dist


def to_toml(dist: Distribution) -> Any:
    """The TOML form of a distribution (a constant, or a one-kind table)."""
    if isinstance(dist, Constant):
        return dist.value
    if isinstance(dist, Uniform):
        return {"uniform": [dist.lo, dist.hi]}
    if isinstance(dist, Choice):
        return {"choice": list(dist.values)}
    out: dict[str, Any] = {"normal": [dist.mean, dist.std]}
    out.update({k: getattr(dist, k) for k in ("min", "max") if math.isfinite(getattr(dist, k))})
    return out


@dataclass(frozen=True)
class Domain:
    """What a drawn value may be: its type, bounds (strict or not) and allowed choices.

    Attributes:
        kind: "float" (any number, drawn as a float), "int" (integers only: constant or
            choice) or "str" (strings only: constant or choice).
        ge, gt, le, lt: bounds on numbers; None: none.
        choices: allowed values; None: any of the kind.
    """

    kind: str = "float"
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[Value, ...] | None = None

    def describe(self) -> str:
        """The domain in words, e.g. "a number >= 0 and <= 3.14"."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        words = {"float": "a number", "int": "an integer", "str": "a string"}[self.kind]
        ops = (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<"))
        limits = [
            f"{op} {_shown(getattr(self, k))}" for k, op in ops if getattr(self, k) is not None
        ]
        return words + (" " + " and ".join(limits) if limits else "")

    def _number_ok(self, x: float) -> bool:
        return all(
            bound is None or ok(x, bound)
            for bound, ok in (
                (self.ge, lambda x, b: x >= b),
                (self.gt, lambda x, b: x > b),
                (self.le, lambda x, b: x <= b),
                (self.lt, lambda x, b: x < b),
            )
        )

    def problem(self, dist: Distribution) -> str | None:
        """Why `dist` can draw a value outside this domain, or None when it cannot."""
        must = f"must be {self.describe()}"
        if isinstance(dist, Normal) and dist.std == 0.0:  # always its mean: judged as one
            dist = Constant(dist.mean)
        if self.kind != "float" and isinstance(dist, Uniform | Normal):
            kind = "uniform" if isinstance(dist, Uniform) else "normal"
            return f"a {kind} draws real numbers: {must} (use choice or a constant)"
        support = dist.support()
        if isinstance(dist, Constant | Choice):
            for v in support:
                bad_type = (
                    not isinstance(v, str)
                    if self.kind == "str"
                    else (isinstance(v, str) or (self.kind == "int" and not isinstance(v, int)))
                )
                if bad_type or (self.choices is not None and v not in self.choices):
                    return f"{v!r}: {must}"
                if not isinstance(v, str) and not self._number_ok(v):
                    return f"{v!r} is out of range: {must}"
            return None
        lo, hi = support
        for end, name in ((lo, "lower"), (hi, "upper")):
            if not self._number_ok(end):
                if math.isinf(end):
                    bound = "min" if name == "lower" else "max"
                    return f"unbounded normal: {must} (give {bound})"
                return f"{name} end {end:g} is out of range: {must}"
        return None

    def convert(self, value: Value) -> Value:
        """A drawn value as the target's Python type (float for "float")."""
        return float(value) if self.kind == "float" else value
