"""What a planar range scan shows: straight edges (walls, boxes) and round blobs (people), in the
world frame. No MuJoCo: ranges and the robot's pose in, segments and detections out.

`scan_features(ranges, bearings, pose, params)`:

1. each beam with a return becomes a point (x, y) [m] from the robot's pose;
2. consecutive points (in beam order, the ends joined for a full circle) farther apart than
   the breakpoint distance, or with a beam between them that returned nothing, start a new
   cluster. The distance is adaptive (Borges and Aldon's breakpoint detector): at range r with
   beams dphi apart, the larger of `cluster_gap` and r sin(dphi) / sin(lambda - dphi), the
   spacing of returns from a surface seen at `breakpoint_angle` lambda off grazing; so a wall
   seen far along it stays one cluster instead of a row of single points;
3. each cluster is split into straight pieces (split-and-merge: split at the point farthest from
   the chord while it is farther than `line_tolerance` [m]);
4. a cluster of at least `min_points` returns, at most `person_width` [m] across, whose points
   do not all lie on one straight piece is a *person detection*: a cylinder seen from one
   side, its centre the least-squares fit of a circle of radius `person_radius` [m] to the
   returns; anything else of at least `min_points` returns is *edges*: its straight pieces
   longer than `min_edge` [m] (walls, box sides, a pillar's faces). Smaller clusters are
   dropped.

A flat face narrower than `person_width` (a box end, a pillar's face seen square on) is an edge,
not a person; a person pressed against a wall is split from it by the range jump at its sides,
or, with none, taken as part of the wall. The clusters are what a 2-D lidar's usual pipelines
(segmentation by range jumps, then line extraction) give; they are this project's, small
enough to read in one screen, and tested on real scans of the MuJoCo scenes
(tests/test_scan_features.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.segments import Segment


@dataclass(frozen=True)
class FeatureParams:
    """How a scan is cut into edges and people."""

    cluster_gap: float = param(
        0.3, gt=0, le=5, unit="m", doc="consecutive returns farther apart start a new cluster"
    )
    line_tolerance: float = param(
        0.05, gt=0, le=1, unit="m", doc="a point this far off a straight piece splits it"
    )
    person_width: float = param(
        0.8, gt=0, le=5, unit="m", doc="widest cluster that may be a person"
    )
    person_radius: float = param(
        0.25, gt=0, le=2, unit="m", doc="the radius of the circle fitted to a person's returns"
    )
    min_edge: float = param(
        0.1, ge=0, le=5, unit="m", doc="shortest straight piece kept as an edge"
    )
    breakpoint_angle: float = param(
        10.0, gt=1, lt=90, unit="deg", doc="incidence off grazing below which a surface breaks up"
    )
    min_points: int = param(3, ge=1, le=100, doc="fewest returns a person detection is made of")

    def __post_init__(self) -> None:
        check_ranges(self)


class ScanFeatures(NamedTuple):
    """A scan's edges (world frame [m]) and person detections (centres, world frame [m])."""

    edges: list[Segment]
    people: list[tuple[float, float]]


def _clusters(
    points: np.ndarray, valid: np.ndarray, gap: np.ndarray, closed: bool
) -> list[np.ndarray]:
    """Index runs of consecutive valid beams, each within `gap[k]` [m] of the one before."""
    n = len(points)
    step = np.hypot(*(points - np.roll(points, 1, axis=0)).T)
    breaks = ~(valid & np.roll(valid, 1) & (step <= gap))  # breaks[k]: a cluster starts at k
    if not closed:
        breaks[0] = True
    runs, current = [], []
    for k in range(n):
        if not valid[k]:
            if current:
                runs.append(current)
            current = []
            continue
        if breaks[k] and current:
            runs.append(current)
            current = []
        current.append(k)
    if current:
        runs.append(current)
    # A full circle whose first and last runs touch across beam 0 is one cluster.
    if closed and len(runs) > 1 and runs[0][0] == 0 and not breaks[0]:
        runs[0] = runs.pop() + runs[0]
    return [np.asarray(r) for r in runs]


def _split(points: np.ndarray, tolerance: float) -> list[tuple[int, int]]:
    """Split-and-merge: (first, last) index pairs of straight pieces of an ordered cluster."""
    out, stack = [], [(0, len(points) - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            out.append((i, j))
            continue
        a, b = points[i], points[j]
        ab = b - a
        length = math.hypot(*ab)
        rel = points[i + 1 : j] - a
        if length > 0:
            dist = np.abs(ab[0] * rel[:, 1] - ab[1] * rel[:, 0]) / length
        else:
            dist = np.hypot(rel[:, 0], rel[:, 1])
        far = int(np.argmax(dist))
        if dist[far] > tolerance:
            mid = i + 1 + far
            stack += [(mid, j), (i, mid)]
        else:
            out.append((i, j))
    return sorted(out)


def _circle_centre(
    pts: np.ndarray, origin: tuple[float, float], radius: float, iterations: int = 5
) -> tuple[float, float]:
    """The centre [m] of the circle of known `radius` [m] nearest (least squares) the returns.

    Starts one radius behind the arc's middle, along the ray from the scanner, and takes a few
    Gauss-Newton steps on sum_k (|p_k - c| - radius)^2: with the radius known, the few returns
    of one side of a cylinder fix its centre far better than the nearest return alone (whose
    noise is biased towards the scanner).
    """
    mid = pts.mean(axis=0)
    ray = mid - np.asarray(origin)
    c = mid + radius * ray / max(math.hypot(*ray), 1e-9)
    for _ in range(iterations):
        d = pts - c
        dist = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
        jac = -d / dist[:, None]  # d|p - c| / dc
        res = dist - radius
        step, *_ = np.linalg.lstsq(jac, -res, rcond=None)
        c = c + step
        if math.hypot(*step) < 1e-6:
            break
    return float(c[0]), float(c[1])


def scan_features(
    ranges: np.ndarray,
    bearings: np.ndarray,
    pose: tuple[float, float, float],
    params: FeatureParams | None = None,
    closed: bool = True,
) -> ScanFeatures:
    """The edges and person detections of one scan (module docstring).

    Args:
        ranges: per beam [m], inf for no return; bearings: per beam, robot frame [rad].
        pose: the scanner's (x [m], y [m], heading [rad]) when it scanned.
        closed: the beams go all the way round (a 360 deg scan), so the last beam neighbours
            the first.
    """
    p = params or FeatureParams()
    x, y, heading = pose
    r = np.asarray(ranges, dtype=float)
    valid = np.isfinite(r)
    angles = heading + np.asarray(bearings, dtype=float)
    safe = np.where(valid, r, 0.0)
    points = np.stack([x + safe * np.cos(angles), y + safe * np.sin(angles)], axis=1)
    edges: list[Segment] = []
    people: list[tuple[float, float]] = []
    b = np.asarray(bearings, dtype=float)
    dphi = float(np.median(np.abs(np.diff(b)))) if len(b) > 1 else 0.0
    lam = math.radians(p.breakpoint_angle)
    before = np.roll(safe, 1)  # the range of the beam before each
    adaptive = before * math.sin(dphi) / math.sin(max(lam - dphi, 1e-6))
    gap = np.maximum(p.cluster_gap, adaptive)
    for run in _clusters(points, valid, gap, closed):
        pts = points[run]
        width = math.hypot(*(pts[-1] - pts[0])) if len(pts) > 1 else 0.0
        pieces = _split(pts, p.line_tolerance)
        straight = len(pieces) == 1 and len(pts) > 2
        if len(pts) < p.min_points and width <= p.person_width:
            continue  # too few returns to say what it is
        if width <= p.person_width and not straight:
            people.append(_circle_centre(pts, (x, y), p.person_radius))
            continue
        for i, j in pieces:
            a, b = pts[i], pts[j]
            if math.hypot(*(b - a)) >= p.min_edge:
                edges.append((float(a[0]), float(a[1]), float(b[0]), float(b[1])))
    return ScanFeatures(edges, people)
