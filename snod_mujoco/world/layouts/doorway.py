"""World type `doorway`: a walled strip along x crossed by a wall with one door (a bottleneck).

Side walls along x at y = +-width/2 (inner faces), `length` long, like a wide corridor; at
x = `wall_x` a wall across it, `THICKNESS` thick, with one opening `door_width` wide centred at
y = `door_y`. Whatever goes from one side to the other goes through the door.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.world.layouts import register
from snod_mujoco.world.layouts.base import THICKNESS, Layout, around, require, wall, wall_x


@register
@dataclass(frozen=True)
class DoorwayWorld:
    """A wall across a walled strip, with one door: the bottleneck both sides must pass."""

    name: ClassVar[str] = "doorway"
    summary: ClassVar[str] = "a wall across a walled strip with one door of `door_width`"
    rank: ClassVar[int] = 1

    length: float = param(16.0, ge=2.0, le=1000.0, unit="m", doc="of the side walls, along x")
    width: float = param(8.0, ge=0.1, le=100.0, unit="m", doc="between the side walls' faces")
    door_width: float = param(1.2, ge=0.1, le=100.0, unit="m", doc="of the door's opening")
    door_y: float = param(0.0, ge=-50.0, le=50.0, unit="m", doc="the door's centre (y)")
    wall_x: float = param(0.0, ge=-500.0, le=500.0, unit="m", doc="the crossing wall's centre (x)")

    def __post_init__(self) -> None:
        check_ranges(self)
        hy = self.width / 2
        require(
            self.door_width <= self.width,
            "door_width",
            f"{self.door_width:g} m is wider than the wall across ({self.width:g} m)",
        )
        lo, hi = self.door_y - self.door_width / 2, self.door_y + self.door_width / 2
        require(
            lo >= -hy - 1e-9 and hi <= hy + 1e-9,
            "door_y",
            f"a door at y = {self.door_y:g} m, {self.door_width:g} m wide, reaches past the side "
            f"walls at y = +-{hy:g} m",
        )
        hx = self.length / 2
        require(
            abs(self.wall_x) + THICKNESS / 2 + 0.5 <= hx,
            "wall_x",
            f"{self.wall_x:g} m leaves less than 0.5 m of floor on one side (x in "
            f"[{-hx:g}, {hx:g}] m)",
        )

    def layout(self) -> Layout:
        """Walls `wall_left`, `wall_right` along x; `wall_door_low` (below the door, -y) and
        `wall_door_high` across; usable: between the side walls along their length."""
        hx, hy, t = self.length / 2, self.width / 2, THICKNESS / 2
        x0, x1 = self.wall_x - t, self.wall_x + t
        lo, hi = self.door_y - self.door_width / 2, self.door_y + self.door_width / 2
        shapes = [wall_x("wall_left", -hx, hx, hy, 1.0), wall_x("wall_right", -hx, hx, -hy, -1.0)]
        if lo > -hy + 1e-9:
            shapes.append(wall("wall_door_low", x0, x1, -hy, lo))
        if hi < hy - 1e-9:
            shapes.append(wall("wall_door_high", x0, x1, hi, hy))
        usable = (-hx, hx, -hy, hy)
        return Layout(
            model="doorway",
            floor=around(usable),
            usable=usable,
            shapes=tuple(shapes),
            passage=("door_width", self.door_width),
        )
