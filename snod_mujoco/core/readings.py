"""The contract between the world's sensors and perception: types only, importing nothing of
`world/`, `perception/` or `control/`.

- `SensorReadings`: what the robots' sensors read at one instant, uninterpreted (`world.sensors`
  fills it from MuJoCo's sensordata, a perception reads it).
- `Scan`: one robot's planar range scan (`world.scan` casts it), part of the readings when a
  perception asks for scans.
- `Known`: what a perception is told rather than senses, fixed for a scene (footprints, goals).

Plain Python floats in lists, as `Observations` are: the readings of a few agents, every control
period, cost less as lists than as numpy arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from snod_mujoco.core.contracts import Pair
from snod_mujoco.core.segments import Segment


class Scan(NamedTuple):
    """One robot's planar range scan.

    Attributes:
        time: when it was cast [s].
        pose: the scanner's (x [m], y [m], heading [rad]) then, world frame (its own odometry
            would give it on a real robot; here its site's pose, as its framepos does).
        ranges: (beams,) range per beam [m], inf where nothing returned.
        bearings: (beams,) each beam's bearing in the robot frame [rad], counter-clockwise.
    """

    time: float
    pose: tuple[float, float, float]
    ranges: np.ndarray
    bearings: np.ndarray


class SensorReadings(NamedTuple):
    """The sensors' readings at one instant (world frame), R robots, M humans.

    Attributes:
        time: `data.time` of the readings [s].
        robot_position: [R] (x, y) of each robot's base site (framepos) [m].
        robot_axis: [R] (x, y) of each robot's forward axis (framexaxis), unit length in 3-D
            (its planar part may be a little shorter when the chassis tilts).
        speed: [R] signed forward speed (velocimeter x, robot frame) [m/s].
        yaw_rate: [R] gyro z [rad/s] (counter-clockwise positive).
        human_position: [M] (x, y) of each human's base site (framepos) [m]: every human,
            at any range and through walls (a perfect position sensor, for an oracle).
        scans: [R] each robot's range scan cast at this instant (None for a robot without a
            scanner, or none due now); None when the perception reads no scans.
    """

    time: float
    robot_position: list[Pair]
    robot_axis: list[Pair]
    speed: list[float]
    yaw_rate: list[float]
    human_position: list[Pair]
    scans: list[Scan | None] | None = None


class Known(NamedTuple):
    """What a perception knows of the scene without sensing it (fixed for a scene).

    Attributes:
        goal: [R][2] each robot's goal [m] (the task's).
        robot_radius: [R] each robot's footprint radius [m] (its description).
        human_radius: [M] each human's radius [m] (the scene's; an oracle's knowledge).
        walls: the footprint edges of every static thing a robot can touch (walls, pillars,
            boxes; `world.statics`), world frame [m], counter-clockwise around each footprint
            (its outside on the right of each edge): the map an oracle knows exactly.
    """

    goal: list[list[float]]
    robot_radius: list[float]
    human_radius: list[float]
    walls: tuple[Segment, ...] = ()
