"""Scenario files: TOML validated into frozen dataclasses, without MuJoCo.

    from snod_mujoco.scenario import load_scenario, scenario_names

`load` (the loader and the `Scenario` dataclasses), `controller_tables`, `tables`, `expect`
(`[expect.<controller>]` tables), `write` (a scenario back as TOML), `reference` and
`reference_text` (docs/scenarios.md). Declared ranges (`core.fields`) and hard caps
(`core.limits`) live in `core/`, as every component declares its parameters with them. The
public names are exported lazily.
"""

from snod_mujoco.core.lazy import lazy_exports

_EXPORTS = {
    "Physics": "load",
    "RobotPlacement": "load",
    "Scenario": "load",
    "load_scenario": "load",
    "parse_scenario": "load",
    "scenario_names": "load",
    "scenario_notes": "load",
    "scenario_toml": "write",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
