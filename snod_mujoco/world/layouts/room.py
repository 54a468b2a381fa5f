"""World type `room`: a closed walled room with pillars on a grid and boxes drawn from a seed.

Four walls (inner faces at x = +-length/2, y = +-width/2). `pillars` pillars (cylinders of
radius `pillar_size`, or square boxes of that half size) stand at the centres of the first cells
of an even grid over the room, row by row from -y; `boxes` boxes (half sizes drawn in
`box_size`, any yaw) are scattered from `seed` (`layouts.base.scatter`), `gap` from the walls,
the pillars and each other, and out of the keep-out discs and lanes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.world.layouts import register
from snod_mujoco.world.layouts.base import (
    MAX_OBSTACLES,
    Box,
    Cylinder,
    Layout,
    Shape,
    around,
    check_zones,
    require,
    scatter,
    wall_x,
    wall_y,
)


@register
@dataclass(frozen=True)
class RoomWorld:
    """A closed room with pillars (placed on a grid) and furniture boxes (drawn from a seed)."""

    name: ClassVar[str] = "room"
    summary: ClassVar[str] = "a closed room with pillars on a grid and boxes drawn from a seed"
    rank: ClassVar[int] = 2

    length: float = param(12.0, ge=1.0, le=200.0, unit="m", doc="inside, along x")
    width: float = param(8.0, ge=1.0, le=200.0, unit="m", doc="inside, along y")
    pillars: int = param(4, ge=0, le=MAX_OBSTACLES, doc="pillars, on an even grid")
    pillar_shape: str = param("cylinder", choices=("cylinder", "box"), doc="round or square")
    pillar_size: float = param(0.3, gt=0.0, le=10.0, unit="m", doc="radius, or half side")
    boxes: int = param(2, ge=0, le=MAX_OBSTACLES, doc="boxes drawn from the seed")
    box_size: tuple[float, float] = param(
        (0.25, 0.5), gt=0.0, le=10.0, unit="m", doc="(least, largest) half size of a box"
    )
    seed: int = param(0, ge=0, le=2**63 - 1, doc="seeds the boxes' draws")
    gap: float = param(0.8, ge=0.0, le=10.0, unit="m", doc="free space kept around each box")
    keep_out: tuple[tuple[float, float, float], ...] = param(
        (), unit="m", doc="discs (x, y, r) no box reaches into: starts, goals"
    )
    lanes: tuple[tuple[float, float, float, float, float], ...] = param(
        (), unit="m", doc="segments (x1, y1, x2, y2, r) no box comes within r of: paths"
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        require(self.box_size[0] <= self.box_size[1], "box_size", "least > largest")
        check_zones("keep_out", self.keep_out, 3)
        check_zones("lanes", self.lanes, 5)
        self._pillars()  # FieldError: they do not fit
        self.layout()  # FieldError: the boxes do not fit

    def _pillars(self) -> list[Shape]:
        n = self.pillars
        if n == 0:
            return []
        cols = max(1, math.ceil(math.sqrt(n * self.length / self.width)))
        rows = math.ceil(n / cols)
        dx, dy = self.length / cols, self.width / rows
        require(
            min(dx, dy) >= 2 * self.pillar_size * math.sqrt(2) + 0.5,
            "pillars",
            f"{n} pillars of size {self.pillar_size:g} m on a {cols} x {rows} grid leave less "
            f"than 0.5 m between them in a {self.length:g} m x {self.width:g} m room",
        )
        out: list[Shape] = []
        for k in range(n):
            x = -self.length / 2 + dx * (k % cols + 0.5)
            y = -self.width / 2 + dy * (k // cols + 0.5)
            s = self.pillar_size
            out.append(
                Cylinder(f"pillar{k}", x, y, s)
                if self.pillar_shape == "cylinder"
                else Box(f"pillar{k}", x, y, s, s)
            )
        return out

    def layout(self) -> Layout:
        """Walls `wall_north`, `wall_south`, `wall_east`, `wall_west`; `pillar<k>`, `box<k>`;
        usable: the room's inside."""
        hx, hy = self.length / 2, self.width / 2
        pillars = self._pillars()
        g = self.gap
        boxes = scatter(
            prefix="box",
            seed=self.seed,
            count=self.boxes,
            size=self.box_size,
            shape="box",
            area=(-hx + g, hx - g, -hy + g, hy - g),
            gap=g,
            keep_out=self.keep_out,
            lanes=self.lanes,
            placed=pillars,
            field="boxes",
        )
        walls = (
            wall_x("wall_north", -hx, hx, hy, 1.0),
            wall_x("wall_south", -hx, hx, -hy, -1.0),
            wall_y("wall_east", -hy, hy, hx, 1.0),
            wall_y("wall_west", -hy, hy, -hx, -1.0),
        )
        usable = (-hx, hx, -hy, hy)
        return Layout("room", around(usable), usable, (*walls, *pillars, *boxes))
