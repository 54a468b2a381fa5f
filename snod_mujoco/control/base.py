"""What a controller is: the `Controller` protocol, its output, and the opinion state.

A controller turns the robots' observations (`core.contracts.Observations`, never MuJoCo) into
body commands (v, omega) once per control period. Its state lives in an `OpinionState`, apart
from the law, so `reset(seed)` starts a run afresh without rebuilding the controller.
Controllers register by name (`control.register`) and are built with
`control.make_controller(name, params, network, goals, dt)`; each declares its own parameters
and the shared components it uses (`Params`, `uses`: `control.params`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, NamedTuple, Protocol

import numpy as np

from snod_mujoco.control.opinion_model import OpinionParams
from snod_mujoco.core.contracts import Observations
from snod_mujoco.model import SpikeDetector


class ControlOutput(NamedTuple):
    """One control step for all R robots: commands, opinion state and spike onsets.

    Each field holds R values in robot order: a list (what the shipped controllers return:
    converting a few floats to arrays every period costs more than everything downstream does
    with them) or a 1-D array; consumers take either. Opinions are one number per robot;
    multi-option opinions would add an option axis to z (and spikes) and leave the rest as is.
    """

    v: Sequence[float]  # forward speed command [m/s]
    omega: Sequence[float]  # yaw rate command [rad/s]
    z: Sequence[float]  # opinion after the step
    us: Sequence[float]  # slow regulator after the step
    u: Sequence[float]  # attention used over the step
    gain: Sequence[float]  # effective gain u - u_s + Ku z^2
    spikes: Sequence[int]  # +1 / -1 at a spike onset this step, else 0
    reached: Sequence[bool]  # goal reached
    h: Sequence[float] = ()  # human opinion proxy used over the step (empty: none)


@dataclass
class OpinionState:
    """Everything a controller remembers between control periods, for R robots.

    Plain Python lists: the control loop updates a few floats per robot per period.
    """

    z: list[float]  # opinions (R,)
    us: list[float]  # slow regulators (R,)
    reached: list[bool]  # goal reached, latched (R,)
    detector: SpikeDetector  # decision-spike hysteresis
    rng: np.random.Generator  # opinion noise (drawn only when params.noise > 0)

    @classmethod
    def initial(cls, n: int, params: OpinionParams, seed: int) -> OpinionState:
        """Neutral opinions, u_s = 0, nobody at the goal, a fresh detector and noise stream."""
        return cls(
            z=[0.0] * n,
            us=[0.0] * n,
            reached=[False] * n,
            detector=SpikeDetector(n, z_on=params.z_on, z_off=params.z_off),
            rng=np.random.default_rng(seed),
        )


class Controller(Protocol):
    """A navigation controller for R robots (one object drives the whole team).

    Constructed as `cls(params, network, goals, dt)`: params a `control.ControllerParams`
    (it takes `params.own(cls)` and the components it uses), goals (R, 2) [m], dt the control
    period [s]. `reset(seed)` must be called before the first `step`.
    """

    name: ClassVar[str]  # the registry key, e.g. "snod"
    summary: ClassVar[str]  # one line for listings
    rank: ClassVar[int]  # position in listings (snod compare, --help); ties by name
    Params: ClassVar[type | None]  # its own parameters, a frozen dataclass (None: none)
    uses: ClassVar[tuple[str, ...]]  # the shared components it reads (`control.params.COMPONENTS`)
    # The `Observations` fields it reads: the perception may leave the others None
    # (`perception.base`). A controller without `reads` is given every field.
    reads: ClassVar[tuple[str, ...]]

    def reset(self, seed: int) -> None:
        """Start a new run: neutral state; `seed` seeds the opinion noise."""
        ...

    def step(self, t: float, obs: Observations) -> ControlOutput:
        """Commands for the control period that starts at t [s], from observations at t."""
        ...
