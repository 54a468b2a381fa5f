"""`snod scenario check FILE`: validate a scenario without running it and print it resolved.

The resolved scenario is the file as the loader understood it: every table and every field,
defaults filled in, as TOML that loads back into the same `Scenario`
(`parse_scenario(tomllib.loads(scenario_toml(s)))` equals `s`). Validation is
`scenario.load_scenario`'s: a bad file raises `InputError` (one line, exit 2). A file that is
valid but looks like a mistake gets warnings, e.g. a heading of 90 (headings are radians).
No MuJoCo is imported.
"""

from __future__ import annotations

import math

from snod_mujoco.scenario.load import Scenario, load_scenario
from snod_mujoco.scenario.write import scenario_toml
from snod_mujoco.world.worlds import world_label

# Angles [rad] beyond this are probably degrees: 2 pi, one full turn.
_FULL_TURN = 2.0 * math.pi


def warnings(s: Scenario) -> list[str]:
    """Valid but suspicious values, as `<field>: <why>` sentences."""
    out = []
    angles = [(f"robots[{i}].heading", r.heading) for i, r in enumerate(s.robots)]
    for j, h in enumerate(s.humans):
        if getattr(h, "heading", None) is not None:
            angles.append((f"humans[{j}].heading", h.heading))
        for k, (_, psi) in enumerate(getattr(h, "turns", ())):
            angles.append((f"humans[{j}].turns[{k}]", psi))
    for where, angle in angles:
        if abs(angle) > _FULL_TURN:
            out.append(
                f"{where}: {angle:g} rad is more than a full turn; angles are in radians "
                f"({angle:g} degrees would be {math.radians(angle):.4f})"
            )
    return out


def check_report(file: str) -> str:
    """What `snod scenario check FILE` prints: a verdict, any warnings, the resolved TOML.

    Raises:
        InputError: the file is not a valid scenario (nothing is printed then).
    """
    s = load_scenario(file)
    head = [
        f"# {s.source}: valid scenario {s.name!r}: {len(s.robots)} robot(s), "
        f"{len(s.humans)} human(s), {s.duration:g} s in world {world_label(s.world)!r}.",
        "# Resolved: every field, defaults filled in (docs/scenarios.md describes each).",
    ]
    head += [f"# warning: {w}" for w in warnings(s)]
    if s.controller_params.opinion.noise == 0:
        head.append(f"# note: seed {s.seed} changes nothing: controller_params.noise = 0")
    return "\n".join(head) + "\n\n" + scenario_toml(s)
