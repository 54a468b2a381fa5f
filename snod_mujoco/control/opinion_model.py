"""The opinion model's parameters (component `opinion`, set in a scenario's `[controller_params]`),
shared by the opinion controllers: S-NOD and NOD add their own gains (`controllers/snod.py`,
`controllers/nod.py`), goal-only keeps z = 0 and only its spike detector.

The law they parametrize is `control.opinion.OpinionController` (multi-agent eq. (5), RK4 steps
of at most `ode_dt` over each control period, noise, decision spikes) on `model.rk4_step`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snod_mujoco.core.errors import FieldError
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.model.params import SnodParams


@dataclass(frozen=True)
class OpinionParams:
    """Opinion dynamics (paper eq. (5)) without the controllers' gains: Fig. 5's d and a_self,
    Fig. 4's tau_z and tau_us, the noise, the integration step, and the decision-spike
    detector (`z_off` must be smaller than `z_on`)."""

    d: float = param(1.0, gt=0, doc="opinion damping (paper eq. (5))")
    a_self: float = param(
        1.0, gt=0, doc="self-reinforcement a_ii; critical attention u* = d / a_self"
    )
    tau_z: float = param(0.15, ge=1e-3, unit="s", doc="opinion time constant (at least 1 ms)")
    tau_us: float = param(
        1.5, ge=1e-3, unit="s", doc="slow regulator time constant (10 tau_z; at least 1 ms)"
    )
    # Additive white noise on z: tau_z dz = f dt + noise dW, i.e. each control period
    # z += (noise / tau_z) sqrt(dt) xi.
    noise: float = param(
        0.0,
        ge=0,
        unit="sqrt(s)",
        doc="white noise on z: each period z += (noise / tau_z) sqrt(dt) xi; the only use of "
        "the seed",
    )
    # One RK4 step per 0.1 s control period stays within 0.01 of z (5 mm of path) from a 0.01 s
    # reference on the shipped scenarios. At least 0.1 ms; a period takes at most
    # limits.MAX_RK4_STEPS steps (checked per scenario).
    ode_dt: float = param(
        0.1, ge=1e-4, unit="s", doc="largest RK4 step of the opinions within a control period"
    )
    # Decision spikes (docs/design.md): hysteresis on |z|.
    z_on: float = param(
        0.5, gt=0, doc="|z| above which a decision spike begins (counted once, at its onset)"
    )
    z_off: float = param(0.25, gt=0, doc="|z| below which the spike detector re-arms")

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.z_off >= self.z_on:
            raise FieldError("z_off", "must be smaller than z_on")

    def model(self, Ku: float, Kus: float) -> SnodParams:
        """The S-NOD constants of this model with a controller's gains Ku and Kus."""
        return SnodParams(d=self.d, Ku=Ku, Kus=Kus, tau_z=self.tau_z, tau_us=self.tau_us)

    def ode_steps(self, dt: float) -> int:
        """RK4 steps per control period of `dt` [s]: as few as keep each within `ode_dt`."""
        return max(1, math.ceil(dt / self.ode_dt - 1e-9))

    def noise_kick(self, dt: float) -> float:
        """The noise's standard deviation on z over one control period of `dt` [s]."""
        return (self.noise / self.tau_z) * math.sqrt(dt)
