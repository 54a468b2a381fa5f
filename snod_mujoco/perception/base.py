"""The perception protocol: sensor readings in, what the controllers see out. No MuJoCo.

A perception sits between the world's sensors (`world.sensors`, which fill a
`core.readings.SensorReadings` every control period) and the controllers (which read a
`core.contracts.Observations` only). It is the one place that interprets readings: relative
geometry, which humans are seen, their velocity and heading estimates. It may keep state between
periods (a tracker); `reset()` forgets it at the start of every run.

A perception type is a class registered by name (`perception.register`) with its own parameters
(`Params`, a frozen dataclass declared with `core.fields.param`: the `[perception]` table), built
as `cls(params, known, reads)`:
- `known` (`core.readings.Known`): the goals and radii, told rather than sensed;
- `reads`: the `Observations` fields anyone will read (the controller's `reads`, the observers'),
  or None for all of them. A field outside `reads` need not be computed: it is None in the
  observations (`OPTIONAL_FIELDS`; reading it raises at once instead of using a stale value).
  The robot's own state (`OWN_FIELDS`) costs nothing and is always filled.

Shipped: `oracle` (`perception.oracle`), the default: every human's exact position, at any
range and through walls. A perception with a limited range and a tracker (the next issue) is
one more module here with the same protocol, and changes nothing else.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import ClassVar, Protocol

from snod_mujoco.core.contracts import Observations
from snod_mujoco.core.readings import SensorReadings

# Always filled: the robot's own state, the sensed human positions and what is known.
OWN_FIELDS = (
    "time",
    "position",
    "heading",
    "speed",
    "yaw_rate",
    "goal",
    "human_position",
    "human_id",
    "radius",
)
# Filled only when asked for (`reads`): pair geometry and the humans' motion estimates.
OPTIONAL_FIELDS = tuple(f for f in Observations._fields if f not in OWN_FIELDS)


def check_reads(reads: Iterable[str] | None, who: str) -> frozenset[str]:
    """The set of fields to compute (every field for None); ValueError naming a field that
    `Observations` does not have, and the valid ones."""
    if reads is None:
        return frozenset(Observations._fields)
    out = frozenset(reads)
    unknown = sorted(out - set(Observations._fields))
    if unknown:
        valid = ", ".join(Observations._fields)
        what = ", ".join(unknown)
        raise ValueError(f"{who}: reads {what}: not an observation field (valid: {valid})")
    return out


def reads_of(*readers: object) -> frozenset[str]:
    """The fields that these readers of observations (a controller, observers) read together:
    each one's `reads`, every field for one that declares none."""
    out: frozenset[str] = frozenset()
    for r in readers:
        out |= check_reads(getattr(r, "reads", None), type(r).__name__)
    return out


class Perception(Protocol):
    """Turns sensor readings into observations, once per control period (see the module
    docstring). Constructed as `cls(params, known, reads)`.

    Attributes:
        name: the registry key (`[perception] type`); summary: one line for the reference;
        rank: its place in listings (then the name); Params: its parameter dataclass.
        reads: the fields it computes (`check_reads`).
    """

    name: ClassVar[str]
    summary: ClassVar[str]
    rank: ClassVar[int]
    Params: ClassVar[type]
    reads: frozenset[str]

    def reset(self) -> None:
        """Start a new run: forget everything remembered from earlier readings."""
        ...

    def perceive(self, readings: SensorReadings) -> Observations:
        """What every robot sees at `readings.time`."""
        ...
