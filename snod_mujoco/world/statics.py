"""The static geometry a robot can run into, as footprint edges (`core.segments`), from the MJCF.

The geoms are the scene's walls (`Scene.wall_geom_ids`: world geoms a chassis can collide
with). Each one's footprint, seen from above, is the convex hull of its shape projected on the
floor: a box's eight corners (any orientation), a mesh's vertices, and for the round shapes
(sphere, cylinder, capsule, ellipsoid) a 12-sided polygon that contains the circle of their
largest horizontal radius (exact for upright cylinders and capsules, conservative otherwise).
Planes are floors, not obstacles. Computed once per scene: the geoms never move.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from snod_mujoco.core.segments import Segment, circle_edges

_ROUND = {
    int(mujoco.mjtGeom.mjGEOM_SPHERE),
    int(mujoco.mjtGeom.mjGEOM_CYLINDER),
    int(mujoco.mjtGeom.mjGEOM_CAPSULE),
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID),
}


def _hull_edges(points: np.ndarray) -> list[Segment]:
    """The edges of the convex hull of planar points (n, 2), counter-clockwise."""
    from scipy.spatial import ConvexHull  # here: scipy.spatial is a quarter second of start-up

    hull = ConvexHull(points)
    ring = points[hull.vertices].tolist()  # counter-clockwise in 2-D
    return [(*ring[k], *ring[(k + 1) % len(ring)]) for k in range(len(ring))]


def geom_footprint(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> list[Segment]:
    """The footprint edges [m] of one geom at its current pose (empty for a plane)."""
    kind = int(model.geom_type[geom])
    pos, rot = data.geom_xpos[geom], data.geom_xmat[geom].reshape(3, 3)
    size = model.geom_size[geom]
    if kind == int(mujoco.mjtGeom.mjGEOM_PLANE):
        return []
    if kind == int(mujoco.mjtGeom.mjGEOM_BOX):
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        corners = pos + (signs * size) @ rot.T
        return _hull_edges(corners[:, :2])
    if kind == int(mujoco.mjtGeom.mjGEOM_MESH):
        mesh = int(model.geom_dataid[geom])
        start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        verts = pos + model.mesh_vert[start : start + count].astype(float) @ rot.T
        return _hull_edges(verts[:, :2])
    if kind in _ROUND:
        # Largest horizontal reach of the shape's own axes (an upright cylinder: its radius).
        radius = (
            float(size[0])
            if kind != int(mujoco.mjtGeom.mjGEOM_ELLIPSOID)
            else float(max(size[0], size[1]))
        )
        tilt = math.hypot(rot[0, 2], rot[1, 2])  # horizontal part of the geom's z axis
        if kind in (int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_CAPSULE)):
            radius += tilt * float(size[1])  # a tilted one reaches farther
        return circle_edges(float(pos[0]), float(pos[1]), radius)
    # Other shapes (height fields, SDFs): their bounding box.
    half = model.geom_aabb[geom, 3:]
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = pos + (signs * half + model.geom_aabb[geom, :3]) @ rot.T
    return _hull_edges(corners[:, :2])


def static_segments(model: mujoco.MjModel, geoms: np.ndarray | list[int]) -> list[Segment]:
    """The footprint edges [m] of every geom in `geoms` (world geoms: their pose does not
    depend on the state), in their order."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)  # the geoms' poses
    out: list[Segment] = []
    for g in geoms:
        out += geom_footprint(model, data, int(g))
    return out
