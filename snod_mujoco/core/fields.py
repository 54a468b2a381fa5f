"""Declaring parameters with their valid ranges, and checking them.

A parameter dataclass declares each field with `param(default, gt=..., ge=..., le=...)`; the range
lives beside the default, so the scenario loader (`scenario/load.py`) can reject an out-of-range
value with the field's name, and `check_ranges` lets code that builds the dataclass directly get
the same checks. A component's field may also carry its unit and meaning (`doc=`, `unit=`), so
the reference (docs/scenarios.md) documents it from the module that declares it, as navground's
declared properties do.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from snod_mujoco.core.errors import FieldError


def param(
    default: Any = dataclasses.MISSING,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    choices: tuple[str, ...] | None = None,
    doc: str | None = None,
    unit: str = "",
) -> Any:
    """A dataclass field with a default and an allowed range (bounds on numbers, or choices).

    `doc` (one line: what the field does) and `unit` ("m", "s", "rad/s"; "" dimensionless) are
    what the scenario reference prints for it (`field_doc`)."""
    meta: dict[str, Any] = {"gt": gt, "ge": ge, "lt": lt, "le": le, "choices": choices}
    metadata = {k: v for k, v in meta.items() if v is not None}
    if doc is not None:
        metadata["doc"] = (unit, doc)
    return dataclasses.field(default=default, metadata=metadata)


def field_doc(f: dataclasses.Field) -> tuple[str, str] | None:
    """(unit, meaning) that a field declares with `param(doc=...)`, or None."""
    return f.metadata.get("doc")


def range_problem(value: Any, metadata: Any) -> str | None:
    """What is wrong with `value` under a field's range metadata, or None when it is valid."""
    choices = metadata.get("choices")
    if choices is not None and value not in choices:
        return f"{value!r} is not one of {', '.join(repr(c) for c in choices)}"
    numbers = value if isinstance(value, tuple) else (value,)
    for x in numbers:
        if not isinstance(x, int | float) or isinstance(x, bool):
            continue
        if isinstance(x, float) and not math.isfinite(x):  # (an int is finite, however big)
            return f"{x!r} is not a finite number"
        for key, ok, word in (
            ("gt", lambda b, x=x: x > b, ">"),
            ("ge", lambda b, x=x: x >= b, ">="),
            ("lt", lambda b, x=x: x < b, "<"),
            ("le", lambda b, x=x: x <= b, "<="),
        ):
            bound = metadata.get(key)
            if bound is not None and not ok(bound):
                big = isinstance(x, int) and abs(x) > 2**80
                shown = f"a {x.bit_length()}-bit integer" if big else repr(x)
                return f"{shown} is out of range: must be {word} {bound}"
    return None


def check_ranges(obj: Any) -> None:
    """Raise FieldError naming the first field of a parameter dataclass that is out of range."""
    for f in dataclasses.fields(obj):
        if not f.init:  # derived state, set after the check
            continue
        problem = range_problem(getattr(obj, f.name), f.metadata)
        if problem is not None:
            raise FieldError(f.name, problem)
