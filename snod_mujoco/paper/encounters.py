"""Closed-loop runs for the paper's robot figures (Figs. 1 and 6): what `encounter_figures` draws.

`encounter_run` runs a scenario through the real closed loop (`sim.Episode`) and keeps what a
figure needs: robot paths and opinions from the episode's `HistoryObserver` (the `RunResult`),
human centres from MuJoCo's geom positions at the same period ends (as `sim.metrics` takes
them), collisions from MuJoCo contacts, and the run's metrics JSON object. No matplotlib here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from snod_mujoco.core.events import CollisionEvent
from snod_mujoco.scenario.load import load_scenario
from snod_mujoco.sim import Episode, StepInfo

__all__ = ["EncounterRun", "closest_approach", "encounter_run"]

_LABEL = {"nod": "NOD", "snod": "S-NOD", "goal": "goal-only"}


@dataclass(frozen=True)
class EncounterRun:
    """One closed-loop run, as the figures draw it (R robots, M humans, K control periods).

    Attributes:
        scenario, controller: what ran.
        t: end time of every period (K,) [s].
        start, human_start: robot (R, 2) and human (M, 2) positions at t = 0 [m].
        robots, humans: positions after every period (K, R, 2), (K, M, 2) [m], ground truth.
        z: the robots' opinions after every period (K, R).
        goals: robot goals (R, 2) [m]; radius_sums: r_robot + r_human per pair (R, M) [m].
        z_on: the spike threshold; events: the run's collision onsets; metrics: its JSON object.
    """

    scenario: str
    controller: str
    t: np.ndarray
    start: np.ndarray
    robots: np.ndarray
    human_start: np.ndarray
    humans: np.ndarray
    z: np.ndarray
    goals: np.ndarray
    radius_sums: np.ndarray
    z_on: float
    events: tuple[CollisionEvent, ...] = ()
    metrics: dict[str, Any] = field(default_factory=dict)

    def path(self, i: int) -> np.ndarray:
        """Robot i's path from its start (K + 1, 2) [m]."""
        return np.vstack([self.start[i], self.robots[:, i]])

    def human_path(self, j: int) -> np.ndarray:
        """Human j's path from its start (K + 1, 2) [m]."""
        return np.vstack([self.human_start[j], self.humans[:, j]])

    @property
    def label(self) -> str:
        """The controller's display name ("NOD", "S-NOD", ...)."""
        return _LABEL.get(self.controller, self.controller)


class _HumanCentres:
    """Observer: robot and human positions at t = 0, human centres after every period."""

    reads: tuple[str, ...] = ()  # it reads no observation field (`perception.base`)

    def start(self, episode: Episode) -> None:
        scene = episode.scene
        self._xpos, self._ids = scene.data.geom_xpos, scene.human_geom_ids
        self.start_robots = episode.positions
        self.rows = [self._xpos[self._ids, :2]]  # fancy indexing copies

    def step(self, episode: Episode, info: StepInfo) -> None:
        self.rows.append(self._xpos[self._ids, :2])

    def close(self, episode: Episode) -> None:
        pass


def encounter_run(scenario: str, controller: str, *, seed: int | None = None) -> EncounterRun:
    """Run a shipped scenario (name or .toml path) under a controller, headless, its whole
    duration; seed: the opinion-noise seed (default: the scenario's)."""
    sc = load_scenario(scenario)
    episode = Episode(sc, controller)
    humans = _HumanCentres()
    res = episode.run(seed=seed, observers=[humans])
    rows = np.array(humans.rows).reshape(-1, episode.scene.n_humans, 2)
    return EncounterRun(
        scenario=sc.name,
        controller=episode.controller_name,
        t=res.t,
        start=humans.start_robots,
        robots=res.positions,
        human_start=rows[0],
        humans=rows[1:],
        z=res.z,
        goals=np.asarray(episode.scene.goals, dtype=float),
        radius_sums=episode.proximity.radius_sums,
        z_on=sc.controller_params.opinion.z_on,
        events=tuple(res.events),
        metrics=res.metrics,
    )


def closest_approach(run: EncounterRun, i: int) -> tuple[int, int, float]:
    """Robot i's closest approach to any human over the period ends: (period index, human,
    surface clearance [m] = centre distance - (r_robot + r_human))."""
    d = run.robots[:, i, None, :] - run.humans  # (K, M, 2)
    gaps = np.hypot(d[..., 0], d[..., 1]) - run.radius_sums[i]
    kk, j = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
    return int(kk), int(j), float(gaps[kk, j])
