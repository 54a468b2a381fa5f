"""What a controller is: the `Controller` protocol and the opinion state (its output, the
command and the telemetry it declared, are `core.contracts`': `ControlOutput`, `TelemetrySpec`).

A controller turns the robots' observations (`core.contracts.Observations`, never MuJoCo) into
body commands (v, omega) once per control period. Its state lives in an `OpinionState`, apart
from the law, so `reset(seed)` starts a run afresh without rebuilding the controller.
Controllers register by name (`control.register`) and are built with
`control.make_controller(name, params, network, goals, dt)`; each declares its own parameters
and the shared components it uses (`Params`, `uses`: `control.params`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np

from snod_mujoco.control.opinion_model import OpinionParams
from snod_mujoco.core.contracts import ControlOutput, Observations, TelemetrySpec
from snod_mujoco.model import SpikeDetector
from snod_mujoco.task.goal import GoalTask


@dataclass
class OpinionState:
    """Everything a controller remembers between control periods, for R robots.

    Plain Python lists: the control loop updates a few floats per robot per period.
    """

    z: list[float]  # opinions (R,)
    us: list[float]  # slow regulators (R,)
    detector: SpikeDetector  # decision-spike hysteresis
    rng: np.random.Generator  # opinion noise (drawn only when params.noise > 0)

    @classmethod
    def initial(cls, n: int, params: OpinionParams, seed: int) -> OpinionState:
        """Neutral opinions, u_s = 0, a fresh detector and noise stream."""
        return cls(
            z=[0.0] * n,
            us=[0.0] * n,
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
    # The attention it gives a mover of risk r in [0, 1] (the task's alert level is the
    # attention at its alert_risk); None: it has no attention, no robot is ever on alert.
    attention: Callable[[float], float] | None
    # What it reports each period (`core.contracts.TelemetrySpec`): declared on the class, an
    # instance may complete it from its parameters (the risk threshold).
    telemetry: TelemetrySpec
    # The `Observations` fields it reads: the perception may leave the others None
    # (`perception.base`). A controller without `reads` is given every field.
    reads: ClassVar[tuple[str, ...]]

    def reset(self, seed: int) -> None:
        """Start a new run: neutral state; `seed` seeds the opinion noise."""
        ...

    def step(self, t: float, obs: Observations, task: GoalTask) -> ControlOutput:
        """Commands for the control period that starts at t [s], from observations at t and
        the task's decisions of this period (`task.status`; `task.alert(u)` decides who is on
        alert from the controller's attention)."""
        ...
