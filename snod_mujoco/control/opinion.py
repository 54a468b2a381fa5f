"""`OpinionController`: the law shared by the opinion-driven controllers.

Each control period, for R robots:
1. inputs from the observations (`control.inputs`): attention u, human proxy h, evidence b,
   adjacency A, the speed law's factor; a parked robot is judged standing, from humans only;
2. the opinions (z_i, u_s,i) integrate multi-agent S-NOD (paper eq. (5)) over the period with
   `model.rk4_step`, inputs held (zero-order hold, as on a real robot), in steps of at most
   `ode_dt`; with `noise > 0` an Euler-Maruyama increment is added after the RK4 steps;
3. spike onsets from the hysteresis detector;
4. (v, omega) from the shared steering and speed law (`control.steering`); a robot whose risk
   is above `alert_risk` drives at the speed law's speed, a parked one too (it dodges).

A subclass says only which opinion model it runs (`opinion_model`): S-NOD, NOD (Kus = 0), or
none (goal-only: z stays 0), from its own parameters (`Params`, `self.own`). The shared
components it reads are those of `uses` (`control.params`): the opinion model, the
perception-to-opinion map, the steering, the speed law and the task.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from snod_mujoco.control.base import ControlOutput, OpinionState
from snod_mujoco.control.inputs import opinion_inputs
from snod_mujoco.control.network import NetworkParams, adjacency
from snod_mujoco.control.params import ControllerParams
from snod_mujoco.control.steering import steer
from snod_mujoco.core.contracts import Observations
from snod_mujoco.model import SnodParams, rk4_step


class OpinionController:
    """Opinion-driven steering for R robots; subclasses pick the opinion model.

    Args:
        params: every component's parameters (this controller takes its own and those of
            `uses`); network: the coupling.
        goals: goal positions (R, 2) [m].
        dt: control period [s].
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    rank: ClassVar[int] = 100
    Params: ClassVar[type | None] = None
    uses: ClassVar[tuple[str, ...]] = ("opinion", "inputs", "steering", "speed", "task")
    # The observation fields the law reads (`opinion_inputs`, `adjacency`, `steer`): the
    # perception computes only these (`perception.base`), the others are None.
    reads: ClassVar[tuple[str, ...]] = (
        "position",
        "heading",
        "speed",
        "goal",
        "radius",
        "human_position",
        "human_velocity",
        "rho",
        "rho_surface",
        "eta_h",
        "robot_dist",
    )

    def __init__(
        self, params: ControllerParams, network: NetworkParams, goals: np.ndarray, dt: float
    ) -> None:
        self.own: Any = params.own(type(self))
        self.opinion, self.inputs = params.opinion, params.inputs
        self.steering, self.speed, self.task = params.steering, params.speed, params.task
        self.network = network
        self.goals = np.asarray(goals, dtype=float).reshape(-1, 2)
        self.n = len(self.goals)
        self.dt = float(dt)
        self.model = self.opinion_model()
        self._goals = self.goals.tolist()
        # The opinions integrate in RK4 steps of at most ode_dt, inputs held over the period.
        self._ode_steps = self.opinion.ode_steps(self.dt)
        self._ode_dt = self.dt / self._ode_steps
        self._kick = self.opinion.noise_kick(self.dt)
        # A robot that a mover threatens (its attention above that of the task's alert risk)
        # drives at the speed law's speed, even at its goal.
        self._alert = self.inputs.attention(self.task.alert_risk)
        self.state = OpinionState.initial(self.n, self.opinion, seed=0)

    def opinion_model(self) -> SnodParams | None:
        """The S-NOD constants this controller integrates (None: no opinion, z = 0)."""
        raise NotImplementedError

    def reset(self, seed: int) -> None:
        """Neutral opinions and a fresh noise stream seeded with `seed`."""
        self.state = OpinionState.initial(self.n, self.opinion, seed)

    def step(self, t: float, obs: Observations) -> ControlOutput:
        """Integrate the opinions over one control period and return the commands.

        Args:
            t: time at the start of the period [s].
            obs: observations of all robots at time t.
        """
        s, model = self.state, self.model
        u, h, b, speed = opinion_inputs(obs, self.inputs, self.speed, self.task, s.reached)
        if model is not None:
            A = adjacency(obs.robot_dist, self.network, self.opinion.a_self)
            for _ in range(self._ode_steps):
                s.z, s.us = rk4_step(s.z, s.us, self._ode_dt, model, A=A, u=u, b=b, h=h)
            if self.opinion.noise > 0:  # Euler-Maruyama increment, drawn outside the RK stages
                kick = self._kick
                xi = s.rng.standard_normal(self.n).tolist()
                s.z = [z + kick * x for z, x in zip(s.z, xi, strict=True)]
        spikes = s.detector.update(s.z)
        level = self._alert
        alert = [ui > level for ui in u]
        v, omega = steer(
            s.z,
            speed,
            obs.position,
            obs.heading,
            self._goals,
            s.reached,
            self.steering,
            self.task,
            alert,
        )
        Ku = model.Ku if model is not None else 0.0
        gain = [u[i] - s.us[i] + Ku * s.z[i] * s.z[i] for i in range(self.n)]
        # s.z and s.us are new lists every period (never changed in place); reached is.
        return ControlOutput(v, omega, s.z, s.us, u, gain, spikes, list(s.reached), h)
