"""A generated world's MuJoCo spec: a `layouts.base.Layout` as an `mujoco.MjSpec`.

`world_spec(world)` builds what a shipped MJCF world holds (models/worlds/corridor.xml's
conventions): `implicitfast`, the headlight, the checker floor plane (contype 1, conaffinity
0, group 0, its texture repeated once per metre), the light `sun`, each wall or obstacle a box
or cylinder geom of the world body (contype 4, conaffinity 0, group 0: touched by robot chassis
only, seen by the range sensor's rays in group 0, turned into footprint edges by
`world.statics`), and the custom numerics `usable_extent` (and `usable_regions`) that
`world.extent` reads. Pure function of the parameters: the same world gives the same model.
"""

from __future__ import annotations

from typing import Any

import mujoco

from snod_mujoco.world.layouts.base import Box, Cylinder

WALL_RGBA = [0.6, 0.6, 0.65, 1.0]  # the shipped walls' colour
OBSTACLE_RGBA = [0.55, 0.45, 0.35, 1.0]  # pillars, boxes and clutter
WALL_CONTYPE = 4  # touched by robot chassis only (their conaffinity 2 | 4 | 8)
USABLE_REGIONS = "usable_regions"  # custom numeric: x_min x_max y_min y_max per free rectangle


def world_spec(world: Any) -> mujoco.MjSpec:
    """The MjSpec of a world type's instance (`world.layouts`), uncompiled."""
    layout = world.layout()
    spec = mujoco.MjSpec()
    spec.modelname = layout.model
    spec.compiler.degree = False  # angles in radians, as the shipped files say
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.headlight.ambient = [0.4, 0.4, 0.4]
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    x0, x1, y0, y1 = layout.floor
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.85, 0.85, 0.85],
        rgb2=[0.75, 0.75, 0.75],
        width=512,
        height=512,
    )
    material = spec.add_material(name="floor", texrepeat=[x1 - x0, y1 - y0])
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    body = spec.worldbody
    body.add_light(
        name="sun", pos=[0, 0, 10], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    body.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        pos=[(x0 + x1) / 2, (y0 + y1) / 2, 0.0],
        size=[(x1 - x0) / 2, (y1 - y0) / 2, 0.1],
        material="floor",
        contype=1,
        conaffinity=0,
        group=0,
    )
    for s in layout.shapes:
        rgba = WALL_RGBA if s.name.startswith("wall") else OBSTACLE_RGBA
        common = {"name": s.name, "contype": WALL_CONTYPE, "conaffinity": 0, "group": 0}
        if isinstance(s, Box):
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[s.half_x, s.half_y, s.height / 2],
                pos=[s.x, s.y, s.height / 2],
                euler=[0.0, 0.0, s.yaw] if s.yaw else [0.0, 0.0, 0.0],
                rgba=rgba,
                **common,
            )
        elif isinstance(s, Cylinder):
            body.add_geom(
                type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                size=[s.radius, s.height / 2, 0.0],
                pos=[s.x, s.y, s.height / 2],
                rgba=rgba,
                **common,
            )
        else:  # pragma: no cover - Layout holds boxes and cylinders only
            raise TypeError(f"{type(s).__name__} is not a shape")
    spec.add_numeric(name="usable_extent", data=list(layout.usable), size=4)
    if layout.regions:
        data = [v for r in layout.regions for v in r]
        spec.add_numeric(name=USABLE_REGIONS, data=data, size=len(data))
    return spec
