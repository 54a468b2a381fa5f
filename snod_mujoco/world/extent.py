"""A built world's extent: its floor (the plane geoms) and the usable part it may declare.

`floor_extent(scene)` and `usable_extent(scene)` (x_min, x_max, y_min, y_max) [m], read from the
MJCF: `sim.placement` checks a scenario's starts and goals against them, and campaign samples are
drawn inside them (`campaign.randomize`). A world may also name the free rectangles inside its
usable extent (`usable_regions`: a corner's two arms), where starts and goals must then lie.
"""

from __future__ import annotations

import mujoco

from snod_mujoco.core.errors import InputError
from snod_mujoco.world.generate import USABLE_REGIONS
from snod_mujoco.world.scene import Scene
from snod_mujoco.world.worlds import world_source


def floor_extent(scene: Scene) -> tuple[float, float, float, float] | None:
    """(x_min, x_max, y_min, y_max) [m] of the world's plane geoms (axis-aligned), or None when
    the world has no plane of finite size."""
    m = scene.model
    planes = [
        g
        for g in range(m.ngeom)
        if m.geom_bodyid[g] == 0 and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE
    ]
    boxes = []
    for g in planes:
        hx, hy = (float(v) for v in m.geom_size[g, :2])
        if hx <= 0 or hy <= 0:  # size 0: an infinite plane
            return None
        x, y = (float(v) for v in m.geom_pos[g, :2])
        boxes.append((x - hx, x + hx, y - hy, y + hy))
    if not boxes:
        return None
    return (
        min(b[0] for b in boxes),
        max(b[1] for b in boxes),
        min(b[2] for b in boxes),
        max(b[3] for b in boxes),
    )


USABLE_EXTENT = "usable_extent"  # the world's custom numeric: x_min x_max y_min y_max [m]


def usable_extent(scene: Scene) -> tuple[float, float, float, float] | None:
    """(x_min, x_max, y_min, y_max) [m] declared by the world's custom numeric `usable_extent`,
    or None when it declares none.

    Raises:
        InputError: the numeric is not four numbers with x_min < x_max and y_min < y_max
            (file: the world, field "usable_extent").
    """
    m = scene.model
    names = [m.numeric(i).name for i in range(m.nnumeric)]
    if USABLE_EXTENT not in names:
        return None
    data = [float(v) for v in m.numeric(USABLE_EXTENT).data]
    if len(data) != 4 or not (data[0] < data[1] and data[2] < data[3]):
        what = f"{data} is not x_min x_max y_min y_max [m], x_min < x_max and y_min < y_max"
        raise InputError(world_source(scene.world), USABLE_EXTENT, what)
    return data[0], data[1], data[2], data[3]


def usable_regions(scene: Scene) -> list[tuple[float, float, float, float]]:
    """The rectangles (x_min, x_max, y_min, y_max) [m] of the world's custom numeric
    `usable_regions` (four numbers each), or [] when it declares none (all of the extent).

    Raises:
        InputError: not a whole number of rectangles, or one with min >= max.
    """
    m = scene.model
    if USABLE_REGIONS not in [m.numeric(i).name for i in range(m.nnumeric)]:
        return []
    data = [float(v) for v in m.numeric(USABLE_REGIONS).data]
    rects = [tuple(data[k : k + 4]) for k in range(0, len(data), 4)]
    if len(data) % 4 or not all(r[0] < r[1] and r[2] < r[3] for r in rects):
        what = f"{data} is not x_min x_max y_min y_max [m] per rectangle, min < max"
        raise InputError(world_source(scene.world), USABLE_REGIONS, what)
    return rects  # type: ignore[return-value]
