"""Where a run happens: the floor region its agents use, to frame a camera on (the recording's
3D view, the video). Pure numpy: robots' starts and goals, and every human's scripted path."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np


class Region(NamedTuple):
    """An axis-aligned floor rectangle: centre (x, y) [m] and half-sizes (hx, hy) [m]."""

    center: np.ndarray
    half: np.ndarray


def agent_region(scene: Any, duration: float, margin: float = 1.5, samples: int = 61) -> Region:
    """The rectangle holding every robot's start and goal and every human's scripted path over
    [0, duration] [s], with `margin` [m] on each side (at least 2 m half-size each way).

    Args:
        scene: has `data`, `robot_body_ids`, `goals` (R, 2) [m] and `human_scripts`
            (objects with `poses(t)` -> (..., 3)).
        samples: times at which the human paths are sampled.
    """
    points = [scene.data.xpos[np.asarray(scene.robot_body_ids, dtype=int), :2]]
    points.append(np.asarray(scene.goals, dtype=float).reshape(-1, 2))
    t = np.linspace(0.0, max(float(duration), 0.0), samples)
    points += [np.asarray(h.poses(t))[:, :2] for h in scene.human_scripts]
    xy = np.concatenate(points)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    return Region(0.5 * (lo + hi), np.maximum(0.5 * (hi - lo) + margin, 2.0))
