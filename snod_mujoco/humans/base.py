"""The mover protocol: what a human is to the world, whatever moves it. Pure numpy, no MuJoCo.

A *mover type* is a frozen dataclass whose fields are its `[[humans]]` table (`type = "..."`
picks it from the registry, `humans.register`); it knows where it starts (`start_pose()`, the
pose the scene is built with) and makes the run-time mover (`mover()`), once per episode.

A *mover* (`Mover`) is reset at the start of every run (`reset(seed)`) and, before every physics
step it moves in, asked for its pose: `step(t, view) -> (x [m], y [m], heading [rad])`, where t
is the step's start time [s] and `view` the world as it is at t (`WorldView`: plain arrays, no
MuJoCo), so a mover may react to the robots and to the other movers.

A mover whose pose is a known function of time declares it (`ScriptedMover`: `scripted = True`,
a vectorised `poses(t)` and a `max_speed` bound): the world may then precompute its poses on the
step grid, skip the steps nothing observes (coarse stepping, `world.stepping`) and sample its
walk over a whole run (framing, the navground peers). Its `step(t, view)` is `poses(t)` at t and
ignores the view. A mover without that declaration is stepped every physics step of the run.
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple, Protocol

import numpy as np

Pose = tuple[float, float, float]  # (x [m], y [m], heading [rad], counter-clockwise from +x)


class States(NamedTuple):
    """Where N agents are and how they move, at one instant (world frame).

    Attributes:
        position: (N, 2) [m]; heading: (N,) [rad]; velocity: (N, 2) [m/s].
    """

    position: np.ndarray
    heading: np.ndarray
    velocity: np.ndarray


class WorldView(NamedTuple):
    """The world as one mover sees it at the start of a physics step (ground truth).

    Attributes:
        time: the step's start time [s].
        robots: every robot's chassis (free joint) position, yaw and planar velocity, at time.
        movers: every *other* mover (this one left out, scene order kept), as it stands: the pose
            it took for the step before (its start pose at t = 0), the velocity of that last
            move (zero at t = 0).
    """

    time: float
    robots: States
    movers: States


class Mover(Protocol):
    """A human at run time (see the module docstring)."""

    def reset(self, seed: int) -> None:
        """Back to the state at t = 0; seed: this mover's own seed for anything it draws."""
        ...

    def step(self, t: float, view: WorldView) -> Pose:
        """The pose (x [m], y [m], heading [rad]) to take for the physics step starting at t [s]."""
        ...


class ScriptedMover(Mover, Protocol):
    """A mover whose pose is a known function of time: the world's fast path."""

    scripted: ClassVar[bool]  # True

    @property
    def max_speed(self) -> float:
        """The fastest it ever moves [m/s] (bounds how fast a gap to it can close)."""
        ...

    def poses(self, t: np.ndarray | float) -> np.ndarray:
        """Poses at times t [s]: array (..., 3) of (x [m], y [m], heading [rad])."""
        ...


class MoverType(Protocol):
    """A `[[humans]]` table: a frozen dataclass registered under `name`.

    Attributes:
        name: the `type = "..."` that picks it; rank: its place in listings (then the name).
        summary: one sentence for the reference (docs/scenarios.md).
        field_doc: field name -> (unit, meaning) of every init field, for the reference.
    """

    name: ClassVar[str]
    rank: ClassVar[int]
    summary: ClassVar[str]
    field_doc: ClassVar[dict[str, tuple[str, str]]]

    def start_pose(self) -> Pose:
        """Where the mover stands at t = 0 (the scene is built with it)."""
        ...

    def mover(self) -> Mover:
        """A run-time mover of this type, in its t = 0 state (one per episode)."""
        ...


def is_scripted(mover: object) -> bool:
    """Does the mover declare the fast path (`ScriptedMover`)?"""
    return getattr(mover, "scripted", False) is True
