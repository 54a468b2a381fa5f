"""The paper's model, pure numpy: imports neither mujoco nor rerun.

`params` (SnodParams, the model constants), `rhs` (eq. (5) and the state convention),
`integrate` (rk4_step, simulate), `spikes` (decision-spike detection), `analysis` (Lemma 1,
Props. 1-2, branches, nullclines, equilibria) and `paper` (the paper's parameter sets and
experiments). The public names of all of them are re-exported here; those of `analysis` on
first use, because it needs scipy.optimize, whose import (about 0.4 s) a simulation does not
need.
"""

import importlib
from typing import Any

from snod_mujoco.model.integrate import (
    SMALL_N,
    Input,
    PiecewiseConstant,
    Trajectory,
    rk4_step,
    simulate,
)
from snod_mujoco.model.paper import (
    FIG3,
    FIG4,
    FIG5,
    Fig3Params,
    Fig4Params,
    Fig5Params,
    fig3_input,
    fig3_trajectories,
    fig5_adjacency,
)
from snod_mujoco.model.params import ArrayLike, SnodParams
from snod_mujoco.model.rhs import snod_rhs
from snod_mujoco.model.spikes import SpikeDetector, Spikes, detect_spikes, spike_events

__all__ = [
    "FIG3",
    "FIG4",
    "FIG5",
    "SMALL_N",
    "ArrayLike",
    "Branch",
    "Equilibrium",
    "Fig3Params",
    "Fig4Params",
    "Fig5Params",
    "Input",
    "PiecewiseConstant",
    "SaddleNode",
    "SnodParams",
    "SpikeDetector",
    "Spikes",
    "Trajectory",
    "bifurcation_branches",
    "classify_pitchfork",
    "classify_point",
    "critical_Ku",
    "critical_attention",
    "detect_spikes",
    "fig3_input",
    "fig3_trajectories",
    "fig5_adjacency",
    "lemma1_coefficients",
    "nod_equilibrium_u0",
    "pq_coefficients",
    "rk4_step",
    "saddle_nodes",
    "simulate",
    "snod_equilibria",
    "snod_jacobian",
    "snod_rhs",
    "spike_events",
    "us_nullcline",
    "z_nullcline",
]


def __getattr__(name: str) -> Any:
    """The names of `analysis` (listed in `__all__`), imported on first use."""
    if name.startswith("_") or name == "analysis":  # import machinery probes: not ours
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    analysis = importlib.import_module(f"{__name__}.analysis")
    if name in analysis.__all__:
        return getattr(analysis, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
