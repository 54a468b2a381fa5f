"""Where a run happens: the floor rectangle a camera frames (the recording's 3D view, the video).

Framed on the robots, not on everything that moves: the robots' starts, goals and paths, and the
humans only while they are within `NEAR` [m] of a robot. A human's scripted walk may go on for
tens of metres past the robots (the team scenarios' walkers reach x = -31 m); framing it too
made the robots a small cluster off to one side. So the rectangle is at most the robots' extent
plus `NEAR + margin` on each side, however far the humans walk.

Two framings, pure numpy, each from what is known when it is made:
- `run_region`: after a run, from where the robots were at every control period and where the
  humans were at the same periods (the recording, written when the run is over): what happened,
  whatever moved the humans;
- `planned_region`: before a run, from the robots' starts and goals and what can be known of
  the humans: a scripted mover's whole walk (its fast path, `humans.base.ScriptedMover`), of any
  other mover only where it starts, since where it goes depends on the run (the video, which
  renders while the run goes on; it widens the rectangle itself when a robot leaves it,
  `widened`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from snod_mujoco.humans.base import is_scripted

NEAR = 3.0  # [m] a human within this centre distance of a robot is framed
MARGIN = 1.5  # [m] around the framed points, once the robots' paths are known
PLANNED_MARGIN = 2.5  # [m] before the run: S-NOD's swerves leave the start-goal box by <= 1.7 m
MIN_HALF = 2.0  # [m] least half-size each way


class Region(NamedTuple):
    """An axis-aligned floor rectangle: centre (x, y) [m] and half-sizes (hx, hy) [m]."""

    center: np.ndarray
    half: np.ndarray

    @property
    def lo(self) -> np.ndarray:
        """The lower-left corner (x, y) [m]."""
        return self.center - self.half

    @property
    def hi(self) -> np.ndarray:
        """The upper-right corner (x, y) [m]."""
        return self.center + self.half

    def contains(self, xy: Any) -> np.ndarray:
        """Which of the points xy (..., 2) [m] lie inside the rectangle (bool (...,))."""
        d = np.abs(np.asarray(xy, dtype=float) - self.center)
        return np.all(d <= self.half, axis=-1)


def _box(points: np.ndarray, margin: float) -> Region:
    lo, hi = points.min(axis=0), points.max(axis=0)
    return Region(0.5 * (lo + hi), np.maximum(0.5 * (hi - lo) + margin, MIN_HALF))


def run_region(
    robot_xy: Any,
    goals: Any,
    human_xy: Any = None,
    *,
    near: float = NEAR,
    margin: float = MARGIN,
) -> Region:
    """The rectangle of a run: every robot position and goal, and every human position within
    `near` [m] of a robot at the same period, with `margin` [m] around them.

    Args:
        robot_xy: robot positions (K, R, 2) [m], one row per control period (the start too).
        goals: (R, 2) [m].
        human_xy: human positions (K, M, 2) [m] at the same periods (None or M = 0: none).
    """
    robots = np.asarray(robot_xy, dtype=float).reshape(-1, np.shape(goals)[0], 2)
    points = [robots.reshape(-1, 2), np.asarray(goals, dtype=float).reshape(-1, 2)]
    if human_xy is not None and np.size(human_xy):
        humans = np.asarray(human_xy, dtype=float).reshape(len(robots), -1, 2)
        d = np.linalg.norm(humans[:, :, None, :] - robots[:, None, :, :], axis=-1)  # (K, M, R)
        points.append(humans[d.min(axis=2) <= near])
    return _box(np.concatenate(points), margin)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [m] of points p (N, 2) to each segment a[i]-b[i] (R, 2): (N, R)."""
    ab = b - a
    length2 = np.maximum(np.sum(ab * ab, axis=-1), 1e-12)
    s = np.clip(np.einsum("nrk,rk->nr", p[:, None, :] - a, ab) / length2, 0.0, 1.0)
    closest = a + s[..., None] * ab
    return np.linalg.norm(p[:, None, :] - closest, axis=-1)


def planned_region(
    scene: Any,
    duration: float,
    movers: Sequence[Any] = (),
    *,
    near: float = NEAR,
    margin: float = PLANNED_MARGIN,
    samples: int = 121,
) -> Region:
    """The rectangle before a run: every robot's start and goal, and every human position that
    can be known before the run within `near` [m] of a robot's straight start-goal line, with
    `margin` [m] around them.

    Args:
        scene: has `data` (at the start), `robot_body_ids`, `human_body_ids`, `goals` (R, 2)
            [m].
        movers: the run's movers, one per human in scene order (`humans.base.Mover`): a
            scripted one's positions over [0, duration] [s]; of any other its start (the
            scene's data), the only place known before the run.
        samples: times at which the scripted movers are sampled.
    """
    starts = scene.data.xpos[np.asarray(scene.robot_body_ids, dtype=int), :2]
    goals = np.asarray(scene.goals, dtype=float).reshape(-1, 2)
    points = [starts, goals]
    if len(movers):
        t = np.linspace(0.0, max(float(duration), 0.0), samples)
        at = scene.data.xpos[np.asarray(scene.human_body_ids, dtype=int), :2]
        walked = np.concatenate(
            [
                np.asarray(h.poses(t))[:, :2] if is_scripted(h) else at[j : j + 1]
                for j, h in enumerate(movers)
            ]
        )
        points.append(walked[_segment_distance(walked, starts, goals).min(axis=1) <= near])
    return _box(np.concatenate(points), margin)


def widened(region: Region, xy: Any, margin: float = MARGIN) -> Region:
    """`region`, grown (never shrunk) so that the points xy (..., 2) [m] lie at least `margin`
    [m] inside it; the same object when they already do."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    lo = np.minimum(region.lo, xy.min(axis=0) - margin)
    hi = np.maximum(region.hi, xy.max(axis=0) + margin)
    if np.array_equal(lo, region.lo) and np.array_equal(hi, region.hi):
        return region
    return Region(0.5 * (lo + hi), 0.5 * (hi - lo))
