"""World type `cluttered`: an open floor with obstacles drawn from a seed.

`count` obstacles (cylinders and/or boxes, sizes in `size`, any yaw) are scattered over `area`
(`layouts.base.scatter`): `gap` from each other, out of the keep-out discs (starts, goals) and
lanes (robot lines, human paths) given. No walls: the floor is `area` grown by `margin`, and
robot starts and goals may lie anywhere on it outside the obstacles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.world.layouts import register
from snod_mujoco.world.layouts.base import (
    MAX_OBSTACLES,
    Layout,
    around,
    check_zones,
    require,
    scatter,
)


@register
@dataclass(frozen=True)
class ClutteredWorld:
    """An open floor with boxes and cylinders scattered from a seed, off the keep-out zones."""

    name: ClassVar[str] = "cluttered"
    summary: ClassVar[str] = "an open floor with obstacles drawn from a seed, off keep-out zones"
    rank: ClassVar[int] = 4

    area: tuple[float, float, float, float] = param(
        (-6.0, 6.0, -5.0, 5.0), ge=-1000.0, le=1000.0, unit="m",
        doc="(x_min, x_max, y_min, y_max): where the obstacles lie",
    )  # fmt: skip
    margin: float = param(4.0, ge=0.0, le=100.0, unit="m", doc="floor beyond the area")
    count: int = param(12, ge=0, le=MAX_OBSTACLES, doc="obstacles")
    shape: str = param(
        "mixed", choices=("mixed", "box", "cylinder"), doc="their shape (mixed: either, evenly)"
    )
    size: tuple[float, float] = param(
        (0.2, 0.5), gt=0.0, le=10.0, unit="m", doc="(least, largest) radius or half size"
    )
    seed: int = param(0, ge=0, le=2**63 - 1, doc="seeds the obstacles' draws")
    gap: float = param(0.6, ge=0.0, le=10.0, unit="m", doc="least distance between obstacles")
    keep_out: tuple[tuple[float, float, float], ...] = param(
        (), unit="m", doc="discs (x, y, r) no obstacle reaches into: starts, goals"
    )
    lanes: tuple[tuple[float, float, float, float, float], ...] = param(
        (), unit="m", doc="segments (x1, y1, x2, y2, r) no obstacle comes within r of: paths"
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        x0, x1, y0, y1 = self.area
        require(x0 < x1 and y0 < y1, "area", "must be (x_min, x_max, y_min, y_max), min < max")
        require(self.size[0] <= self.size[1], "size", "least > largest")
        check_zones("keep_out", self.keep_out, 3)
        check_zones("lanes", self.lanes, 5)
        self.layout()  # FieldError: the obstacles do not fit

    def layout(self) -> Layout:
        """Obstacles `obstacle<k>`; usable: the floor."""
        shapes = scatter(
            prefix="obstacle",
            seed=self.seed,
            count=self.count,
            size=self.size,
            shape=self.shape,
            area=self.area,
            gap=self.gap,
            keep_out=self.keep_out,
            lanes=self.lanes,
        )
        floor = around(self.area, self.margin)
        return Layout("cluttered", floor, floor, tuple(shapes))
