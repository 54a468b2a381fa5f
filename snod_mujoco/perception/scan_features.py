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
3. a cluster wider than a person (and no wider than `GROUP` of them) is cut where its range
   profile peaks by `split_depth` between two dips (`scipy.signal.find_peaks`): two people
   side by side, whose near sides are two dips in range, come apart; a wall (one dip) does not;
4. each cluster is split into straight pieces (split-and-merge: split at the point farthest from
   the chord while it is farther than `line_tolerance` [m]);
5. a cluster of at least `min_points` returns, at most `person_width` [m] across, whose points
   do not all lie on one straight piece is a *person detection*: a cylinder seen from one
   side, its centre `person_radius` [m] beyond the median range of its middle beams, along the
   bearing halfway between its two ends; anything else is *edges*: its straight pieces at
   least `min_edge` [m] long (walls, box sides, a pillar's faces, a door's jamb; a lone return
   is an edge of no length, a point the footprint must keep off).

A flat face narrower than `person_width` (a box end, a pillar's face seen square on) is an edge,
not a person; a person pressed against a wall is split from it by the range jump at its sides,
or, with none, taken as part of the wall. The clusters are what a 2-D lidar's usual pipelines
(segmentation by range jumps, then line extraction) give; they are this project's, small
enough to read in one screen, and tested on real scans of the MuJoCo scenes
(tests/test_scan_features.py).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.segments import Segment

GROUP = 4  # the most people side by side one cluster is searched for (wider: a wall)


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
        0.25,
        gt=0,
        le=2,
        unit="m",
        doc="a person's centre lies this far behind the middle of its returns",
    )
    min_edge: float = param(
        0.0, ge=0, le=5, unit="m", doc="shortest straight piece kept as an edge (0: all)"
    )
    breakpoint_angle: float = param(
        10.0, gt=1, lt=90, unit="deg", doc="incidence off grazing below which a surface breaks up"
    )
    min_points: int = param(3, ge=1, le=100, doc="fewest returns a person detection is made of")
    split_depth: float = param(
        0.05,
        gt=0,
        le=5,
        unit="m",
        doc="a wide cluster whose ranges rise this much between two dips is split there",
    )

    def __post_init__(self) -> None:
        check_ranges(self)


class ScanFeatures(NamedTuple):
    """A scan's edges (world frame [m]) and person detections (centres, world frame [m])."""

    edges: list[Segment]
    people: list[tuple[float, float]]


def _clusters(
    points: np.ndarray, valid: np.ndarray, gap: np.ndarray, closed: bool
) -> list[list[int]]:
    """Runs of consecutive valid beams (their indices), each within `gap[k]` [m] of the one
    before."""
    prev = np.empty_like(points)  # each beam's predecessor (the last beam's for beam 0)
    prev[1:], prev[0] = points[:-1], points[-1]
    step = np.hypot(points[:, 0] - prev[:, 0], points[:, 1] - prev[:, 1])
    valid_prev = np.empty_like(valid)
    valid_prev[1:], valid_prev[0] = valid[:-1], valid[-1]
    joined = valid & valid_prev & (step <= gap)  # joined[k]: beam k continues beam k-1's run
    if not closed:
        joined[0] = False
    idx = np.flatnonzero(valid)
    ids = idx.tolist()
    starts = np.flatnonzero(~joined[idx]).tolist()  # where in `ids` a run starts
    if not starts:  # nothing, or one surface all the way round
        return [ids] if ids else []
    bounds = [*starts, len(ids)]
    runs = [ids[a:b] for a, b in itertools.pairwise(bounds)]
    if starts[0] > 0:  # the first beams continue the last run across beam 0 (a full circle)
        runs[-1] += ids[: starts[0]]
    return runs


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


def _person_centre(
    ranges: np.ndarray,
    angles: np.ndarray,
    run: list[int],
    origin: tuple[float, float],
    radius: float,
) -> tuple[float, float]:
    """The centre [m] of a cylinder of `radius` [m] whose near side these beams returned.

    The arc's two ends are symmetric about the bearing to the centre; the beams nearest that
    bearing hit the cylinder's nearest point, at range rho - radius. The median range of the
    (up to) three middle beams, not the nearest return, whose noise is biased towards the
    scanner: at 2 m, 1 deg beams land 3.5 cm apart, 1 mm farther than the nearest point.
    """
    a0, a1 = float(angles[run[0]]), float(angles[run[-1]])
    mid = math.atan2(math.sin(a0) + math.sin(a1), math.cos(a0) + math.cos(a1))
    k = len(run) // 2
    middle = sorted(ranges[run[max(k - 1, 0) : k + 2]].tolist())
    near = middle[len(middle) // 2] + radius
    return origin[0] + near * math.cos(mid), origin[1] + near * math.sin(mid)


def _parts(run: list[int], ranges: np.ndarray, width: float, p: FeatureParams) -> list[list[int]]:
    """A cluster cut where its range profile peaks by `split_depth` between two dips: people
    side by side (their near sides two dips in range, the gap between them a peak) come apart
    into one cluster each; a wall's profile (one dip, at the foot of the perpendicular) and a
    cluster no wider than a person stay whole, and so does one wider than `GROUP` people side by
    side (a wall: the search would cost more than the rest of the scan). Peaks by
    `scipy.signal.find_peaks`' prominence."""
    if not p.person_width < width <= GROUP * p.person_width or len(run) < 2 * p.min_points:
        return [run]
    from scipy.signal import find_peaks  # here: scipy.signal costs a second of start-up

    peaks, _ = find_peaks(ranges[run], prominence=p.split_depth)
    if not len(peaks):
        return [run]
    cuts = [0, *(int(k) for k in peaks), len(run)]
    return [run[a:b] for a, b in itertools.pairwise(cuts) if b > a]


def _curved(xs: list[float], ys: list[float], run: list[int], tolerance: float) -> bool:
    """Whether some point of the run lies farther than `tolerance` [m] from the chord of its
    ends (a blob that is no straight piece: the first split of `_split`, all a person test
    needs). Plain floats: a blob is a few dozen points at most."""
    i, j = run[0], run[-1]
    ax, ay = xs[i], ys[i]
    ux, uy = xs[j] - ax, ys[j] - ay
    length = math.hypot(ux, uy)
    if length == 0.0:
        return any(math.hypot(xs[k] - ax, ys[k] - ay) > tolerance for k in run)
    limit = tolerance * length
    return any(abs(ux * (ys[k] - ay) - uy * (xs[k] - ax)) > limit for k in run[1:-1])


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
    dphi = abs(float(b[1] - b[0])) if len(b) > 1 else 0.0  # evenly spaced beams
    lam = math.radians(p.breakpoint_angle)
    before = np.empty_like(safe)  # the range of the beam before each
    before[1:], before[0] = safe[:-1], safe[-1]
    gap = np.maximum(p.cluster_gap, before * (math.sin(dphi) / math.sin(max(lam - dphi, 1e-6))))
    xs, ys = points.T.tolist()
    hypot, min_points, wide = math.hypot, p.min_points, p.person_width
    for cluster in _clusters(points, valid, gap, closed):
        i, j = cluster[0], cluster[-1]
        width = hypot(xs[j] - xs[i], ys[j] - ys[i])
        for run in _parts(cluster, r, width, p) if width > wide else (cluster,):
            i, j = run[0], run[-1]
            small = hypot(xs[j] - xs[i], ys[j] - ys[i]) <= wide
            # Too few returns for a person: they are something static all the same (a door's
            # jamb seen from inside the door, a pillar's edge), kept as edges.
            person = small and len(run) >= min_points and len(run) > 2
            if person and _curved(xs, ys, run, p.line_tolerance):
                people.append(_person_centre(r, angles, run, (x, y), p.person_radius))
                continue
            first, last = run[0], run[-1]
            # A run is consecutive beams (a slice: a view) but for the one across beam 0.
            contiguous = last - first + 1 == len(run)
            pts = points[first : last + 1] if contiguous else points[run]
            for a, c in _split(pts, p.line_tolerance):
                x1, y1, x2, y2 = pts[a, 0], pts[a, 1], pts[c, 0], pts[c, 1]
                if hypot(x2 - x1, y2 - y1) >= p.min_edge:
                    edges.append((float(x1), float(y1), float(x2), float(y2)))
    return ScanFeatures(edges, people)
