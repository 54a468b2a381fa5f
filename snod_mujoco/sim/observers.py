"""Observers of an `Episode`: they see every control period and never change the run.

What an observer is given: the episode as an `EpisodeView` (what it may read; `sim.Episode` is
one) and each period's `StepInfo`. Both are declared here, so that observers (here, the
recording's, the video's) depend on this module and not on the loop in `sim.episode`.

An observer has `start(episode)` (before the first period, after the reset), `step(episode,
info)` (after every period) and `close(episode)` (always, also when the run stops on an error).
`Episode.run` always attaches a `MetricsObserver`, whose rows also give the run's history
(`MetricsObserver.history`; `HistoryObserver` keeps the same for callers of `Episode.step`); the
recording is `recording.RecordingObserver`.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

import numpy as np

from snod_mujoco.core.contracts import Observations
from snod_mujoco.core.events import CollisionEvent
from snod_mujoco.sim.metrics import SocialInputs, metrics_json, robot_metrics
from snod_mujoco.task.goal import TaskStatus

if TYPE_CHECKING:
    from snod_mujoco.control import ControlOutput
    from snod_mujoco.scenario.load import Scenario
    from snod_mujoco.sim.proximity import Proximity
    from snod_mujoco.world.contacts import ContactMonitor
    from snod_mujoco.world.mocap import MoverDriver
    from snod_mujoco.world.scene import Scene


class StepInfo(NamedTuple):
    """What one control period produced, for observers.

    Attributes:
        k: index of the period (0 for the first).
        t: time at the end of the period [s].
        output: the controller's commands and opinion state for the period.
        events: collision onsets during the period, in time order.
        positions: robot positions at t (R, 2) [m], ground truth (MuJoCo body poses).
        obs: the observations the controller decided from (at the start of the period).
        task: the task's decisions for the period (`task.TaskStatus`: arrived, parked,
            reached, on alert), from those observations.
    """

    k: int
    t: float
    output: ControlOutput
    events: list[CollisionEvent]
    positions: np.ndarray
    obs: Observations
    task: TaskStatus


class EpisodeView(Protocol):
    """What an observer may read of the episode it observes (`sim.Episode` is one)."""

    scene: Scene
    scenario: Scenario
    controller_name: str
    humans: MoverDriver
    contacts: ContactMonitor
    proximity: Proximity
    seed: int
    dt: float  # control period [s]
    t: float  # simulated time [s]
    steps: int  # physics steps taken
    duration: float  # of the run [s]

    @property
    def positions(self) -> np.ndarray: ...


class Observer(Protocol):
    """Sees a run; must not change it."""

    def start(self, episode: EpisodeView) -> None: ...

    def step(self, episode: EpisodeView, info: StepInfo) -> None: ...

    def close(self, episode: EpisodeView) -> None: ...


class MetricsObserver:
    """Keeps what the run's metrics are computed from (`sim.metrics`), one row per period:
    robot and human positions, clearance to the nearest human (MuJoCo geometry, at the end of
    each period, `sim.proximity`), attention, spike onsets and the task's goal flags (never the
    controller's own word on its success); the per-step
    proximity is kept by the episode's `Proximity`. The metrics themselves are computed once, at
    the end.
    """

    def start(self, episode: EpisodeView) -> None:
        scene = episode.scene
        self._t: list[float] = []
        self._positions = [episode.positions]
        # Human centres: a bytes copy of all geom positions per period (cheaper than indexing).
        self._geoms = scene.data.geom_xpos.tobytes
        self._humans = [self._geoms()]
        self._clearance: list[np.ndarray] = []
        self._human_clearance = episode.proximity.clearance
        # The controller's outputs, whole: u and spikes are taken out at the end (one append per
        # period instead of two).
        self._outputs: list[ControlOutput] = []
        self._reached: list[list[bool]] = []  # the task's flags (new lists every period)

    def step(self, episode: EpisodeView, info: StepInfo) -> None:
        self._t.append(info.t)
        self._positions.append(info.positions)
        self._humans.append(self._geoms())
        self._clearance.append(self._human_clearance())
        self._outputs.append(info.output)
        self._reached.append(info.task.reached)

    def close(self, episode: EpisodeView) -> None:
        pass

    def history(self, n_robots: int) -> dict[str, np.ndarray]:
        """What `HistoryObserver` keeps, from the same rows (so `Episode.run` needs only this
        observer): t (K,) [s], positions (K, R, 2) [m], z / us / u (K, R)."""
        outs = self._outputs
        return {
            "t": np.array(self._t),
            "positions": np.array(self._positions[1:]).reshape(-1, n_robots, 2),
            "z": np.array([o.z for o in outs]).reshape(-1, n_robots),
            "us": np.array([o.us for o in outs]).reshape(-1, n_robots),
            "u": np.array([o.u for o in outs]).reshape(-1, n_robots),
        }

    def to_dict(self, episode: EpisodeView, wall_time: float) -> dict[str, Any]:
        """The metrics JSON object of the run so far."""
        scene, params = episode.scene, episode.scenario.controller_params
        n, prox = scene.n_robots, episode.proximity.summary()
        outs = self._outputs
        social = SocialInputs(
            goals=np.asarray(scene.goals, dtype=float),
            goal_tolerance=params.task.goal_tolerance,
            control_period=episode.dt,
            timestep=scene.timestep,
            humans=np.frombuffer(b"".join(self._humans)).reshape(
                len(self._humans), scene.model.ngeom, 3
            )[:, scene.human_geom_ids, :2],
            radius_sums=episode.proximity.radius_sums,
            u=np.fromiter(itertools.chain.from_iterable(o.u for o in outs), float).reshape(-1, n),
            risk_attention=params.inputs.risk_attention,  # at risk from 1/17 of the risk
            min_gap=prox.min_gap,
            min_contact=prox.min_contact,
            intimate_steps=prox.intimate_steps,
            personal_steps=prox.personal_steps,
        )
        robots = robot_metrics(
            scene.robot_names,
            np.array(self._t),
            np.array(self._positions),
            np.array(self._clearance),
            np.array([o.spikes for o in outs]),
            np.array(self._reached, dtype=bool),
            episode.contacts.events,
            social,
        )
        return metrics_json(
            robots,
            scenario=episode.scenario.name,
            controller=episode.controller_name,
            seed=episode.seed,
            sim_time=episode.t,
            steps=episode.steps,
            wall_time=wall_time,
        )


class HistoryObserver:
    """Keeps t, robot positions, z, u_s and u of every control period."""

    _FIELDS = ("t", "positions", "z", "us", "u")

    def start(self, episode: EpisodeView) -> None:
        self._n = episode.scene.n_robots
        self._rows: dict[str, list] = {f: [] for f in self._FIELDS}

    def step(self, episode: EpisodeView, info: StepInfo) -> None:
        rows, out = self._rows, info.output
        rows["t"].append(info.t)
        rows["positions"].append(info.positions)
        rows["z"].append(out.z)
        rows["us"].append(out.us)
        rows["u"].append(out.u)

    def close(self, episode: EpisodeView) -> None:
        pass

    def array(self, name: str) -> np.ndarray:
        """One quantity over the run: t (K,) [s], positions (K, R, 2) [m], z / us / u (K, R)."""
        if name == "t":
            return np.array(self._rows["t"])
        shape = (-1, self._n, 2) if name == "positions" else (-1, self._n)
        return np.array(self._rows[name]).reshape(shape)
