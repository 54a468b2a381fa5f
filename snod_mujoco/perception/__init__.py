"""Perception: sensor readings -> what the controllers see, behind one protocol and a registry.

    perception_names()                      ("oracle", ...): the `[perception] type`s
    perception_class("oracle")              the class; its `Params` is the `[perception]` table
    make_perception(params, known, reads)   an instance for these parameters, ready to perceive

Each perception type is a class decorated with `@register` (`perception.base.Perception`: a
`name`, its own `Params`, `reset()`, `perceive(readings)`); every module of this folder is
imported on first use, so a new type needs no edit elsewhere (the scenario loader, the reference
and the episode take it from here). The default, `oracle`, sees every human exactly, at any range
and through walls (`perception.oracle`). Pure Python: this package never imports MuJoCo.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from snod_mujoco.core.errors import InputError
from snod_mujoco.core.readings import Known
from snod_mujoco.core.registry import Registry
from snod_mujoco.perception.base import Perception

__all__ = [
    "DEFAULT_PERCEPTION",
    "Perception",
    "default_params",
    "make_perception",
    "perception_class",
    "perception_names",
    "perception_of",
    "register",
]

DEFAULT_PERCEPTION = "oracle"  # a scenario's perception when it has no [perception] table


def _check(cls: type, types: dict[str, type]) -> None:
    """A perception type needs its own `Params` (the scenario's parameters name their type)."""
    params = getattr(cls, "Params", None)
    if params is None:
        raise ValueError(f"{cls.__name__}: a perception type needs `Params` (a dataclass)")
    for other in types.values():
        if other is not cls and other.Params is params:
            raise ValueError(f"{cls.__name__}: its Params is {other.name!r}'s already")


_TYPES = Registry(__name__, __path__, "perception type", _check)
register = _TYPES.register  # class decorator: `[perception] type = cls.name`


def perception_names() -> tuple[str, ...]:
    """Every registered perception type's name, in listing order (rank, then name)."""
    return _TYPES.names()


def perception_class(name: str) -> type:
    """The perception type registered as `name`.

    Raises:
        InputError: no such type (field "perception.type"; the message lists the valid names).
    """
    names = perception_names()
    if name not in names:
        valid = ", ".join(repr(n) for n in names)
        raise InputError("", "perception.type", f"{name!r} is not one of {valid}")
    return _TYPES.get(name)


def perception_of(params: Any) -> type:
    """The perception type whose `Params` `params` is an instance of (TypeError if none)."""
    for cls in _TYPES.classes():
        if type(params) is cls.Params:
            return cls
    raise TypeError(f"{type(params).__name__} is no registered perception's Params")


def default_params() -> Any:
    """The default perception's parameters, all defaults (a scenario without [perception])."""
    return perception_class(DEFAULT_PERCEPTION).Params()


def make_perception(params: Any, known: Known, reads: Iterable[str] | None = None) -> Perception:
    """A new perception of the type `params` belongs to, for a scene's `known` goals and radii,
    computing the observation fields `reads` (None: all; `perception.base.check_reads`)."""
    return perception_of(params)(params, known, reads)  # type: ignore[no-any-return]
