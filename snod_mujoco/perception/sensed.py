"""The `sensed` perception: what each robot's range scanner shows it, tracked over time.

Each robot perceives only what its own planar scan (`world.scan`, its robot.toml's `[scan]`)
returns, through MuJoCo's ray casting: within the scanner's range and field of view, and never
through a wall, an obstacle, another robot or another person. Every scan goes through:

1. `perception.scan_features`: its returns cut into straight edges (walls, obstacles' faces) and
   round blobs (person detections, centred by a circle fit);
2. detections within a teammate's footprint (+ `robot_margin`) are that teammate and dropped:
   the robots tell each other where they are (the network of the paper's eq. (5) assumes they
   communicate), so the robot pair fields are the teammates' own sensed positions, as under the
   oracle;
3. `perception.tracking`: one `Tracker` per robot, its constant-velocity Kalman tracks updated
   with the scan's detections at the scan's time. A scan reaches its tracker `latency` [s] after
   it was cast (at the first control instant after that: scans are cast at control instants);
   the confirmed tracks are then predicted to the observation's time.

What the controllers see (`core.contracts.Observations`): for robot i, one "human" per
confirmed track of its tracker, in track id order (`human_id`: the track ids), at the track's
predicted position, with the track's velocity; a track's heading is its velocity's direction
once it moves faster than `min_speed`, kept while it is slower (NaN before). A track's radius
is the features' `person_radius` (a scan cannot tell one person from another). The obstacles are
the edges of robot i's latest processed scan within `wall_range`: walls are seen as they are
scanned, and a wall never scanned (out of range, behind something) is not seen. A track born
`still_time` [s] ago or more and slower than `min_speed` now is an obstacle too, its footprint
a person's (an octagon round its disc): a scan cannot tell a round pillar from a person
standing, and either is something to keep off, not only a mover to pass; once it walks it is
a mover only.

The ground truth (`SensorReadings.human_position`) is never read.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field

from snod_mujoco.core.contracts import Observations, Pair
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.readings import Known, Scan, SensorReadings
from snod_mujoco.core.segments import Segment, circle_edges, point_distance
from snod_mujoco.perception import register
from snod_mujoco.perception.base import check_reads
from snod_mujoco.perception.scan_features import FeatureParams, scan_features
from snod_mujoco.perception.tracking import Track, Tracker, TrackerParams

_NAN = math.nan
STILL_SIDES = 8  # edges of a standing track's footprint
_new_tuple = tuple.__new__  # builds a NamedTuple from all its fields, skipping the checks


@dataclass(frozen=True)
class ScanSettings:
    """The robots' scanners as this perception sets them (`[perception.scan]`): a field left
    out keeps each robot model's own (its robot.toml `[scan]`, `world.scan.ScanParams`, whose
    ranges apply to the result: a min_range at or above the range is refused there)."""

    beams: int | None = param(None, ge=1, le=4096, doc="rays per scan (default: the model's)")
    fov: float | None = param(
        None, gt=0, le=360, unit="deg", doc="field of view, centred on the heading"
    )
    range: float | None = param(None, gt=0, le=100, unit="m", doc="farthest return")
    rate: float | None = param(None, gt=0, le=100, unit="Hz", doc="scans per second")
    noise: float | None = param(
        None, ge=0, le=1, unit="m", doc="standard deviation of the range noise"
    )
    dropout: float | None = param(None, ge=0, lt=1, doc="probability that a beam returns nothing")

    def __post_init__(self) -> None:
        check_ranges(self)

    def changes(self) -> dict[str, float | int]:
        """The fields set, by name (what to replace in each robot's `ScanParams`)."""
        return {k: v for k, v in vars(self).items() if v is not None}


@dataclass(frozen=True)
class SensedParams:
    """The sensed perception: the scan's features (`[perception.features]`), the tracker
    (`[perception.tracking]`), and how the two reach the controllers."""

    features: FeatureParams = field(
        default_factory=FeatureParams,
        metadata={"doc": ("", "how a scan is cut into edges and people: `[perception.features]`")},
    )
    tracking: TrackerParams = field(
        default_factory=TrackerParams,
        metadata={"doc": ("", "the tracker: `[perception.tracking]`")},
    )
    scan: ScanSettings = field(
        default_factory=ScanSettings,
        metadata={"doc": ("", "the robots' scanners, over their models': `[perception.scan]`")},
    )
    latency: float = param(
        0.0, ge=0, le=2, unit="s", doc="a scan reaches the tracker this long after it was cast"
    )
    min_speed: float = param(
        0.1, ge=0, le=10, unit="m/s", doc="a track slower than this keeps its last heading"
    )
    robot_margin: float = param(
        0.15, ge=0, le=2, unit="m", doc="a detection this far outside a teammate is the teammate"
    )
    wall_range: float = param(
        5.0, gt=0, le=100, unit="m", doc="a scanned edge farther than this is not an obstacle"
    )
    still_time: float = param(
        1.0,
        gt=0,
        le=100,
        unit="s",
        doc="a track this old and standing still is an obstacle too (a pillar, a person waiting)",
    )

    def __post_init__(self) -> None:
        check_ranges(self)


@register
class SensedPerception:
    """Each robot's own scan, cut into edges and detections and tracked (module docstring).

    Args:
        params: the perception's parameters.
        known: the goals and radii of the scene (its walls are not read: they are scanned).
        reads: the observation fields to compute (None: all of them).
    """

    name = "sensed"
    summary = (
        "Each robot's own range scan (within range and field of view, occluded by walls, "
        "obstacles, robots and people): edges as obstacles, person detections tracked by "
        "constant-velocity Kalman filters"
    )
    rank = 1
    Params = SensedParams
    scans = True  # the episode gives it the robots' scans (`SensorReadings.scans`)

    def __init__(
        self, params: SensedParams, known: Known, reads: Iterable[str] | None = None
    ) -> None:
        self.params = params
        self.reads = check_reads(reads, f"perception {self.name!r}")
        self._goals = known.goal
        self._radius = list(known.robot_radius)
        self._n = len(known.robot_radius)
        self.trackers = [Tracker(params.tracking) for _ in range(self._n)]
        self.reset()

    def reset(self) -> None:
        """No tracks, no scans waiting, no edges (at the start of every run)."""
        for tr in self.trackers:
            tr.reset()
        n = self._n
        # Scans cast but not yet processed (latency), with the teammates' positions then.
        self._queue: list[deque[tuple[Scan, list[Pair]]]] = [deque() for _ in range(n)]
        self.edges: list[list[Segment]] = [[] for _ in range(n)]  # latest processed scan's
        self.detections: list[list[Pair]] = [[] for _ in range(n)]  # latest processed scan's
        self.scans_processed: list[Scan | None] = [None] * n  # the latest processed scans
        self._heading: list[dict[int, float]] = [{} for _ in range(n)]  # track id -> heading

    def _process(self, i: int, scan: Scan, robots: list[Pair]) -> None:
        """Robot i's scan: its edges, its detections minus teammates, its tracker updated."""
        p = self.params
        f = scan_features(scan.ranges, scan.bearings, scan.pose, p.features)
        people = []
        for x, y in f.people:
            teammate = any(
                math.hypot(x - rx, y - ry) <= r + p.robot_margin
                for k, ((rx, ry), r) in enumerate(zip(robots, self._radius, strict=True))
                if k != i
            )
            if not teammate:
                people.append((x, y))
        self.detections[i] = people
        self.scans_processed[i] = scan
        self.trackers[i].update(scan.time, people)
        sx, sy = scan.pose[0], scan.pose[1]
        far = p.wall_range
        self.edges[i] = [e for e in f.edges if point_distance(sx, sy, e) <= far]

    def tracks(self, i: int) -> list[Track]:
        """Robot i's confirmed tracks (their state at their last update or prediction)."""
        return self.trackers[i].confirmed()

    def perceive(self, readings: SensorReadings) -> Observations:
        """Observations of all robots at `readings.time` (the fields outside `reads`: None)."""
        t, robots, axes, speed, yaw_rate = readings[:5]
        scans = readings.scans or [None] * self._n
        latency = self.params.latency
        for i, scan in enumerate(scans):
            queue = self._queue[i]
            if scan is not None:
                queue.append((scan, list(robots)))
            while queue and queue[0][0].time + latency <= t + 1e-9:
                self._process(i, *queue.popleft())
        want = self.reads.__contains__
        atan2, hypot, min_speed = math.atan2, math.hypot, self.params.min_speed
        r_person = self.params.features.person_radius
        heading = [atan2(ey, ex) for ex, ey in axes]
        pos, ids, vel, h_heading, h_known, still = [], [], [], [], [], []
        rel_h, rho, surface, eta, eta_h = [], [], [], [], []
        for i, ((xi, yi), (ex, ey)) in enumerate(zip(robots, axes, strict=True)):
            norm = hypot(ex, ey)  # the axis may tilt slightly off the floor
            cx, cy = ex / norm, ey / norm
            last = self._heading[i]
            row: tuple[list, ...] = ([], [], [], [], [], [], [], [], [], [])
            standing: list[Segment] = []
            for tr in self.tracks(i):
                (x, y), (vx, vy) = tr.position, tr.velocity
                # Standing now, and tracked long enough to tell.
                settled = t - tr.born >= self.params.still_time
                if settled and hypot(vx, vy) <= min_speed:
                    standing += circle_edges(x, y, r_person, STILL_SIDES)
                ahead = t - tr.at  # predicted to now: the state is at its last update
                x, y = x + vx * ahead, y + vy * ahead
                if hypot(vx, vy) > min_speed:
                    last[tr.id] = atan2(vy, vx)
                th = last.get(tr.id, _NAN)
                dx, dy = x - xi, y - yi
                fx, fy = dx * cx + dy * cy, dy * cx - dx * cy  # into the robot frame
                d = hypot(dx, dy)
                # eta_h = heading - atan2(p_robot - p_human), wrapped (NaN while unknown).
                e_h = math.remainder(th - atan2(-dy, -dx), math.tau)
                for cell, value in zip(
                    row,
                    (
                        [x, y],
                        tr.id,
                        (vx, vy),
                        th,
                        th == th,  # known: not NaN
                        (fx, fy),
                        d,
                        d - self._radius[i] - r_person,
                        atan2(fy, fx),
                        e_h,
                    ),
                    strict=True,
                ):
                    cell.append(value)
            for out, cells in zip(
                (pos, ids, vel, h_heading, h_known, rel_h, rho, surface, eta, eta_h),
                row,
                strict=True,
            ):
                out.append(cells)
            still.append(standing)
        rel_r, dist_r, bearing_r = _robot_pairs(robots, axes)
        return _new_tuple(
            Observations,
            (
                t,  # time
                list(map(list, robots)),  # position
                heading,  # heading
                speed,  # speed
                yaw_rate,  # yaw_rate
                self._goals,  # goal
                pos,  # human_position
                ids,  # human_id
                rel_h if want("human_rel") else None,
                rho if want("rho") else None,
                surface if want("rho_surface") else None,
                eta if want("eta") else None,
                eta_h if want("eta_h") else None,
                h_heading if want("human_heading") else None,
                h_known if want("human_heading_known") else None,
                vel if want("human_velocity") else None,
                rel_r if want("robot_rel") else None,
                dist_r if want("robot_dist") else None,
                bearing_r if want("robot_bearing") else None,
                self._radius,  # radius
                [e + w for e, w in zip(self.edges, still, strict=True)]
                if want("obstacles")
                else None,
            ),
        )


def _robot_pairs(
    robots: list[Pair], axes: list[Pair]
) -> tuple[list[list[Pair]], list[list[float]], list[list[float]]]:
    """Each robot's teammates in its frame [m], their distances [m] and bearings [rad] (NaN on
    the diagonal), from the positions the teammates tell (their own sensors')."""
    rel, dist, bearing = [], [], []
    for i, ((xi, yi), (ex, ey)) in enumerate(zip(robots, axes, strict=True)):
        norm = math.hypot(ex, ey)
        cx, cy = ex / norm, ey / norm
        r_rel, r_dist, r_bearing = [], [], []
        for k, (x, y) in enumerate(robots):
            if k == i:
                r_rel.append((_NAN, _NAN))
                r_dist.append(_NAN)
                r_bearing.append(_NAN)
                continue
            dx, dy = x - xi, y - yi
            fx, fy = dx * cx + dy * cy, dy * cx - dx * cy
            r_rel.append((fx, fy))
            r_dist.append(math.hypot(dx, dy))
            r_bearing.append(math.atan2(fy, fx))
        rel.append(r_rel)
        dist.append(r_dist)
        bearing.append(r_bearing)
    return rel, dist, bearing
