"""The recording's properties: everything needed to say what run a file holds and to redo it.

Shown in the viewer's recording panel (and by `rerun rrd stats`); read back with
`recording.read_properties`. Names and contents:

    run                 scenario, description, source, controller, seed, duration [s], noise,
                        whether the seed matters (noise > 0), versions (snod-mujoco, MuJoCo,
                        rerun-sdk, Python)
    controller_params   every parameter of the controller that ran: its own and those of the
                        shared components it uses (`control.controller_fields`), by the names
                        of `[controller_params]`
    network             every field of `control.NetworkParams`
    physics             timestep [s], control_period [s]
    scenario            the resolved scenario as TOML (`snod scenario check`'s output): robots,
                        humans, expectations, every default; `snod run FILE` replays it
    provenance          what made the file (`snod_mujoco.core.provenance`): versions of snod-mujoco
                        (and its git commit), MuJoCo, numpy, scipy, rerun-sdk, Python; the
                        platform, machine and CPU
"""

from __future__ import annotations

import dataclasses
import platform
from typing import TYPE_CHECKING, Any

import mujoco
import rerun as rr

import snod_mujoco
from snod_mujoco.control import controller_class
from snod_mujoco.core.provenance import provenance
from snod_mujoco.scenario.write import scenario_toml

if TYPE_CHECKING:
    from snod_mujoco.sim.observers import EpisodeView


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj) if f.init}


def run_properties(
    episode: EpisodeView, controller_params: dict[str, Any] | None = None
) -> dict[str, dict[str, Any]]:
    """The properties of a run of `episode` (after its reset: seed and duration are set).

    controller_params: the parameters the run's controller read (default: the registered
    controller's table, `ControllerParams.table`; a peer planner passes its own)."""
    s = episode.scenario
    if controller_params is None:
        controller_params = s.controller_params.table(controller_class(episode.controller_name))
    noise = s.controller_params.opinion.noise
    run = {
        "scenario": s.name,
        "description": s.description,
        "source": s.source,
        "controller": episode.controller_name,
        "seed": episode.seed,
        "seed_matters": noise > 0,
        "duration": float(episode.duration),
        "noise": noise,
        "snod_mujoco_version": snod_mujoco.__version__,
        "mujoco_version": mujoco.__version__,
        "rerun_sdk_version": rr.__version__,
        "python_version": platform.python_version(),
    }
    made = {k: str(v) for k, v in provenance().items()}  # properties hold no None
    return {
        "run": run,
        "controller_params": controller_params,
        "network": _fields(s.network),
        "physics": _fields(s.physics),
        "scenario": {"toml": scenario_toml(s)},
        "provenance": {**made, "rerun_sdk": rr.__version__},
    }
