"""Static geometry as planar line segments, and the distances the controllers need from it.

A wall, a pillar or a box is seen from above as its footprint's edges: segments
(x1, y1, x2, y2) in the world frame [m]. The oracle perception passes the exact ones
(`world.statics` makes them from the MJCF); a sensing perception would fit them to a scan. The
controllers ask three questions of them, all for a disc (the robot's footprint):

- `point_distance`: how far a point is from a segment;
- `segment_distance`: how far two segments are apart (0 when they cross): the room a lane
  leaves to the walls;
- `free_distance`: how far a disc of radius r can travel along a direction before it touches
  any segment (0 when it touches one already): what the speed law and the steering keep.

Plain Python floats: a corridor is a few segments, and these run at the control rate, where
numpy's per-call overhead would cost more than the arithmetic. For whole runs at once (a path
checked against the walls, a peer's recorded states judged), `edge_distances` is numpy.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

Segment = tuple[float, float, float, float]  # x1, y1, x2, y2 [m]


def point_distance(px: float, py: float, s: Segment) -> float:
    """Distance [m] from the point (px, py) to the segment `s`."""
    x1, y1, x2, y2 = s
    ex, ey = x2 - x1, y2 - y1
    ee = ex * ex + ey * ey
    t = ((px - x1) * ex + (py - y1) * ey) / ee if ee > 0.0 else 0.0
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    return math.hypot(px - x1 - t * ex, py - y1 - t * ey)


def _cross(ax: float, ay: float, bx: float, by: float) -> float:
    return ax * by - ay * bx


def segments_cross(a: Segment, b: Segment) -> bool:
    """Whether the segments `a` and `b` cross or touch (not for collinear overlaps, which
    `segment_distance` finds: 0)."""
    ax1, ay1, ax2, ay2 = a
    bx1, by1, bx2, by2 = b
    ex, ey, fx, fy = ax2 - ax1, ay2 - ay1, bx2 - bx1, by2 - by1
    d = ex * fy - ey * fx
    if d == 0.0:
        return False
    gx, gy = bx1 - ax1, by1 - ay1
    s, t = (gx * fy - gy * fx) / d, (gx * ey - gy * ex) / d
    return 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0


def segment_distance(a: Segment, b: Segment) -> float:
    """Distance [m] between the segments `a` and `b`: 0 when they cross or touch."""
    ax1, ay1, ax2, ay2 = a
    bx1, by1, bx2, by2 = b
    ex, ey, fx, fy = ax2 - ax1, ay2 - ay1, bx2 - bx1, by2 - by1
    d = ex * fy - ey * fx
    gx, gy = bx1 - ax1, by1 - ay1
    if d != 0.0:  # not parallel: do they cross?
        s, t = (gx * fy - gy * fx) / d, (gx * ey - gy * ex) / d
        if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
            return 0.0
    # Apart: the closest pair involves an end point of one of them. `_d2` spelled out, squared
    # distances and one root (this runs for every lane and wall edge every control period).
    ee, ff = ex * ex + ey * ey, fx * fx + fy * fy
    best = math.inf
    for px, py, x1, y1, ux, uy, uu in (
        (ax1, ay1, bx1, by1, fx, fy, ff),
        (ax2, ay2, bx1, by1, fx, fy, ff),
        (bx1, by1, ax1, ay1, ex, ey, ee),
        (bx2, by2, ax1, ay1, ex, ey, ee),
    ):
        k = ((px - x1) * ux + (py - y1) * uy) / uu if uu > 0.0 else 0.0
        k = 0.0 if k < 0.0 else (1.0 if k > 1.0 else k)
        dx, dy = px - x1 - k * ux, py - y1 - k * uy
        d2 = dx * dx + dy * dy
        if d2 < best:
            best = d2
    return math.sqrt(best)


def _ray_circle(px: float, py: float, cx: float, cy: float, qx: float, qy: float, r: float):
    """Smallest t >= 0 at which p + t c enters the circle (q, r); inf if never."""
    fx, fy = px - qx, py - qy
    b = fx * cx + fy * cy
    disc = b * b - (fx * fx + fy * fy - r * r)
    if disc < 0.0:
        return math.inf
    t = -b - math.sqrt(disc)
    return t if t >= 0.0 else math.inf


def _ray_segment(px: float, py: float, cx: float, cy: float, s: Segment) -> float:
    """t >= 0 at which p + t c crosses the segment `s`; inf if never (or parallel)."""
    x1, y1, x2, y2 = s
    ex, ey = x2 - x1, y2 - y1
    d = _cross(cx, cy, ex, ey)
    if d == 0.0:
        return math.inf
    gx, gy = x1 - px, y1 - py
    t, u = _cross(gx, gy, ex, ey) / d, _cross(gx, gy, cx, cy) / d
    return t if t >= 0.0 and 0.0 <= u <= 1.0 else math.inf


def disc_travel(
    px: float,
    py: float,
    cx: float,
    cy: float,
    radius: float,
    s: Segment,
    limit: float = math.inf,
) -> float:
    """How far [m] a disc of `radius` [m] centred at p can move along the unit direction c
    before it touches the segment `s`: 0 if it touches it now and c points into it, inf if it
    never will (c pointing away from a segment it touches included) or only beyond `limit` [m].

    The disc touches `s` when its centre enters the capsule of `s` (the segment grown by
    `radius`): two sides parallel to `s` and a half circle at each end. The capsule is convex,
    so the distance to `s` along the ray is convex: a disc that moves away from the nearest
    point of `s` never comes back to it, and one that gets there has moved at least its gap.
    """
    x1, y1, x2, y2 = s
    ex, ey = x2 - x1, y2 - y1
    ee = ex * ex + ey * ey
    k = ((px - x1) * ex + (py - y1) * ey) / ee if ee > 0.0 else 0.0
    k = 0.0 if k < 0.0 else (1.0 if k > 1.0 else k)
    qx, qy = x1 + k * ex - px, y1 + k * ey - py  # to the nearest point of s
    qq = qx * qx + qy * qy
    if qx * cx + qy * cy <= 0.0:  # moving away from it (or along): never closer
        return math.inf
    if qq <= radius * radius:
        return 0.0
    if math.sqrt(qq) - radius >= limit:
        return math.inf
    length = math.sqrt(ee)
    best = min(
        _ray_circle(px, py, cx, cy, x1, y1, radius), _ray_circle(px, py, cx, cy, x2, y2, radius)
    )
    if length > 0.0:
        nx, ny = -ey / length * radius, ex / length * radius
        for side in ((x1 + nx, y1 + ny, x2 + nx, y2 + ny), (x1 - nx, y1 - ny, x2 - nx, y2 - ny)):
            t = _ray_segment(px, py, cx, cy, side)
            if t < best:
                best = t
    return best


def free_distance(
    px: float,
    py: float,
    heading: float,
    radius: float,
    segments: Iterable[Segment],
    max_range: float = math.inf,
) -> float:
    """How far [m] a disc of `radius` [m] at (px, py) can drive along `heading` [rad] before it
    touches any of `segments`, at most `max_range` [m] (0: it touches one now)."""
    cx, cy = math.cos(heading), math.sin(heading)
    best = max_range
    for s in segments:
        t = disc_travel(px, py, cx, cy, radius, s, best)
        if t < best:
            best = t
    return best


def box_edges(x: float, y: float, half_x: float, half_y: float, yaw: float) -> list[Segment]:
    """The four edges of a rectangle centred at (x, y) [m], half sizes [m], turned by `yaw`
    [rad] counter-clockwise, in order around it."""
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [
        (x + c * dx - s * dy, y + s * dx + c * dy)
        for dx, dy in ((half_x, half_y), (-half_x, half_y), (-half_x, -half_y), (half_x, -half_y))
    ]
    return [(*corners[k], *corners[(k + 1) % 4]) for k in range(4)]


def circle_edges(x: float, y: float, radius: float, sides: int = 12) -> list[Segment]:
    """A regular polygon of `sides` edges around the circle (x, y, radius) [m]: it contains the
    circle (its edges touch it), so a disc kept off the polygon is kept off the circle."""
    r = radius / math.cos(math.pi / sides)  # the circumradius of a polygon whose inradius is r
    pts = [
        (x + r * math.cos(2 * math.pi * k / sides), y + r * math.sin(2 * math.pi * k / sides))
        for k in range(sides)
    ]
    return [(*pts[k], *pts[(k + 1) % sides]) for k in range(sides)]


def edge_distances(
    points: np.ndarray, edges: Sequence[Segment] | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distances [m] from many points (..., 2) to every edge (S, 4): (..., S), and the nearest
    point of each edge (..., S, 2) [m]."""
    e4 = np.asarray(edges, dtype=float).reshape(-1, 4)
    a, e = e4[:, :2], e4[:, 2:] - e4[:, :2]
    ee = np.maximum((e * e).sum(axis=1), 1e-300)
    p = np.asarray(points, dtype=float)[..., None, :]  # (..., 1, 2)
    k = np.clip(((p - a) * e).sum(axis=-1) / ee, 0.0, 1.0)  # (..., S)
    nearest = a + k[..., None] * e  # (..., S, 2)
    return np.hypot(*np.moveaxis(p - nearest, -1, 0)), nearest
