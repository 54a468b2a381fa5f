"""Human movers behind one protocol (`humans.base`) and a registry by name.

    mover_names()                   ("waypoints", "walker", ...): the `[[humans]] type`s
    mover_class("walker")           the mover type (a frozen dataclass: the table's fields)
    mover_class(name)(**table).mover()   a run-time mover, reset(seed) then step(t, view)

Each mover type is a class decorated with `@register`; every module of this folder is imported
on first use, so a new type needs no edit elsewhere (the loader, the reference and the world take
it from here). Shipped: the scripts of `humans.scripts`, pure functions of time. Pure numpy.
"""

from __future__ import annotations

from snod_mujoco.core.registry import Registry

__all__ = ["mover_class", "mover_names", "register"]

_TYPES = Registry(__name__, __path__, "mover type")
register = _TYPES.register  # class decorator: `[[humans]] type = cls.name`


def mover_names() -> tuple[str, ...]:
    """Every registered mover type's name, in listing order (rank, then name)."""
    return _TYPES.names()


def mover_class(name: str) -> type:
    """The mover type registered as `name` (KeyError if there is none: see `mover_names`)."""
    return _TYPES.get(name)
