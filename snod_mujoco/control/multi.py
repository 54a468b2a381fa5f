"""`MultiOptionController`: the opinion law over N_o >= 2 options, on `model.multi` (issue 25).

Two readings of the options, from what the scenario gives (`make_controller(..., passages=)`):

- **passages** (a world's doors, a `[[passages]]` table): option j is passage j. Each period,
  per robot: the evidence b_ij, the scores and the added attention from `control.options` (how
  open each way is as the robot perceives it, its detour), the attention of the shared map
  (`control.inputs`: risk of the riskiest mover) plus that urgency, then `n` RK4 steps of the
  multi-option model (`model.multi.multi_rk4_step`, A from the network as for two options) and
  the spike onsets (`MultiSpikeDetector`: code j + 1 toward option j). The chosen option is the
  latest spike's: a robot commits at a spike and keeps it until its next; before its first,
  the top option. The robot heads through its chosen passage (`options.waypoint`) with the
  shared steering, speed law and walls (the opinion does not swerve it: the side law is the
  two-option controller's), then to its goal. A change of choice is a `switches` onset.
- **sides** (no passages): the two options are the two-option controller's, left and right of
  the movers, z_i = (x_i, -x_i), b_i = (b_i, -b_i), h_i = (h_i, -h_i) from the same inputs. This
  is eq. (5) exactly (`model.multi`), so it decides as `snod` does (option 0, code 1, is "up
  (left)"; option 1, code 2, "down (right)"), to rounding (tests/test_multi_navigation.py).

Subclasses say which model they run (`opinion_model`) and may choose otherwise (`choose`:
the heuristics of `controllers/doors.py`).
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from snod_mujoco.control.inputs import opinion_inputs
from snod_mujoco.control.network import NetworkParams, adjacency
from snod_mujoco.control.opinion import OpinionController
from snod_mujoco.control.options import (
    OptionInputParams,
    option_inputs,
    standing_cap,
    waypoint,
)
from snod_mujoco.control.params import ControllerParams
from snod_mujoco.control.route import route_heading
from snod_mujoco.core.contracts import (
    Command,
    ControlOutput,
    Event,
    Observations,
    Passage,
    Series,
    TelemetrySpec,
)
from snod_mujoco.core.errors import InputError
from snod_mujoco.model import SnodParams
from snod_mujoco.model.multi import MultiSpikeDetector, multi_rk4_step, project
from snod_mujoco.task.goal import GoalTask

SIDES = ("up (left)", "down (right)")  # the two-option controller's words, options 0 and 1
_new_tuple = tuple.__new__


def option_problem(own: OptionInputParams, passages: tuple[Passage, ...]) -> str | None:
    """What is wrong with `options` for these passages (None: nothing): N_o < 2, or an option
    with no passage (more options than passages, or other than 2 without any)."""
    k = own.options
    if k == 1:
        return "1 option: a decision needs at least 2 (0: one per passage)"
    if passages and k not in (0, len(passages)):
        word = f"option {len(passages) + 1} has no passage" if k > len(passages) else "passages"
        return f"{k} options for the scenario's {len(passages)} passages ({word}; 0: one each)"
    if not passages and k not in (0, 2):
        return (
            f"{k} options, but the scenario has no passages (no doors, no [[passages]]): "
            "option 3 has no passage; without any the options are the 2 sides"
        )
    return None


def telemetry(
    names: tuple[str, ...], decisions: bool, points: tuple[tuple[float, float], ...] = ()
) -> TelemetrySpec:
    """What a controller over these options reports: the opinion per option (with spike dots
    at the spiking option's value), u_s, the attention, the gain, the chosen option (0-based;
    its changes as dots; declared as the spec's `choice`, with the options' names and, for
    passages, their centres `points` [m]) and, with `decisions`, the spikes, its decision
    events."""
    n = len(names)
    words = tuple((j + 1, name) for j, name in enumerate(names))
    series = (
        Series("z", "opinion/z", f"Opinion z over {n} options, dots: spikes", n, state=True),
        Series("us", "opinion/u_s", "Slow regulator u_s", state=True, label="u_s"),
        Series("u", "attention/u", "Attention u"),
        Series("gain", "attention/gain", "Effective gain u - u_s + Ku |z|^2 / 2"),
        Series("choice", "option/choice", "Chosen option (0-based), dots: switches"),
    )
    events = (
        *((Event("spikes", "spike", words, on="z", decision=True),) if decisions else ()),
        Event("switches", "switch to", words, on="choice"),
    )
    return TelemetrySpec(
        series, events, risk="u", choice="choice", option_names=names, option_points=points
    )


class MultiOptionController(OpinionController):
    """The multi-option law for R robots (module docstring); `Params` a subclass of
    `OptionInputParams`, with the model's gains where it has an opinion."""

    takes_passages: ClassVar[bool] = True
    Params: ClassVar[type | None] = OptionInputParams
    telemetry: ClassVar[TelemetrySpec] = telemetry(SIDES, True)
    decides: ClassVar[bool] = True  # its spikes are decisions (the heuristics have none)

    def __init__(
        self,
        params: ControllerParams,
        network: NetworkParams,
        goals: np.ndarray,
        dt: float,
        passages: tuple[Passage, ...] = (),
    ) -> None:
        super().__init__(params, network, goals, dt)
        problem = option_problem(self.own, passages)
        if problem is not None:
            raise InputError("", "controller_params.options", problem)
        self.passages = tuple(passages)
        # People standing in the way are kept out of the intimate zone, as the speed law keeps
        # walking ones (`reverse_gap`), not at the walls' margin: a person standing in a door
        # walks out of it toward the robot waiting there.
        gap = min(max(self.speed.wall_margin, self.speed.reverse_gap), 2.0)
        self._people_law = dataclasses.replace(self.speed, wall_margin=gap)
        names = tuple(p.name or f"passage{j + 1}" for j, p in enumerate(passages)) or SIDES
        self.n_options = len(names)
        spec = telemetry(names, self.decides, tuple(p.centre for p in passages))
        self.telemetry = dataclasses.replace(spec, risk_threshold=self.inputs.risk_attention)
        self._report = self.telemetry.Report
        self.reset(0)

    def reset(self, seed: int) -> None:
        """Neutral opinions, no choice yet, a fresh noise stream seeded with `seed`."""
        super().reset(seed)
        n, k = self.n, getattr(self, "n_options", 2)
        self._z, self._us = np.zeros((n, k)), np.zeros(n)
        self._detector = MultiSpikeDetector(n, k, self.opinion.z_on, self.opinion.z_off)
        self.choice = [-1] * n  # -1: none yet
        self._spiked = [-1] * n  # the latest spike's option

    def choose(self, z: np.ndarray, scores: list[list[float]], spikes: list[int]) -> list[int]:
        """The chosen option of every robot (module docstring), from the new opinions z
        (R, N_o), the passages' scores and this period's spike onsets: the latest spike's
        option, and before any spike the top option."""
        out = []
        for i, row in enumerate(z.tolist()):
            if spikes[i]:
                self._spiked[i] = spikes[i] - 1
            out.append(self._spiked[i] if self._spiked[i] >= 0 else row.index(max(row)))
        return out

    def first(self, obs: Observations, i: int, scores: list[float]) -> int:
        """Robot i's option before any opinion: the passage of best score."""
        return int(np.argmax(scores))

    def _steps(self, model: SnodParams, A: Any, u: Any, b: Any, h: Any) -> None:
        z, us = self._z, self._us
        for _ in range(self._ode_steps):
            z, us = multi_rk4_step(z, us, self._ode_dt, model, A=A, u=u, b=b, h=h)
        if self.opinion.noise > 0:  # Euler-Maruyama increment, on the zero-sum subspace
            if self.passages:
                z = z + self._kick * project(self.state.rng.standard_normal(z.shape))
            else:  # the two-option controller's draws: x += kick xi
                xi = self._kick * np.asarray(self.state.rng.standard_normal(self.n))
                z = z + np.stack([xi, -xi], axis=-1)
        self._z, self._us = z, us

    def step(self, t: float, obs: Observations, task: GoalTask) -> ControlOutput:
        """Inputs, the opinions over one control period, the choice and the commands."""
        model, status, n = self.model, task.status, self.n
        if not self.passages:
            return self._sides(obs, task)
        b, scores, urgency, past = option_inputs(obs, self.passages, self._goals, self.own)
        prev = self.choice
        # The first period: the best score (`first`).
        choice = [c if c >= 0 else self.first(obs, i, scores[i]) for i, c in enumerate(prev)]
        targets, via = [], []
        for i in range(n):
            (x, y), (gx, gy) = obs.position[i], self._goals[i]
            wx, wy = waypoint(self.passages[choice[i]], x, y, gx, gy, obs.radius[i], self.own.lead)
            targets.append([wx, wy])
            via.append(
                ((wx - x) ** 2 + (wy - y) ** 2) ** 0.5 + ((gx - wx) ** 2 + (gy - wy) ** 2) ** 0.5
            )
        aim = self._aim_at(obs, targets)
        u, _, _, speed = opinion_inputs(
            obs, self.inputs, self.speed, self.task, status, aim, self.backoff
        )
        u = [ui + ei for ui, ei in zip(u, urgency, strict=True)]
        cruise = self.task.cruise_speed
        for i in range(n):  # people standing in its way stop it short (`options.standing_cap`)
            radii = obs.radius_sums(i)
            (x, y), people, vel = obs.position[i], obs.human_position[i], obs.human_velocity[i]
            speed[i] = standing_cap(
                speed[i], x, y, obs.heading[i], people, vel, radii, cruise, self._people_law
            )
        spikes = [0] * n
        if model is not None:
            A = np.asarray(adjacency(obs.robot_dist, self.network, self.opinion.a_self))
            self._steps(model, A, np.asarray(u), np.asarray(b), 0.0)
            spikes = self._detector.update(self._z)
        new = self.choose(self._z, scores, spikes)
        switches = [0] * n
        for i in range(n):
            if past[i]:  # through: the choice is kept
                new[i] = choice[i]
            elif prev[i] >= 0 and new[i] != prev[i]:
                switches[i] = new[i] + 1
        self.choice = new
        alert = task.alert(u)
        distance = [
            max(d, dist) if not a else dist
            for d, dist, a in zip(via, status.distance, status.arrived, strict=True)
        ]
        v, omega = self._drive([0.0] * n, speed, obs, targets, distance, status, alert, aim)
        return self._output(v, omega, u, spikes, switches, new)

    def _aim_at(self, obs: Observations, targets: list[list[float]]) -> list[float]:
        """The heading each robot aims by toward its target among the edges it perceives."""
        p = self.steering
        step = np.radians(p.route_step)
        walls = obs.obstacles or [[] for _ in targets]
        return [
            route_heading(x, y, g[0], g[1], r, w, p.route_lookahead, p.route_margin, step)
            for (x, y), g, r, w in zip(obs.position, targets, obs.radius, walls, strict=True)
        ]

    def _sides(self, obs: Observations, task: GoalTask) -> ControlOutput:
        """The two-option reading (module docstring): eq. (5) through the multi-option model."""
        model, status = self.model, task.status
        aim = self._aim(obs)
        u, h, b, speed = opinion_inputs(
            obs, self.inputs, self.speed, self.task, status, aim, self.backoff
        )
        spikes = [0] * self.n
        if model is not None:
            A = np.asarray(adjacency(obs.robot_dist, self.network, self.opinion.a_self))
            bb, hh = np.asarray(b), np.asarray(h)
            self._steps(model, A, np.asarray(u), np.stack([bb, -bb], -1), np.stack([hh, -hh], -1))
            spikes = self._detector.update(self._z)
        x = self._z[:, 0].tolist()
        new = self.choose(self._z, [], spikes)
        switches = [
            c + 1 if p >= 0 and c != p else 0 for c, p in zip(new, self.choice, strict=True)
        ]
        self.choice = new
        alert = task.alert(u)
        v, omega = self._drive(x, speed, obs, self._goals, status.distance, status, alert, aim)
        return self._output(v, omega, u, spikes, switches, new)

    def _output(
        self,
        v: list[float],
        omega: list[float],
        u: list[float],
        spikes: list[int],
        switches: list[int],
        choice: list[int],
    ) -> ControlOutput:
        model = self.model
        Ku = model.Ku if model is not None else 0.0
        z, us = self._z, self._us
        q = 0.5 * (z * z).sum(axis=-1)
        gain = (np.asarray(u) - us + Ku * q).tolist()
        fields = (z.copy(), us.tolist(), u, gain, [float(c) for c in choice])
        events = (spikes, switches) if self.decides else (switches,)
        report = _new_tuple(self._report, (*fields, *events))
        return _new_tuple(ControlOutput, (_new_tuple(Command, (v, omega)), report))


class OptionHeuristic(MultiOptionController):
    """A passage heuristic on the same inputs and steering (`controllers/nearest_door.py`,
    `controllers/door_goal.py`): no opinion (z stays 0), no spikes; its choices are its own
    (`choose`, `first`) and its changes its switches."""

    decides = False

    def opinion_model(self) -> None:
        return None
