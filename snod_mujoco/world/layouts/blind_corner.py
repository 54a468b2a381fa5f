"""World type `blind_corner`: a corridor with a side branch whose walls hide who comes out of it.

The main corridor runs along x, `width` between its walls (inner faces at y = +-width/2), from
x = -`arm`; the branch leaves it toward +y at x in [-width/2, width/2] and runs to y = `branch`.
`shape = "T"`: the main corridor goes on to x = +`arm` (a T-junction: its far wall has the
branch's opening); `shape = "L"`: it ends at the junction, closed by the branch's east wall (a
corner). The walls at the branch's mouth hide a person in the branch from a robot in the main
corridor until it steps out. Robot starts and goals may lie in the corridor or the branch
(`usable_regions`), not behind the walls.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.world.layouts import register
from snod_mujoco.world.layouts.base import THICKNESS, Layout, around, require, wall_x, wall_y


@register
@dataclass(frozen=True)
class BlindCornerWorld:
    """A T-junction or an L corner: a corridor and a side branch toward +y."""

    name: ClassVar[str] = "blind_corner"
    summary: ClassVar[str] = "a T-junction or L corner whose walls hide who comes out of the branch"
    rank: ClassVar[int] = 3

    shape: str = param("T", choices=("T", "L"), doc="T-junction, or L corner (no east arm)")
    width: float = param(2.5, ge=0.1, le=100.0, unit="m", doc="of the corridor and the branch")
    arm: float = param(8.0, ge=1.0, le=500.0, unit="m", doc="the corridor's ends: x = -arm, +arm")
    branch: float = param(8.0, ge=1.0, le=500.0, unit="m", doc="the branch's end: y = branch")

    def __post_init__(self) -> None:
        check_ranges(self)
        w = self.width / 2
        for name in ("arm", "branch"):
            value = getattr(self, name)
            require(
                value >= w + 0.5,
                name,
                f"{value:g} m leaves less than 0.5 m of arm beyond the junction "
                f"(width / 2 = {w:g} m)",
            )

    def layout(self) -> Layout:
        """Walls `wall_south` (the corridor's -y wall), `wall_north_west` (and, for a T,
        `wall_north_east`), `wall_branch_west`, `wall_branch_east`."""
        w, a, b, t = self.width / 2, self.arm, self.branch, THICKNESS
        east = a if self.shape == "T" else w
        shapes = [
            wall_x("wall_south", -a, east + (t if self.shape == "L" else 0.0), -w, -1.0),
            wall_x("wall_north_west", -a, -w, w, 1.0),
            wall_y("wall_branch_west", w, b, -w, -1.0),
        ]
        if self.shape == "T":
            shapes += [
                wall_x("wall_north_east", w, a, w, 1.0),
                wall_y("wall_branch_east", w, b, w, 1.0),
            ]
        else:
            shapes.append(wall_y("wall_branch_east", -w - t, b, w, 1.0))
        regions = ((-a, east, -w, w), (-w, w, w, b))
        usable = (-a, east, -w, b)
        return Layout(
            model="blind_corner",
            floor=around(usable),
            usable=usable,
            shapes=tuple(shapes),
            regions=regions,
            passage=("width", self.width),
        )
