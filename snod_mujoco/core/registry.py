"""Component types registered by name, one registry per package folder.

    TYPES = Registry(__name__, __path__, "mover type")   in a package's __init__.py
    register = TYPES.register                             @register on each type's class
    TYPES.names(), TYPES.get(name), TYPES.classes()

A type is a class with a non-empty `name` (and an optional `rank`: its place in listings,
then the name). The folder's modules are imported on the first lookup, each registering its
types, so a new type is one new module and no edit elsewhere; a type registered from anywhere
else (a test file, a user's module) is found the same way. The movers (`humans`), the
perceptions (`perception`) and the world types (`world.layouts`) use it.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Iterable
from typing import TypeVar

_T = TypeVar("_T", bound=type)


class Registry:
    """The types of one package folder, by name.

    Args:
        package: the package's name (`__name__` of its __init__).
        path: its folder (`__path__`), whose modules are imported on the first lookup.
        what: what a type is called in errors, e.g. "mover type".
        check: more checks of a class being registered (ValueError to refuse it), given the
            types registered so far.
    """

    def __init__(
        self,
        package: str,
        path: Iterable[str],
        what: str,
        check: Callable[[type, dict[str, type]], None] | None = None,
    ) -> None:
        self._package, self._path, self._what, self._check = package, list(path), what, check
        self._types: dict[str, type] = {}
        self._discovered = False

    def register(self, cls: _T) -> _T:
        """Class decorator: make `cls` available by `cls.name` (ValueError: no name, or a name
        another class took)."""
        name = getattr(cls, "name", "")
        if not isinstance(name, str) or not name:
            raise ValueError(f"{cls.__name__}: a {self._what} needs a non-empty `name`")
        if name in self._types and self._types[name] is not cls:
            raise ValueError(f"{self._what} {name!r} registered twice")
        if self._check is not None:
            self._check(cls, self._types)
        self._types[name] = cls
        return cls

    def unregister(self, name: str) -> None:
        """Forget the type registered as `name` (a test's own type, when the test ends)."""
        self._types.pop(name, None)

    def _discover(self) -> None:
        """Import every module of the folder once (each registers its types)."""
        if self._discovered:
            return
        self._discovered = True
        for info in pkgutil.iter_modules(self._path):
            importlib.import_module(f"{self._package}.{info.name}")

    def names(self) -> tuple[str, ...]:
        """Every registered type's name, in listing order (rank, then name)."""
        self._discover()
        types = self._types
        return tuple(sorted(types, key=lambda n: (getattr(types[n], "rank", 100), n)))

    def get(self, name: str) -> type:
        """The type registered as `name` (KeyError if there is none: see `names`)."""
        self._discover()
        return self._types[name]

    def classes(self) -> tuple[type, ...]:
        """Every registered type's class."""
        self._discover()
        return tuple(self._types.values())
