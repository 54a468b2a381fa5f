"""From parsed TOML to dataclasses: a value checked against its field's annotation, a table
built into a dataclass, every problem an `InputError` naming the file and the dotted field.

    coerce(value, tp, file, where)      numbers, strings, booleans, tuples, `X | None`, tables
    build(cls, table, file, where)      a dataclass from a table: unknown keys refused (listing
                                        the valid ones), ranges (`fields.param`) checked
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Mapping
from typing import Any

from snod_mujoco.core.errors import FieldError, InputError
from snod_mujoco.core.fields import range_problem


def type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def coerce(value: Any, tp: Any, file: str, where: str) -> Any:
    """Check `value` (parsed TOML) against the annotation `tp` and convert lists to tuples."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        # Only `X | None` fields exist (TOML has no null: an absent key means None).
        options = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(options) != 1:
            raise TypeError(f"{where}: unsupported field type {tp}")
        return coerce(value, options[0], file, where)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise InputError(file, where, f"expected a table, got {type(value).__name__}")
        return build(tp, value, file, where)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list | tuple):
            raise InputError(file, where, f"expected an array, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(coerce(v, args[0], file, f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise InputError(file, where, f"expected {len(args)} numbers, got {len(value)}")
        return tuple(
            coerce(v, a, file, f"{where}[{i}]")
            for i, (v, a) in enumerate(zip(value, args, strict=True))
        )
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(file, where, f"expected a number, got {type(value).__name__}")
        try:
            value = float(value)
        except OverflowError:  # an integer of hundreds of digits
            raise InputError(file, where, "is too large a number") from None
        if not math.isfinite(value):
            raise InputError(file, where, f"{value!r} is not a finite number")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(file, where, f"expected an integer, got {type(value).__name__}")
        return value
    if tp in (str, bool):
        if not isinstance(value, tp):
            raise InputError(file, where, f"expected {type_name(tp)}, got {type(value).__name__}")
        return value
    return value


@functools.cache
def hints(cls: type) -> dict[str, Any]:
    """`typing.get_type_hints(cls)`, worked out once per class (do not change the dict): with
    `from __future__ import annotations` every call compiles each annotation anew, which was
    most of the cost of reading a scenario (a campaign draws thousands)."""
    return typing.get_type_hints(cls)


@functools.cache
def _init_fields(cls: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls) if f.init}


def build(cls: type, table: Mapping[str, Any], file: str, where: str) -> Any:
    """Build dataclass `cls` from a TOML table, naming the field of any problem."""
    types_of, fields = hints(cls), _init_fields(cls)
    prefix = f"{where}." if where else ""
    for key in table:
        if key not in fields:
            valid = ", ".join(sorted(fields))
            raise InputError(file, f"{prefix}{key}", f"unknown field (valid: {valid})")
    kwargs = {}
    for name, f in fields.items():
        if name in table:
            value = coerce(table[name], types_of[name], file, prefix + name)
            problem = range_problem(value, f.metadata)
            if problem is not None:
                raise InputError(file, prefix + name, problem)
            kwargs[name] = value
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise InputError(file, prefix + name, "missing required field")
    try:
        return cls(**kwargs)
    except FieldError as err:  # a __post_init__ check: it names its own field
        raise err.located(file, prefix) from None
    except (ValueError, TypeError, ArithmeticError) as err:  # any other rejection: the table
        raise InputError(file, where or "scenario", str(err)) from None
