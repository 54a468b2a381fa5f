"""The `oracle` perception (the default): every human seen exactly, at any range, through walls,
and the exact walls and obstacles within `wall_range`.

An oracle, not a sensor model: the readings' human positions are MuJoCo's exact framepos of
every human, and this perception passes all of them on, however far and whatever stands in
between. (A perception with a limited range and a tracker is the next issue's, behind the same
protocol, `perception.base`.) From the readings it computes, for every robot i:

- `rho`, `rho_surface`, `eta`, `human_rel`: centre and surface distance, bearing and position
  of each human in the robot frame; `robot_rel`, `robot_dist`, `robot_bearing` of each other
  robot (NaN on the diagonal).
- `obstacles`: the footprint edges of the static geometry (`Known.walls`, exact) that face
  robot i and come within `wall_range` of it.
- The humans' velocity and heading by finite differences of successive sensed positions (over
  the interval between two `perceive` calls): while a human moves slower than `min_speed` the
  last heading estimate is kept; before any estimate exists the heading is unknown:
  `human_heading` and `eta_h` are NaN and `human_heading_known` is False.

Conventions (docs/design.md): angles counter-clockwise positive, bearings and headings in
[-pi, pi] (atan2). `eta` = 0 straight ahead, + to the left. `eta_h = wrap(human_heading -
atan2(p_robot - p_human))`: 0 when the human walks straight at the robot, > 0 when it veers to
its own left.

Only the fields in `reads` are computed (`perception.base`: the others are None); those it
computes are the same bits whichever others it skips. Plain Python floats in nested lists: the
geometry of a few agents is a few dozen multiplications, cheaper than numpy's per-call overhead
at the control rate.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from snod_mujoco.core.contracts import Observations, Pair
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.readings import Known, SensorReadings
from snod_mujoco.core.segments import Segment, point_distance
from snod_mujoco.perception import register
from snod_mujoco.perception.base import check_reads

_NAN = math.nan
_new_tuple = tuple.__new__  # builds a NamedTuple from all its fields, skipping the checks


@dataclass(frozen=True)
class OracleParams:
    """The oracle's parameters: when a human counts as walking (its heading estimate), and how
    far the exact map of walls and obstacles is seen."""

    min_speed: float = param(
        0.05,
        ge=0,
        le=10,
        unit="m/s",
        doc="below this finite-difference speed a human's heading estimate is kept, not updated",
    )
    wall_range: float = param(
        5.0,
        gt=0,
        le=1000,
        unit="m",
        doc="a wall or obstacle edge is seen when some point of it is this close to the robot",
    )

    def __post_init__(self) -> None:
        check_ranges(self)


@register
class OraclePerception:
    """Every human's exact sensed position, and geometry and estimates from it (module
    docstring).

    Args:
        params: the oracle's parameters.
        known: the goals and radii of the scene.
        reads: the observation fields to compute (None: all of them).
    """

    name = "oracle"
    summary = (
        "An oracle: every human's exact position, at any range and through walls; headings and "
        "velocities by finite differences"
    )
    rank = 0
    Params = OracleParams

    def __init__(
        self, params: OracleParams, known: Known, reads: Iterable[str] | None = None
    ) -> None:
        self.params = params
        self.reads = check_reads(reads, f"perception {self.name!r}")
        want = self.reads.__contains__
        self._n_h = len(known.human_radius)
        self._ids = list(range(self._n_h))  # who each human is: its index
        self._goals = known.goal
        self._radius = known.robot_radius
        # Sum of radii of robot i and human j [m].
        self._r_sum = [[a + b for b in known.human_radius] for a in known.robot_radius]
        self._min_speed = float(params.min_speed)
        rel, rho, surface, eta = want("human_rel"), want("rho"), want("rho_surface"), want("eta")
        eta_h, r_rel, r_bearing = want("eta_h"), want("robot_rel"), want("robot_bearing")
        # What to compute, as one tuple (`perceive` unpacks it once; read in its order there).
        self._plan = (
            rel or rho or surface or eta or eta_h,  # any human pair field
            rel or eta,  # humans in the robot frame
            rho or surface,  # human distances
            rel,
            rho,
            surface,
            eta,
            eta_h,
            r_rel or want("robot_dist") or r_bearing,  # any robot pair field
            r_rel or r_bearing,  # robots in the robot frame
            want("robot_dist"),
            r_rel,
            r_bearing,
        )
        self._heading, self._known = want("human_heading"), want("human_heading_known")
        self._velocity = want("human_velocity")
        self._walls = list(known.walls)
        self._wall_range = float(params.wall_range)
        self._obstacles = want("obstacles")
        # The tracker runs if anything it estimates is read.
        self._track = eta_h or self._heading or self._known or self._velocity
        self.reset()

    def reset(self) -> None:
        """Forget the human position history (at the start of every run)."""
        n_h = self._n_h
        self._prev_t: float | None = None
        self._prev_h: list[Pair] = []
        # Each human's last velocity while moving (None while unknown): its direction is what
        # eta_h needs, so it is not normalised.
        self._h_dir: list[Pair | None] = [None] * n_h
        self._h_heading = [_NAN] * n_h
        self._h_known = [False] * n_h
        self._h_vel: list[Pair] = [(0.0, 0.0)] * n_h

    def _update_humans(self, t: float, humans: list[Pair]) -> None:
        """Velocity and heading estimates of every human from its previous sensed position."""
        if self._prev_t is not None and t > self._prev_t:
            dt = t - self._prev_t
            vel = []
            hypot, atan2, min_speed = math.hypot, math.atan2, self._min_speed
            for j, ((x, y), (px, py)) in enumerate(zip(humans, self._prev_h, strict=True)):
                vx, vy = (x - px) / dt, (y - py) / dt
                vel.append((vx, vy))
                if hypot(vx, vy) > min_speed:
                    self._h_dir[j] = (vx, vy)
                    self._h_heading[j] = atan2(vy, vx)
                    self._h_known[j] = True
            self._h_vel = vel
        self._prev_t, self._prev_h = t, humans

    def _seen_walls(self, robots: list[Pair]) -> list[list[Segment]]:
        """The wall edges each robot faces within `wall_range`, in their order.

        An edge is faced when the robot is on its outer side (`Known.walls` runs
        counter-clockwise around each footprint: the outside is to the right). The edges on the
        far side of an obstacle are hidden behind it: nothing the robot does meets them before
        a faced edge, so they are left out (a corridor's robot sees the walls' two inner faces
        of their eight edges).
        """
        walls, far = self._walls, self._wall_range
        if not walls:
            return [[] for _ in robots]
        out = []
        for x, y in robots:
            row = []
            for s in walls:
                x1, y1, x2, y2 = s
                # (p - p1) x (p2 - p1) > 0: p on the right of the edge, outside its footprint.
                faced = (x - x1) * (y2 - y1) - (y - y1) * (x2 - x1) > 0.0
                if faced and point_distance(x, y, s) <= far:
                    row.append(s)
            out.append(row)
        return out

    def perceive(self, readings: SensorReadings) -> Observations:
        """Observations of all robots at `readings.time` (the fields outside `reads`: None)."""
        # Plain loops, C-level map/zip and flags read once rather than comprehensions (each
        # costs a frame): this runs every control period.
        t, robots, axes, speed, yaw_rate, humans = readings[:6]
        if self._track:
            self._update_humans(t, humans)
        atan2, hypot = math.atan2, math.hypot
        h_dir = self._h_dir
        (
            pairs_h,
            frame_h,
            dist_h,
            want_rel,
            want_rho,
            want_surface,
            want_eta,
            want_eta_h,
            pairs_r,
            frame_r,
            want_r_dist,
            want_r_rel,
            want_r_bearing,
        ) = self._plan

        heading: list[float] = []
        rel_h, rho, surface, eta, eta_h = [], [], [], [], []
        rel_r, dist_r, bearing_r = [], [], []
        for i, ((xi, yi), (ex, ey), r_sum) in enumerate(
            zip(robots, axes, self._r_sum, strict=True)
        ):
            heading.append(atan2(ey, ex))
            norm = hypot(ex, ey)  # the axis may tilt slightly off the floor
            cx, cy = ex / norm, ey / norm
            if pairs_h:
                row_rel, row_rho, row_surface, row_eta, row_eta_h = [], [], [], [], []
                for (x, y), r, v in zip(humans, r_sum, h_dir, strict=True):
                    dx, dy = x - xi, y - yi
                    if frame_h:
                        fx, fy = dx * cx + dy * cy, dy * cx - dx * cy  # into the robot frame
                        if want_rel:
                            row_rel.append((fx, fy))
                        if want_eta:
                            row_eta.append(atan2(fy, fx))
                    if dist_h:
                        d = hypot(dx, dy)
                        if want_rho:
                            row_rho.append(d)
                        if want_surface:
                            row_surface.append(d - r)
                    if want_eta_h:
                        if v is None:
                            row_eta_h.append(_NAN)
                        else:  # the angle of d minus the human's heading is pi - eta_h
                            qx, qy = dx * v[0] + dy * v[1], dy * v[0] - dx * v[1]
                            row_eta_h.append(atan2(qy, -qx))
                rel_h.append(row_rel)
                rho.append(row_rho)
                surface.append(row_surface)
                eta.append(row_eta)
                eta_h.append(row_eta_h)
            if pairs_r:
                row_rel_r, row_dist, row_bearing = [], [], []
                for k, (x, y) in enumerate(robots):
                    if k == i:
                        row_rel_r.append((_NAN, _NAN))
                        row_dist.append(_NAN)
                        row_bearing.append(_NAN)
                        continue
                    dx, dy = x - xi, y - yi
                    if want_r_dist:
                        row_dist.append(hypot(dx, dy))
                    if frame_r:
                        fx, fy = dx * cx + dy * cy, dy * cx - dx * cy
                        row_rel_r.append((fx, fy))
                        row_bearing.append(atan2(fy, fx))
                rel_r.append(row_rel_r)
                dist_r.append(row_dist)
                bearing_r.append(row_bearing)
        # Every robot perceives every human, in one order: the per-human rows are one list,
        # shared by all robots (read-only, as every observation is).
        n = len(robots)
        humans_seen = list(map(list, humans))
        # Every field, in order, straight into the tuple: a third of the cost of the
        # NamedTuple's generated __new__.
        return _new_tuple(
            Observations,
            (
                t,  # time
                list(map(list, robots)),  # position
                heading,  # heading
                speed,  # speed
                yaw_rate,  # yaw_rate
                self._goals,  # goal
                [humans_seen] * n,  # human_position
                [self._ids] * n,  # human_id
                rel_h if want_rel else None,  # human_rel
                rho if want_rho else None,  # rho
                surface if want_surface else None,  # rho_surface
                eta if want_eta else None,  # eta
                eta_h if want_eta_h else None,  # eta_h
                [self._h_heading.copy()] * n if self._heading else None,  # human_heading
                [self._h_known.copy()] * n if self._known else None,  # human_heading_known
                [self._h_vel.copy()] * n if self._velocity else None,  # human_velocity
                rel_r if want_r_rel else None,  # robot_rel
                dist_r if want_r_dist else None,  # robot_dist
                bearing_r if want_r_bearing else None,  # robot_bearing
                self._radius,  # radius
                self._seen_walls(robots) if self._obstacles else None,  # obstacles
            ),
        )
