"""World type `corridor`: two walls along x, `width` apart (inner faces), `length` long.

`width = 4`, `length = 20` gives the walls of the shipped `corridor.xml` (x in [-10, 10], inner
faces at y = +-2, 0.1 m thick, 1 m high) on the same 24 m x 8 m floor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.world.layouts import register
from snod_mujoco.world.layouts.base import FLOOR_MARGIN, Layout, wall_x


@register
@dataclass(frozen=True)
class CorridorWorld:
    """A straight corridor along x, centred on the origin, open at both ends."""

    name: ClassVar[str] = "corridor"
    summary: ClassVar[str] = "two walls along x: a corridor of `width` and `length`"
    rank: ClassVar[int] = 0

    width: float = param(4.0, ge=0.1, le=100.0, unit="m", doc="between the inner wall faces")
    length: float = param(20.0, ge=1.0, le=1000.0, unit="m", doc="of the walls, along x")

    def __post_init__(self) -> None:
        check_ranges(self)

    def layout(self) -> Layout:
        """Walls `wall_left` (+y) and `wall_right`; usable: between them along their length."""
        hx, hy = self.length / 2, self.width / 2
        return Layout(
            model="corridor",
            floor=(-hx - FLOOR_MARGIN, hx + FLOOR_MARGIN, -hy - FLOOR_MARGIN, hy + FLOOR_MARGIN),
            usable=(-hx, hx, -hy, hy),
            shapes=(
                wall_x("wall_left", -hx, hx, hy, 1.0),
                wall_x("wall_right", -hx, hx, -hy, -1.0),
            ),
            passage=("width", self.width),
        )
