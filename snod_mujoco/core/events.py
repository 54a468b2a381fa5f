"""Collision events: what MuJoCo contacts report, in a form metrics and recordings share.

Pure data (no MuJoCo): produced by `world.contacts.ContactMonitor`, counted by `sim.metrics`,
drawn by `recording`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

# Kinds of thing a robot's chassis can collide with, in the order of every count table.
COLLISION_KINDS = ("human", "robot", "wall")
CollisionKind = Literal["human", "robot", "wall"]


@dataclass(frozen=True)
class CollisionEvent:
    """The onset of contact between a robot's chassis and another geom.

    Attributes:
        time: time of the touching geometry [s].
        robot: the robot ("robot0", ...).
        kind: one of COLLISION_KINDS.
        other: the other body ("human1", "robot2") or, for a wall, the wall geom name.
        geom1: the robot's geom name; geom2: the other geom name.
        position: (3,) contact point in the world [m].
    """

    time: float
    robot: str
    kind: CollisionKind
    other: str
    geom1: str
    geom2: str
    position: np.ndarray
