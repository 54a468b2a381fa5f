"""The parameters of a scenario's controllers: one frozen dataclass per component, each declared
next to its law, and each controller's own.

    component  module                 dataclass       fields
    opinion    control/opinion_model  OpinionParams   d, a_self, tau_z, tau_us, noise, ode_dt,
                                                      z_on, z_off
    inputs     control/inputs         InputParams     u0, att_*, robot_*, human_gain,
                                                      proxy_max, side_*
    steering   control/steering       SteeringParams  k_theta, k_z
    speed      control/speed          SpeedParams     speed_horizon, top_speed, reverse_*
    task       task/params            TaskParams      cruise_speed, goal_tolerance,
                                                      approach_radius, alert_risk
    (network   control/network        NetworkParams   its own table, `[network]`)

A controller class declares, as navground's behaviours declare their properties, its own
parameters (`Params`, a frozen dataclass, or None: S-NOD's Ku and Kus in `controllers/snod.py`,
NOD's Ku in `controllers/nod.py`) and the shared components it uses (`uses`, names of
`COMPONENTS`; the task is every run's). Its *fields* (`controller_fields`) are its own and
those of the components, by name: what a scenario's `[controller_params]` sets for the
scenario's controller, and a campaign variant's `params` and `sweep` for the variant's. Names
are unique across the shared components and no controller's own field shadows one (checked
when a controller registers, `check_declaration`), so one flat table stays unambiguous.

`ControllerParams` holds one of each shared component and every controller's own, so that one
scenario runs under any controller (`snod compare`): e.g. a scenario for S-NOD can still give
NOD its Ku (`[controllers.nod]`, `scenario.load`).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from snod_mujoco.control.inputs import InputParams
from snod_mujoco.control.network import NetworkParams
from snod_mujoco.control.opinion_model import OpinionParams
from snod_mujoco.control.speed import SpeedParams
from snod_mujoco.control.steering import SteeringParams
from snod_mujoco.core.errors import FieldError
from snod_mujoco.task.params import TaskParams

__all__ = [
    "COMPONENTS",
    "ControllerParams",
    "NetworkParams",
    "Slot",
    "check_declaration",
    "controller_fields",
]

# The shared components, by the name a controller's `uses` gives (and ControllerParams' field).
COMPONENTS: dict[str, type] = {
    "opinion": OpinionParams,
    "inputs": InputParams,
    "steering": SteeringParams,
    "speed": SpeedParams,
    "task": TaskParams,
}
EVERY_RUN = ("task",)  # components every controller has, whatever it declares


def _init_fields(cls: type) -> tuple[dataclasses.Field, ...]:
    return tuple(f for f in dataclasses.fields(cls) if f.init)


_SHARED = {f.name: name for name, cls in COMPONENTS.items() for f in _init_fields(cls)}
if len(_SHARED) != sum(len(_init_fields(c)) for c in COMPONENTS.values()):
    raise RuntimeError("two shared components declare a field of the same name")


class Slot(NamedTuple):
    """Where a controller's field lives: its component ("" for the controller's own)."""

    owner: str
    field: dataclasses.Field


def check_declaration(cls: type) -> None:
    """Refuse (ValueError) a controller class whose `Params` is not a dataclass, whose `uses`
    names an unknown component, or whose own field has a shared field's name."""
    uses = getattr(cls, "uses", ())
    unknown = [u for u in uses if u not in COMPONENTS]
    if isinstance(uses, str) or unknown:
        raise ValueError(
            f"{cls.__name__}.uses: {unknown or uses!r} (valid: {', '.join(COMPONENTS)})"
        )
    own = getattr(cls, "Params", None)
    if own is None:
        return
    if not dataclasses.is_dataclass(own) or not isinstance(own, type):
        raise ValueError(f"{cls.__name__}.Params: {own!r} is not a dataclass")
    clash = [f.name for f in _init_fields(own) if f.name in _SHARED]
    if clash:
        where = ", ".join(f"{n} ({_SHARED[n]})" for n in clash)
        raise ValueError(f"{cls.__name__}.Params: fields named as shared ones: {where}")


@functools.cache
def controller_fields(cls: type) -> dict[str, Slot]:
    """The fields of controller class `cls`, name -> slot: its own (`Params`), then those of the
    components it uses, in their declared order."""
    out: dict[str, Slot] = {}
    own = getattr(cls, "Params", None)
    if own is not None:
        out.update((f.name, Slot("", f)) for f in _init_fields(own))
    uses = getattr(cls, "uses", ())
    for name in (*uses, *(c for c in EVERY_RUN if c not in uses)):
        out.update((f.name, Slot(name, f)) for f in _init_fields(COMPONENTS[name]))
    return out


@dataclass(frozen=True)
class ControllerParams:
    """One of each shared component, and the own parameters of the controllers (module
    docstring). Build it with `scenario.load` from a file, or change it with `with_fields`.

    Attributes:
        opinion, inputs, steering, speed, task: the shared components.
        controllers: controller name -> its own parameters (a controller absent here has its
            `Params` defaults; the loader fills in every registered one).
    """

    opinion: OpinionParams = field(default_factory=OpinionParams)
    inputs: InputParams = field(default_factory=InputParams)
    steering: SteeringParams = field(default_factory=SteeringParams)
    speed: SpeedParams = field(default_factory=SpeedParams)
    task: TaskParams = field(default_factory=TaskParams)
    controllers: dict[str, Any] = field(default_factory=dict, hash=False)

    def own(self, cls: type) -> Any:
        """The own parameters of controller class `cls` (None when it declares none)."""
        params = getattr(cls, "Params", None)
        if params is None:
            return None
        got = self.controllers.get(cls.name)  # type: ignore[attr-defined]
        return got if isinstance(got, params) else params()

    def with_own(self, cls: type, **changes: Any) -> ControllerParams:
        """A copy with controller `cls`'s own parameters changed (FieldError: out of range)."""
        own = dataclasses.replace(self.own(cls), **changes)
        controllers = {**self.controllers, cls.name: own}  # type: ignore[attr-defined]
        return dataclasses.replace(self, controllers=controllers)

    def with_component(self, name: str, **changes: Any) -> ControllerParams:
        """A copy with shared component `name` changed (FieldError: out of range)."""
        return dataclasses.replace(
            self, **{name: dataclasses.replace(getattr(self, name), **changes)}
        )

    def with_fields(self, cls: type, **values: Any) -> ControllerParams:
        """A copy with fields of controller class `cls` (`controller_fields`) set, each in its
        component. FieldError: a name that is not one of them (listing the valid ones), or a
        value out of range."""
        slots = controller_fields(cls)
        groups: dict[str, dict[str, Any]] = {}
        for name, value in values.items():
            if name not in slots:
                raise FieldError(name, f"unknown field (valid: {', '.join(sorted(slots))})")
            groups.setdefault(slots[name].owner, {})[name] = value
        out = self
        for owner, changes in groups.items():
            out = out.with_component(owner, **changes) if owner else out.with_own(cls, **changes)
        return out

    def table(self, cls: type) -> dict[str, Any]:
        """Every field of controller class `cls` and its value, in `controller_fields` order."""
        own = self.own(cls)
        return {
            name: getattr(own if not slot.owner else getattr(self, slot.owner), name)
            for name, slot in controller_fields(cls).items()
        }
