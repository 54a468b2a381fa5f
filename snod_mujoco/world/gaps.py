"""Surface gaps between the robots' chassis and what they could touch, on the current state.

Humans and chassis are upright cylinders: their horizontal gap is the centre distance minus the
two radii, from MuJoCo's geom positions (exact while the robots stand upright). Walls are
measured by `mj_geomDistance`. Two users ask, once per control period, about the same state:
the stepper, whether a contact could begin within a period (`nearest`, `world.stepping`), and the
metrics and the recording, each robot's clearance to the nearest human (`human_clearance`, read
through `sim.proximity`). So the planar gaps are computed once per state and kept until the
state changes: the stepper calls `moved()` after every stretch of physics steps, and code that
moves bodies by hand must call it too.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from snod_mujoco.world.scene import Scene


class Gaps:
    """Robot-human, robot-robot and robot-wall surface gaps of `scene.data` [m]."""

    def __init__(self, scene: Scene) -> None:
        m = scene.model
        self._model = m
        self._data = scene.data
        chassis, humans = scene.chassis_geom_ids, scene.human_geom_ids
        size = m.geom_size
        self._r_sum = size[chassis, 0][:, None] + size[humans, 0][None, :]
        self._geom_flat = scene.data.geom_xpos.reshape(-1)  # a view: x, y, z of every geom
        self._chassis_at = [3 * int(g) for g in chassis]
        self._humans_at = [3 * int(g) for g in humans]
        self._chassis_list = [int(g) for g in chassis]
        self._humans_list = [int(g) for g in humans]
        self._walls_list = [int(g) for g in scene.wall_geom_ids]
        self._chassis_radius = float(size[chassis, 0].max()) if len(chassis) else 0.0
        # The largest radii give the smallest (conservative) gaps for mixed sizes.
        self._r_robot_human = float(self._r_sum.max()) if self._r_sum.size else 0.0
        self._gaps: tuple[list[list[float]], float, float] | None = None  # see _planar
        # The cached clearance: of the state of these gaps, for this exact_within.
        self._clearance_of: tuple[tuple | None, float] = (None, math.nan)
        self._clearance = np.zeros(0)

    @property
    def radius_sums(self) -> np.ndarray:
        """r_robot + r_human of every chassis-human pair (R, M) [m]."""
        return self._r_sum.copy()

    def moved(self) -> None:
        """The state changed (physics stepped, bodies moved): forget the gaps of the last one."""
        self._gaps = None

    def reset(self) -> None:
        """Forget everything kept (after the data was reset)."""
        self._gaps = None
        self._clearance_of = (None, math.nan)

    def _planar(self) -> tuple[list[list[float]], float, float]:
        """Surface gaps of upright cylinders from MuJoCo's geom positions [m]: chassis i to
        human j (R x M), the smallest chassis-chassis gap and the smallest chassis-human gap.
        Plain floats: a few pairs. Computed once per state (module docstring)."""
        if self._gaps is None:
            self._gaps = self._compute()
        return self._gaps

    def _compute(self) -> tuple[list[list[float]], float, float]:
        # One tolist of all geom positions beats two fancy-indexed copies (a few dozen floats),
        # and plain loops beat comprehensions and generators here (each costs a frame): this
        # runs every control period. Pairs in the order (0, 1), (0, 2), (1, 2)..., each minimum
        # taken by `min` over a list in that order (the same value as over a generator).
        g = self._geom_flat.tolist()
        hypot, r_rh, r_rr = math.hypot, self._r_robot_human, 2.0 * self._chassis_radius
        humans = []
        for j in self._humans_at:
            humans.append((g[j], g[j + 1]))
        pair: list[list[float]] = []
        every: list[float] = []  # all chassis-human gaps, row by row
        robots: list[float] = []  # chassis-chassis gaps
        chassis: list[tuple[float, float]] = []
        for i in self._chassis_at:
            cx, cy = g[i], g[i + 1]
            for ax, ay in chassis:
                robots.append(hypot(cx - ax, cy - ay) - r_rr)
            chassis.append((cx, cy))
            row = []
            for hx, hy in humans:
                row.append(hypot(hx - cx, hy - cy) - r_rh)
            pair.append(row)
            every += row
        return pair, min(robots) if robots else math.inf, min(every) if every else math.inf

    def nearest(self, wall_within: float) -> tuple[float, float, float]:
        """Smallest surface gaps [m] from any chassis to (a human, another chassis, a wall).

        Walls use `mj_geomDistance` up to `wall_within` [m] (reported as `wall_within` beyond
        it). inf where there is nothing of that kind.
        """
        _, robot, human = self._planar()
        wall = math.inf
        if self._walls_list:
            m, data, distance = self._model, self._data, mujoco.mj_geomDistance
            walls = []
            for gc in self._chassis_list:
                for gw in self._walls_list:
                    walls.append(distance(m, data, gc, gw, wall_within, None))
            wall = min(walls)
        return human, robot, wall

    def human_clearance(self, exact_within: float = 1.0) -> np.ndarray:
        """Min surface-to-surface distance [m] from each robot's chassis to any human, (R,).

        Pairs closer than `exact_within` [m] are measured by `mj_geomDistance` on the two
        collision geoms (negative = penetration depth). Farther pairs, whose exact value no
        metric needs, use the closed form for two upright cylinders whose heights overlap
        (exact while the robot is upright; a tilt of a few mrad changes it by well under 1 mm).
        This keeps the cost at a few µs when nobody is near. inf when there are no humans.
        The result is kept as long as the planar gaps are (until `moved()`; the metrics and the
        recording both ask each period): callers must not change it.
        """
        gaps = self._planar()
        if gaps is self._clearance_of[0] and exact_within == self._clearance_of[1]:
            return self._clearance
        data = self._data
        m, distmax = self._model, exact_within + 0.5
        out = []
        for gc, row in zip(self._chassis_list, gaps[0], strict=True):
            best = math.inf
            for gh, gap in zip(self._humans_list, row, strict=True):
                if gap < exact_within:
                    gap = mujoco.mj_geomDistance(m, data, gc, gh, distmax, None)
                if gap < best:  # min(best, gap), without the call
                    best = gap
            out.append(best)
        self._clearance = np.array(out, dtype=float)
        self._clearance_of = (gaps, exact_within)
        return self._clearance
