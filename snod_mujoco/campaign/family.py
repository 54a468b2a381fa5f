"""What a family of encounters is: `Family` (a generator and its declared parameters),
`FamilyParam` (a parameter's default distribution, domain, unit and meaning), `Draws` (the
drawing side of one sample) and the `@family` decorator that registers a generator in
`FAMILIES`. The generators themselves are in `campaign.families`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np

from snod_mujoco.campaign.distributions import Distribution, Domain
from snod_mujoco.core.errors import InputError

Document = dict[str, Any]


@dataclass(frozen=True)
class FamilyParam:
    """One declared parameter: its default distribution, allowed domain, unit and meaning."""

    default: Distribution
    domain: Domain
    unit: str = ""
    doc: str = ""


class Draws:
    """The drawing side of one sample: `d("speed")` draws, records and returns a parameter.

    Attributes:
        params: every value drawn so far, by name (`name[i]` for per-agent draws), in order.
        cruise_speed: the robot's nominal speed [m/s] the geometry is timed with.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        dists: Mapping[str, Distribution],
        spec: Family,
        cruise_speed: float,
        file: str = "",
    ) -> None:
        self.rng, self.dists, self.spec = rng, dists, spec
        self.cruise_speed, self.file = cruise_speed, file
        self.params: dict[str, float | int | str] = {}

    def __call__(self, name: str, slot: int | None = None) -> Any:
        """Draw parameter `name` (for agent `slot`, recorded as `name[slot]`)."""
        value = self.spec.params[name].domain.convert(self.dists[name].draw(self.rng))
        self.params[name if slot is None else f"{name}[{slot}]"] = value
        return value

    def skip(self, name: str, slot: int) -> None:
        """Record NaN for an absent agent, so every sample of a campaign has the same keys."""
        self.params[f"{name}[{slot}]"] = math.nan

    def most(self, name: str) -> int:
        """The largest value an integer parameter can take (the number of slots to record)."""
        return int(max(self.dists[name].support()))

    def fail(self, what: str) -> NoReturn:
        """Raise InputError for drawn values the geometry cannot use."""
        raise InputError(self.file, "family_params", f"{self.spec.name}: {what}")


@dataclass(frozen=True)
class Family:
    """A registered family: its name, a one-line summary, declared parameters, generator."""

    name: str
    summary: str
    params: Mapping[str, FamilyParam]
    generate: Callable[[Draws], Document]

    @property
    def defaults(self) -> dict[str, Distribution]:
        """Default distribution of each parameter."""
        return {k: p.default for k, p in self.params.items()}


FAMILIES: dict[str, Family] = {}


def family(name: str, summary: str, **params: FamilyParam) -> Callable[[Any], Any]:
    """Decorator: register the generator `fn(d: Draws) -> document` as family `name`."""

    def register(fn: Callable[[Draws], Document]) -> Callable[[Draws], Document]:
        if name in FAMILIES:
            raise ValueError(f"family {name!r} registered twice")
        FAMILIES[name] = Family(name, summary, dict(params), fn)
        return fn

    return register
