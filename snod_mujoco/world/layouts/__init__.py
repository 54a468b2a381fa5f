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

import importlib
import pkgutil
from typing import Any, TypeVar

__all__ = ["is_layout", "layout_class", "layout_names", "register"]

_REGISTRY: dict[str, type] = {}
_DISCOVERED = [False]  # this folder's modules have been imported
_W = TypeVar("_W", bound=type)


def register(cls: _W) -> _W:
    """Class decorator: make a world type available as `[world] type = cls.name`."""
    name = getattr(cls, "name", "")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{cls.__name__}: a world type needs a non-empty `name`")
    if name in _REGISTRY and _REGISTRY[name] is not cls:
        raise ValueError(f"world type {name!r} registered twice")
    _REGISTRY[name] = cls
    return cls


def _discover() -> None:
    """Import every module of this folder once (each registers its types)."""
    if _DISCOVERED[0]:
        return
    _DISCOVERED[0] = True
    for info in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{info.name}")


def layout_names() -> tuple[str, ...]:
    """Every registered world type's name, in listing order (rank, then name)."""
    _discover()
    return tuple(sorted(_REGISTRY, key=lambda n: (getattr(_REGISTRY[n], "rank", 100), n)))


def layout_class(name: str) -> type:
    """The world type registered as `name` (KeyError if there is none: see `layout_names`)."""
    _discover()
    return _REGISTRY[name]


def is_layout(world: Any) -> bool:
    """Whether `world` is an instance of a registered world type (not a shipped world's name)."""
    _discover()
    return type(world) in _REGISTRY.values()
