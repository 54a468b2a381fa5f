"""`OpinionController`: the law shared by the opinion-driven controllers.

Each control period, for R robots:
1. inputs from the observations (`control.inputs`): attention u, human proxy h, evidence b,
   adjacency A, the speed law's factor; a parked robot is judged standing, from humans only;
2. the opinions (z_i, u_s,i) integrate multi-agent S-NOD (paper eq. (5)) over the period with
   `model.rk4_step`, inputs held (zero-order hold, as on a real robot), in steps of at most
   `ode_dt`; with `noise > 0` an Euler-Maruyama increment is added after the RK4 steps;
3. spike onsets from the hysteresis detector;
4. (v, omega) from the shared steering and speed law (`control.steering`); a robot on alert
   (the task's decision from this period's attention, `task.GoalTask.alert`) drives at the speed
   law's speed, a parked one too (it dodges).

Whether a robot has arrived, is parked or on alert is the task's to decide (`task.GoalTask`);
the controller reads it (`step(t, obs, task)`).

A subclass says only which opinion model it runs (`opinion_model`): S-NOD, NOD (Kus = 0), or
none (goal-only: z stays 0), from its own parameters (`Params`, `self.own`). The shared
components it reads are those of `uses` (`control.params`): the opinion model, the
perception-to-opinion map, the steering, the speed law and the task.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from snod_mujoco.control.backoff import BackOffBudget
from snod_mujoco.control.base import OpinionState
from snod_mujoco.control.inputs import opinion_inputs
from snod_mujoco.control.network import NetworkParams, adjacency
from snod_mujoco.control.params import ControllerParams
from snod_mujoco.control.route import route_heading
from snod_mujoco.control.steering import steer
from snod_mujoco.core.contracts import (
    Command,
    ControlOutput,
    Event,
    Observations,
    Series,
    TelemetrySpec,
)
from snod_mujoco.model import SnodParams, rk4_step
from snod_mujoco.task.goal import GoalTask

# What every opinion controller reports (its recording's plots, its metrics' decision fields):
# one opinion per robot, its slow regulator, the attention and gain, the proxy h (plotted beside
# the commands), and the spike onsets, which are its decisions (dots on the z plot).
OPINION_TELEMETRY = TelemetrySpec(
    series=(
        Series("z", "opinion/z", "Opinion z (left > 0, right < 0), dots: spikes", state=True),
        Series("us", "opinion/u_s", "Slow regulator u_s", state=True, label="u_s"),
        Series("u", "attention/u", "Attention u"),
        Series("gain", "attention/gain", "Effective gain u - u_s + Ku z^2"),
        Series("h", "opinion/h", "Human-opinion proxy h", column=1),
    ),
    events=(
        Event("spikes", "spike", ((1, "up (left)"), (-1, "down (right)")), on="z", decision=True),
    ),
    risk="u",
)
_new_tuple = tuple.__new__  # a NamedTuple from all its fields, skipping the checks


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
    telemetry: ClassVar[TelemetrySpec] = OPINION_TELEMETRY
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
        "obstacles",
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
        # The attention a mover of a given risk draws: the task's alert level comes from it.
        self.attention = self.inputs.attention
        # At risk (for the decision latency) from the attention of a mover at risk 1/17.
        self.telemetry = dataclasses.replace(
            type(self).telemetry, risk_threshold=self.inputs.risk_attention
        )
        self._report = self.telemetry.Report
        self.state = OpinionState.initial(self.n, self.opinion, seed=0)
        self.backoff = BackOffBudget(self.n, self.speed.reverse_time, self.dt)

    def opinion_model(self) -> SnodParams | None:
        """The S-NOD constants this controller integrates (None: no opinion, z = 0)."""
        raise NotImplementedError

    def _aim(self, obs: Observations) -> list[float] | None:
        """The heading each robot aims for its goal by among the edges it perceives
        (`control.route`); None where no robot perceives any (the goals' bearings)."""
        walls = obs.obstacles
        if not walls or not any(walls):
            return None
        p = self.steering
        step = math.radians(p.route_step)
        return [
            route_heading(x, y, g[0], g[1], r, w, p.route_lookahead, p.route_margin, step)
            for (x, y), g, r, w in zip(obs.position, self._goals, obs.radius, walls, strict=True)
        ]

    def reset(self, seed: int) -> None:
        """Neutral opinions and a fresh noise stream seeded with `seed`."""
        self.state = OpinionState.initial(self.n, self.opinion, seed)
        self.backoff = BackOffBudget(self.n, self.speed.reverse_time, self.dt)

    def _drive(
        self,
        z: Any,
        speed: list[float],
        obs: Observations,
        goals: list[list[float]],
        distance: list[float],
        status: Any,
        alert: list[bool],
        aim: list[float],
    ) -> tuple[list[float], list[float]]:
        """(v, omega) from the shared steering and speed law (`control.steering.steer`):
        opinions z, speed factors, the point each robot steers to and its distance [m], the
        task's flags, who is on alert, and the headings it aims by [rad]."""
        return steer(
            z,
            speed,
            obs.position,
            obs.heading,
            goals,
            distance,
            status.arrived,
            self.steering,
            self.task,
            alert,
            obs.obstacles,
            obs.radius,
            aim,
        )

    def step(self, t: float, obs: Observations, task: GoalTask) -> ControlOutput:
        """Integrate the opinions over one control period and return the commands.

        Args:
            t: time at the start of the period [s].
            obs: observations of all robots at time t.
            task: the task, its decisions of this period made (`task.status`); it decides who
                is on alert from the attention computed here.
        """
        s, model, status = self.state, self.model, task.status
        aim = self._aim(obs)
        u, h, b, speed = opinion_inputs(
            obs, self.inputs, self.speed, self.task, status, aim, self.backoff
        )
        if model is not None:
            A = adjacency(obs.robot_dist, self.network, self.opinion.a_self)
            for _ in range(self._ode_steps):
                s.z, s.us = rk4_step(s.z, s.us, self._ode_dt, model, A=A, u=u, b=b, h=h)
            if self.opinion.noise > 0:  # Euler-Maruyama increment, drawn outside the RK stages
                kick = self._kick
                xi = s.rng.standard_normal(self.n).tolist()
                s.z = [z + kick * x for z, x in zip(s.z, xi, strict=True)]
        spikes = s.detector.update(s.z)
        alert = task.alert(u)
        v, omega = self._drive(s.z, speed, obs, self._goals, status.distance, status, alert, aim)
        Ku = model.Ku if model is not None else 0.0
        gain = [u[i] - s.us[i] + Ku * s.z[i] * s.z[i] for i in range(self.n)]
        # s.z and s.us are new lists every period (never changed in place).
        report = _new_tuple(self._report, (s.z, s.us, u, gain, h, spikes))
        return _new_tuple(ControlOutput, (_new_tuple(Command, (v, omega)), report))
