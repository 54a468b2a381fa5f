"""The scenario file reference (docs/scenarios.md), generated from the dataclasses.

Types, defaults and ranges are read from the dataclasses the loader builds (`scenario.Physics`,
`RobotPlacement`, `control.ControllerParams`, `NetworkParams`, every registered mover type of
`humans`, `expect.Expectation`) and from the loader itself (top-level defaults), so they cannot
drift; units and meanings are in `DOC`, or for a mover type in its own `field_doc`, which must
name every field and no other (tests/test_reference.py checks both, and that docs/scenarios.md
is this module's output).

    python -m snod_mujoco.scenario.reference docs/scenarios.md     # regenerate
"""

from __future__ import annotations

import dataclasses
import sys
import types
import typing
from pathlib import Path
from typing import Any

from snod_mujoco.control import ControllerParams, NetworkParams, controller_class, controller_names
from snod_mujoco.humans import mover_class, mover_names
from snod_mujoco.scenario.expect import Expectation
from snod_mujoco.scenario.load import Physics, RobotPlacement, parse_scenario
from snod_mujoco.scenario.reference_text import DOC, EXAMPLE, INTRO, TOP_LEVEL
from snod_mujoco.world.robots import robot_models
from snod_mujoco.world.worlds import world_names


def mover_tables() -> list[tuple[str, str, type, str]]:
    """(heading, TOML form, dataclass, note) of every registered mover type, in listing order."""
    out = []
    for name in mover_names():
        cls = mover_class(name)
        note = f'One table per human (none is fine), with `type = "{name}"`. {cls.summary}'
        out.append((f'Humans, `type = "{name}"`', "[[humans]]", cls, note))
    return out


def tables() -> list[tuple[str, str, type, str]]:
    """(heading, TOML form, dataclass, note) of every table, in the order of the reference
    (the mover types, those registered now, after the robots')."""
    at = 1 + next(k for k, t in enumerate(TABLES) if t[1] == "[[robots]]")
    return [*TABLES[:at], *mover_tables(), *TABLES[at:]]


def field_doc(cls: type) -> dict[str, tuple[str, str]]:
    """(unit, meaning) of each field of a table's dataclass: a mover type's own `field_doc`,
    else `DOC`'s entry."""
    own = getattr(cls, "field_doc", None)
    return own if own is not None else DOC[cls.__name__]


# (heading, TOML form, dataclass, note) of the tables other than the movers' (`tables()`).
TABLES: list[tuple[str, str, type, str]] = [
    ("Physics", "[physics]", Physics,
     "`control_period` must be a whole multiple of `timestep`."),
    ("Controller parameters", "[controller_params]", ControllerParams,
     "Every controller reads the same table; the README's parameter table says why each value. "
     "`z_off` must be smaller than `z_on`. Dimensionless where no unit is given."),
    ("Robot-robot network", "[network]", NetworkParams,
     "The coupling a_ik = sign * strength * exp(-dist_ik / decay) between robots i != k "
     "(a_ii = `controller_params.a_self`). Only teams (two robots or more) use it."),
    ("Robots", "[[robots]]", RobotPlacement,
     "One table per robot, at least one. Robots are named `robot0`, `robot1`, ... in file order."),
    ("What a run must show", "[expect.<controller>]", Expectation,
     "Optional, one table per controller (`[expect.snod]`, ...). `snod run` checks a run of "
     "the scenario as written (its own seed and duration) against it and prints `expect: ok` or "
     "what is not met; every field is optional."),
]  # fmt: skip


def type_name(tp: Any) -> str:
    """A field's TOML type in words, e.g. `[x, y]` or `array of numbers`."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(type_name(a) for a in typing.get_args(tp) if a is not type(None))
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"array of {_plural(type_name(args[0]))}"
        return "[" + ", ".join(type_name(a) for a in args) + "]"
    names = {float: "number", int: "integer", str: "string", bool: "boolean"}
    return names.get(tp, getattr(tp, "__name__", str(tp)))


def _plural(name: str) -> str:
    return name if name.startswith("[") else name + "s"


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def default_text(f: dataclasses.Field) -> str:
    """The default as TOML, `required`, or `(none)` for an optional field left out."""
    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
        return "required"
    value = f.default if f.default is not dataclasses.MISSING else f.default_factory()
    return "(none)" if value is None else f"`{_toml(value)}`"


def range_text(meta: Any) -> str:
    """A field's range metadata (`fields.param`) in words, e.g. `> 0, <= 0.01`."""
    if "choices" in meta:
        return "one of " + ", ".join(f'`"{c}"`' for c in meta["choices"])
    words = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
    return ", ".join(f"{words[k]} {meta[k]:g}" for k in ("gt", "ge", "lt", "le") if k in meta)


def init_fields(cls: type) -> list[dataclasses.Field]:
    """The fields a TOML table may set (derived state excluded)."""
    return [f for f in dataclasses.fields(cls) if f.init]


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def field_rows(cls: type) -> list[str]:
    """The Markdown table of a dataclass's fields."""
    hints = typing.get_type_hints(cls)
    doc = field_doc(cls)
    rows = ["| field | type | unit | default | range | meaning |", "|---|---|---|---|---|---|"]
    for f in init_fields(cls):
        unit, meaning = doc[f.name]
        cells = (f"`{f.name}`", type_name(hints[f.name]), unit or "-", default_text(f),
                 range_text(f.metadata) or "-", meaning)  # fmt: skip
        rows.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return rows


def top_level_defaults() -> dict[str, Any]:
    """The top-level keys' defaults, read from the loader (a minimal document, parsed)."""
    minimal = {"world": world_names()[0], "duration": 1.0,
               "robots": [{"start": [0.0, 0.0], "heading": 0.0, "goal": [1.0, 0.0]}]}  # fmt: skip
    s = parse_scenario(minimal, "minimal", "minimal")
    return {key: getattr(s, key) for key in ("description", "seed", "controller")}


def _top_level() -> list[str]:
    defaults = top_level_defaults()
    choices = {"world": world_names(), "controller": controller_names()}
    rows = ["| key | type | unit | default | range | meaning |", "|---|---|---|---|---|---|"]
    for key, (tp, unit, meaning) in TOP_LEVEL.items():
        default = f"`{_toml(defaults[key])}`" if key in defaults else "required"
        rng = "one of " + ", ".join(f'`"{c}"`' for c in choices[key]) if key in choices else ""
        if key == "duration":
            rng = "> 0"
        rows.append(f"| `{key}` | {tp} | {unit or '-'} | {default} | {rng or '-'} | {meaning} |")
    return rows


def reference() -> str:
    """docs/scenarios.md, the whole text."""
    out = [INTRO.strip(), "", "## A complete example", "", "```toml", EXAMPLE.strip(), "```", ""]
    out += ["## Top-level keys", "", *_top_level(), ""]
    out += ["Worlds (`models/worlds/*.xml`): " + ", ".join(f"`{w}`" for w in world_names()) + "."]
    out += ["Robot models (`models/*/robot.toml`): "
            + ", ".join(f"`{m}`" for m in robot_models()) + "."]  # fmt: skip
    out += ["Controllers: " + "; ".join(f"`{n}` ({controller_class(n).summary})"
                                        for n in controller_names()) + ".", ""]  # fmt: skip
    for heading, form, cls, note in tables():
        out += [f"## {heading} (`{form}`)", "", note, "", *field_rows(cls), ""]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Write the reference to the file named in argv (default: print it)."""
    args = sys.argv[1:] if argv is None else argv
    text = reference()
    if args:
        Path(args[0]).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
