"""A scenario's controller tables, read into `control.ControllerParams`; and the legacy names,
resolved here and nowhere else.

    [controller_params]     the fields of the scenario's `controller` (`control.controller_fields`):
    k_z = 0.8               its own parameters and those of the shared components it uses
    [controllers.nod]       a controller's own parameters, whichever controller the scenario
    Ku = 2.3                names (so that `snod compare` and `--controller` run it as meant)

A field that is not one of the controller's is refused with the valid names. The same names
address the same fields in a campaign variant's `params` and `sweep` (`set_fields`).

Legacy names (`LEGACY_FIELDS`): until each component owned its parameters (issue 21), one bag held
every field, NOD's Ku as `nod_Ku`. `nod_Ku = 2.3` in `[controller_params]`, or in a variant's
`params` or `sweep`, still sets NOD's Ku, whatever the controller; setting it twice (also as
`[controllers.nod] Ku`, or as `Ku` of a scenario whose controller is nod) is refused.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, NamedTuple

from snod_mujoco.control import (
    COMPONENTS,
    ControllerParams,
    controller_class,
    controller_fields,
    controller_names,
)
from snod_mujoco.core.errors import FieldError, InputError
from snod_mujoco.core.fields import range_problem
from snod_mujoco.scenario.tables import build, coerce, hints

# Old name -> (controller, field of its own parameters).
LEGACY_FIELDS: dict[str, tuple[str, str]] = {"nod_Ku": ("nod", "Ku")}


class Target(NamedTuple):
    """Where a name of a `[controller_params]`-style table goes: a controller's own field
    (`controller` set) or a shared component's (`component` set)."""

    controller: str
    component: str
    field: dataclasses.Field


def owners() -> tuple[str, ...]:
    """The registered controllers that have parameters of their own, in listing order."""
    return tuple(n for n in controller_names() if controller_class(n).Params is not None)


def resolve(controller: str, name: str) -> Target | None:
    """Where `name` goes in a table for `controller` (a legacy name resolved), or None when it
    is not one of its fields."""
    if name in LEGACY_FIELDS:
        other, own = LEGACY_FIELDS[name]
        slots = controller_fields(controller_class(other))
        return Target(other, "", slots[own].field)
    slot = controller_fields(controller_class(controller)).get(name)
    if slot is None:
        return None
    return Target("" if slot.owner else controller, slot.owner, slot.field)


def unknown_field(controller: str, name: str) -> str:
    """The problem with a name that is not a field of `controller`: the valid names, and where
    another controller's own field of that name is set."""
    valid = ", ".join(sorted(controller_fields(controller_class(controller))))
    what = f"unknown field (valid: {valid})"
    elsewhere = [n for n in owners() if n != controller and name in _own_fields(n)]
    if elsewhere:
        tables = " or ".join(f"[controllers.{n}]" for n in elsewhere)
        whose = (
            elsewhere[0]
            if len(elsewhere) == 1
            else f"{', '.join(elsewhere[:-1])} and {elsewhere[-1]}"
        )
        what += f"; {name} is {whose}'s own: set it in {tables}"
    return what


def _own_fields(controller: str) -> dict[str, dataclasses.Field]:
    own = controller_class(controller).Params
    return {f.name: f for f in dataclasses.fields(own) if f.init} if own else {}


def every_field() -> dict[str, tuple[Any, dataclasses.Field]]:
    """Every name a `[controller_params]` table may hold for some registered controller, legacy
    names included: name -> (its type, its dataclass field). The first owner of a name wins
    (S-NOD's and NOD's `Ku` have the same range)."""
    out: dict[str, tuple[Any, dataclasses.Field]] = {}
    for controller in controller_names():
        cls = controller_class(controller)
        for name, slot in controller_fields(cls).items():
            if name not in out:
                owner = COMPONENTS[slot.owner] if slot.owner else cls.Params
                out[name] = (hints(owner)[name], slot.field)
    for old, (controller, name) in LEGACY_FIELDS.items():
        field = controller_fields(controller_class(controller))[name].field
        out[old] = (hints(controller_class(controller).Params)[name], field)
    return out


def field_of(controller: str, name: str) -> dataclasses.Field | None:
    """The dataclass field that `name` sets for `controller` (None: not one of its fields)."""
    target = resolve(controller, name)
    return None if target is None else target.field


def set_fields(
    params: ControllerParams, controller: str, values: Mapping[str, Any]
) -> ControllerParams:
    """`params` with `values` set by their names in a table for `controller` (legacy names
    resolved). FieldError naming the name as given: not a field of the controller (listing the
    valid ones), or a value out of range."""
    groups: dict[tuple[str, str], dict[str, tuple[str, Any]]] = {}
    for name, value in values.items():
        target = resolve(controller, name)
        if target is None:
            raise FieldError(name, unknown_field(controller, name))
        group = groups.setdefault((target.controller, target.component), {})
        if target.field.name in group:  # nod_Ku and Ku of NOD
            raise FieldError(name, f"is also set as {group[target.field.name][0]}: set it once")
        group[target.field.name] = (name, value)
    for (owner, component), group in groups.items():
        changes = {k: v for k, (_, v) in group.items()}
        try:
            if owner:
                params = params.with_own(controller_class(owner), **changes)
            else:
                params = params.with_component(component, **changes)
        except FieldError as err:
            written = group[err.field][0] if err.field in group else err.field
            raise FieldError(written, err.what) from None
    return params


def _table(raw: Any, file: str, where: str) -> Mapping[str, Any]:
    if not isinstance(raw, Mapping):
        raise InputError(file, where, f"expected a table, got {type(raw).__name__}")
    return raw


def read_tables(data: Mapping[str, Any], controller: str, file: str) -> ControllerParams:
    """The `[controller_params]` and `[controllers.<name>]` tables of a scenario document whose
    controller is `controller` (module docstring). InputError naming the field."""
    flat = _table(data.get("controller_params", {}), file, "controller_params")
    per = _table(data.get("controllers", {}), file, "controllers")
    shared: dict[str, dict[str, Any]] = {name: {} for name in COMPONENTS}
    own: dict[str, dict[str, Any]] = {}
    given: dict[tuple[str, str], str] = {}  # (controller, own field) -> where it was set
    for name, value in flat.items():
        where = f"controller_params.{name}"
        target = resolve(controller, name)
        if target is None:
            raise InputError(file, where, unknown_field(controller, name))
        if target.component:
            shared[target.component][name] = value
            continue
        key = (target.controller, target.field.name)
        if key in given:
            what = f"sets {target.controller}'s {key[1]}, as {given[key]} does: set it once"
            raise InputError(file, where, what)
        hint = hints(controller_class(target.controller).Params)[key[1]]
        value = coerce(value, hint, file, where)  # checked here: the name as written
        problem = range_problem(value, target.field.metadata)
        if problem is not None:
            raise InputError(file, where, problem)
        given[key] = where
        own.setdefault(target.controller, {})[key[1]] = value
    for name, table in per.items():
        where = f"controllers.{name}"
        if name not in owners():
            known = name in controller_names()
            none = "has no parameters of its own" if known else "is not a controller"
            raise InputError(file, where, f"{name!r} {none} (valid: {', '.join(owners())})")
        for key in _table(table, file, where):
            if (name, key) in given:
                what = f"also set as {given[name, key]}: set it once"
                raise InputError(file, f"{where}.{key}", what)
        own[name] = {**own.get(name, {}), **table}
    built = {
        name: build(cls, shared[name], file, "controller_params")
        for name, cls in COMPONENTS.items()
    }
    controllers = {
        name: build(controller_class(name).Params, own.get(name, {}), file, f"controllers.{name}")
        for name in owners()
    }
    return ControllerParams(**built, controllers=controllers)
