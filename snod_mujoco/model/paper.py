"""The paper's parameter sets and experiments (Figs. 3, 4, 5), as named constants.

Each `Fig*Params` lists the numbers as the paper's caption gives them (and says which ones
are our choice) and exposes them as `SnodParams` (`.snod`, and `.nod_large` / `.nod_small`
for Fig. 3's two NOD runs), so call sites pass one parameter object, not loose keywords.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from snod_mujoco.model.integrate import PiecewiseConstant, Trajectory, simulate
from snod_mujoco.model.params import SnodParams

__all__ = [
    "FIG3",
    "FIG4",
    "FIG5",
    "FIG5_TOPOLOGIES",
    "Fig3Params",
    "Fig4Params",
    "Fig5Params",
    "fig3_input",
    "fig3_trajectories",
    "fig5_adjacency",
    "fig5_input",
    "fig5_trajectories",
]


@dataclass(frozen=True)
class Fig4Params:
    """Fig. 4 phase planes (paper caption): single agent, d = 1, a = 2 (u0* = 0.5), Ku = 2,
    Kus = 6, tau_us / tau_z = 10, initial (us, z) = (0.01, 0.01). Panels (u0, b) below.
    sigma is our choice (the paper says only "additive Gaussian white noise"): small enough
    that u0 = 0.1 never reaches z_on, large enough to kick the u0 = 0.5 saddle-node."""

    d: float = 1.0
    a: float = 2.0
    Ku: float = 2.0
    Kus: float = 6.0
    tau_z: float = 1.0
    tau_us: float = 10.0
    z0: float = 0.01
    us0: float = 0.01
    sigma: float = 0.02
    panels: tuple[tuple[float, float], ...] = ((0.1, 0.0), (0.5, 0.0), (0.7, 0.0), (0.7, 0.1))

    @property
    def snod(self) -> SnodParams:
        """The model constants (d, Ku, Kus, tau_z, tau_us)."""
        return SnodParams(d=self.d, Ku=self.Ku, Kus=self.Kus, tau_z=self.tau_z, tau_us=self.tau_us)


@dataclass(frozen=True)
class Fig3Params:
    """Fig. 3: NOD with large Ku1 and small Ku2 (Ku1 > Ku2 > d^3/(3a)) against S-NOD under
    b = +b_amp for t < t_switch, -b_amp after; initial (z, u0) = (0.01, 0.9) as in the paper.

    The paper gives no other numbers; ours: d = a = 1 (u0* = 1, so u0 = 0.9 sits below the
    pitchfork), Ku1 = 3 (folds at u0_dag ~ -0.81: at u0 = 0.9 both z != 0 branches exist for
    b = +-b_amp, so NOD stays on the one it reached first), Ku2 = 0.6 (u0_dag ~ 0.94 > 0.9:
    for b = +-b_amp only the branch that b favours exists, so NOD tracks, slowly, passing near
    a fold). S-NOD uses Ku1 with the Kus, tau_us below. Checked by tests/test_dynamics.py.
    """

    d: float = 1.0
    a: float = 1.0
    u0: float = 0.9
    Ku_large: float = 3.0
    Ku_small: float = 0.6
    Kus: float = 16.0
    tau_z: float = 1.0
    tau_us: float = 10.0
    z0: float = 0.01
    b_amp: float = 0.05
    t_switch: float = 100.0
    t_end: float = 200.0

    @property
    def snod(self) -> SnodParams:
        """S-NOD: Ku_large with Kus."""
        return SnodParams(
            d=self.d, Ku=self.Ku_large, Kus=self.Kus, tau_z=self.tau_z, tau_us=self.tau_us
        )

    @property
    def nod_large(self) -> SnodParams:
        """NOD (Kus = 0) with Ku_large."""
        return replace(self.snod, Kus=0.0)

    @property
    def nod_small(self) -> SnodParams:
        """NOD (Kus = 0) with Ku_small."""
        return replace(self.snod, Ku=self.Ku_small, Kus=0.0)


@dataclass(frozen=True)
class Fig5Params:
    """Fig. 5 network (paper caption): three agents, a_ii = 1, d = 1, Ku = 2.3, Kus = 16,
    u0 = 0.9, tau_us / tau_z = 20, |a_ik| = 0.1, b_1 = b1 on [t_on, t_off] = [10, 40] s only.

    The network is the text's "loop-free" one (`fig5_adjacency`, topology "loop_free"):
    a_21 = a_31 = a_32 = +-0.1 -- agent 1 is heard by 2 and 3, agent 2 by 3, no directed cycle.
    It is the network the paper's Fig. 6 discussion implies: with a_ik < 0 and constant
    |a_ik| "agent 3 prefers the opinion of agent 2", while in the robot team distance-dependent
    weights make robot 3 follow robot 1, which needs agent 3 to hear both (a star, where 3
    hears only 1, could not). Our choices (the paper gives only ratios and b_1 > 0):
    tau_z = 0.2 s (so tau_us = 4 s) and b1 = 0.2, with which agent 1 spikes repeatedly
    (5 times) over its input window; agents 2 and 3 then spike together (a_ik > 0) or
    alternately, both against agent 1 (a_ik < 0): the synchronized and anti-synchronized
    spiking of the text (tests/test_analysis.py)."""

    d: float = 1.0
    a_self: float = 1.0
    a_other: float = 0.1
    Ku: float = 2.3
    Kus: float = 16.0
    u0: float = 0.9
    tau_z: float = 0.2
    tau_us: float = 4.0
    b1: float = 0.2
    t_on: float = 10.0
    t_off: float = 40.0
    t_end: float = 60.0
    z0: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))

    @property
    def snod(self) -> SnodParams:
        """The model constants (d, Ku, Kus, tau_z, tau_us)."""
        return SnodParams(d=self.d, Ku=self.Ku, Kus=self.Kus, tau_z=self.tau_z, tau_us=self.tau_us)


FIG3 = Fig3Params()
FIG4 = Fig4Params()
FIG5 = Fig5Params()


def fig3_input(p: Fig3Params = FIG3) -> PiecewiseConstant:
    """Fig. 3's input: b = +b_amp until t_switch [s], -b_amp after."""
    return PiecewiseConstant([0.0, p.t_switch], [p.b_amp, -p.b_amp])


def fig3_trajectories(p: Fig3Params = FIG3, record_every: int = 1) -> Trajectory:
    """The Fig. 3 experiment: batch of three single agents under the switching input, in the
    order (NOD with Ku_large, NOD with Ku_small, S-NOD with Ku_large); dt = 0.01 [s]."""
    runs = (p.nod_large, p.nod_small, p.snod)
    # One parameter grid (3, 1) over the batch; d, tau_z, tau_us are the same for all three.
    params = SnodParams(
        Ku=np.array([[r.Ku] for r in runs]),
        Kus=np.array([[r.Kus] for r in runs]),
        d=p.d,
        tau_z=p.tau_z,
        tau_us=p.tau_us,
    )
    return simulate(
        p.t_end, 0.01, params, z0=p.z0, A=p.a, u=p.u0, b=fig3_input(p), record_every=record_every
    )


FIG5_TOPOLOGIES = ("loop_free", "star", "all")


def fig5_adjacency(sign: float, topology: str = "loop_free", p: Fig5Params = FIG5) -> np.ndarray:
    """Fig. 5 adjacency, a_ii = a_self and, with w = sign * a_other: "loop_free" (the figure)
    a_21 = a_31 = a_32 = w (agent k -> agent i for k < i: a directed acyclic graph); "star"
    a_21 = a_31 = w (agents 2 and 3 hear only agent 1); "all" every a_ik = w (i != k)."""
    w = math.copysign(p.a_other, sign)
    A = np.eye(3) * p.a_self
    if topology == "loop_free":
        return A + w * np.tril(np.ones((3, 3)), -1)
    if topology == "star":
        A[1, 0] = A[2, 0] = w
        return A
    if topology == "all":
        return A + w * (1.0 - np.eye(3))
    raise ValueError(f"fig5_adjacency: topology must be one of {FIG5_TOPOLOGIES}, got {topology!r}")


def fig5_input(p: Fig5Params = FIG5) -> PiecewiseConstant:
    """Fig. 5's input: b = (b1, 0, 0) on [t_on, t_off) [s], zero elsewhere."""
    return PiecewiseConstant([0.0, p.t_on, p.t_off], [[0.0] * 3, [p.b1, 0.0, 0.0], [0.0] * 3])


def fig5_trajectories(
    p: Fig5Params = FIG5, topology: str = "loop_free", record_every: int = 1
) -> Trajectory:
    """The Fig. 5 experiment: a batch of two three-agent networks, (agreement a_ik = +a_other,
    disagreement a_ik = -a_other), from z0, us = 0, under `fig5_input`; dt = 0.01 [s]."""
    A = np.stack([fig5_adjacency(s, topology, p) for s in (1.0, -1.0)])
    return simulate(
        p.t_end,
        0.01,
        p.snod,
        z0=np.array(p.z0),
        A=A,
        u=p.u0,
        b=fig5_input(p),
        record_every=record_every,
    )
