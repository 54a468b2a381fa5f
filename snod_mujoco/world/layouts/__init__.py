"""World types generated from parameters, behind one protocol and a registry by name.

    layout_names()                  ("corridor", "doorway", ...): the `[world] type`s
    layout_class("doorway")         the world type (a frozen dataclass: the table's fields)
    layout_class(name)(**table).layout()   its geometry (`layouts.base.Layout`), plain numbers

A scenario picks one with a `[world]` table (`type = "doorway"`, then the type's fields); a
string `world = "corridor"` still names a shipped MJCF file (`world.worlds`). Each type is a
class decorated with `@register` in a module of this folder (imported on first use, so a new
type needs no edit elsewhere: the loader, the reference and the scene take it from here). Its
fields are declared with `core.fields.param` (range, unit, meaning); its `__post_init__` refuses
parameters that leave no floor (`FieldError` naming the field). Pure Python: `world.generate`
turns a layout into MuJoCo geoms.
"""

from __future__ import annotations

from typing import Any

from snod_mujoco.core.registry import Registry

__all__ = ["is_layout", "layout_class", "layout_names", "register"]

_TYPES = Registry(__name__, __path__, "world type")
register = _TYPES.register  # class decorator: `[world] type = cls.name`


def layout_names() -> tuple[str, ...]:
    """Every registered world type's name, in listing order (rank, then name)."""
    return _TYPES.names()


def layout_class(name: str) -> type:
    """The world type registered as `name` (KeyError if there is none: see `layout_names`)."""
    return _TYPES.get(name)


def is_layout(world: Any) -> bool:
    """Whether `world` is an instance of a registered world type (not a shipped world's name)."""
    return type(world) in _TYPES.classes()
