"""Human movers behind one protocol (`humans.base`) and a registry by name.

    mover_names()                   ("waypoints", "walker", ...): the `[[humans]] type`s
    mover_class("walker")           the mover type (a frozen dataclass: the table's fields)
    mover_class(name)(**table).mover()   a run-time mover, reset(seed) then step(t, view)

Each mover type is a class decorated with `@register`; every module of this folder is imported
on first use, so a new type needs no edit elsewhere (the loader, the reference and the world take
it from here). Shipped: the scripts of `humans.scripts`, pure functions of time. Pure numpy.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import TypeVar

__all__ = ["mover_class", "mover_names", "register"]

_REGISTRY: dict[str, type] = {}
_DISCOVERED = [False]  # this folder's modules have been imported
_M = TypeVar("_M", bound=type)


def register(cls: _M) -> _M:
    """Class decorator: make a mover type available as `[[humans]] type = cls.name`."""
    name = getattr(cls, "name", "")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{cls.__name__}: a mover type needs a non-empty `name`")
    if name in _REGISTRY and _REGISTRY[name] is not cls:
        raise ValueError(f"mover type {name!r} registered twice")
    _REGISTRY[name] = cls
    return cls


def _discover() -> None:
    """Import every module of this folder once (each registers its types)."""
    if _DISCOVERED[0]:
        return
    _DISCOVERED[0] = True
    for info in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{info.name}")


def mover_names() -> tuple[str, ...]:
    """Every registered mover type's name, in listing order (rank, then name)."""
    _discover()
    return tuple(sorted(_REGISTRY, key=lambda n: (getattr(_REGISTRY[n], "rank", 100), n)))


def mover_class(name: str) -> type:
    """The mover type registered as `name` (KeyError if there is none: see `mover_names`)."""
    _discover()
    return _REGISTRY[name]
