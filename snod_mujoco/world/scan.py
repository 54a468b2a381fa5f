"""A planar range sensor (a 2-D lidar) by MuJoCo's own ray casting: `mj_multiRay`.

A robot model declares its scanner in its robot.toml (`[scan]`, the fields of `ScanParams`) and
the site it scans from in the MJCF (`models/diffdrive`: site `lidar`, 0.11 m above the floor,
inside its own chassis and above its wheels, at the height of the other robots' chassis). Each
scan casts `beams` rays in the floor's plane from the site, evenly over `fov` centred on the
robot's heading (beam k at bearing -fov/2 + (k + 1/2) fov/beams, counter-clockwise positive),
with one `mj_multiRay` call per robot: every geom in the scanned groups occludes, the walls, the
obstacles, the other robots and the humans alike; the scanning robot's own body is excluded. A
beam that hits nothing within `range` returns inf; then Gaussian range noise of standard
deviation `noise` [m], clipped to [`min_range`, `range`], and dropout (a beam lost with
probability `dropout`: inf) from the scanner's own seeded generator, so a scan is a function of
the state and the seed.

Scans come at `rate` [Hz]: `due(t)` says when the next one is; between two scans a perception
keeps the last one (a 10 Hz scanner under a 10 Hz controller scans every period).

Cost (`benchmarks/bench_scan.py`): `mj_multiRay` tests each ray against every geom's bounding
volume: 360 beams in the corridor (17 geoms) take about 130 us, a third of a microsecond a ray;
the noise and dropout are two numpy draws per scan. The 10 Hz scan alone makes a one-robot
control period about 1.27x as long, three robots' 1.32x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snod_mujoco.core.errors import FieldError
from snod_mujoco.core.fields import check_ranges, param
from snod_mujoco.core.readings import Scan

if TYPE_CHECKING:
    from snod_mujoco.world.scene import Scene

# Geom groups a scan sees: 0 (the worlds: walls, obstacles) and 3 (collision geoms: the humans'
# and the robots' bodies as they collide); the visual geoms (2) lie inside those.
SCANNED_GROUPS = np.array([1, 0, 0, 1, 0, 0], dtype=np.uint8)
SCAN_STREAM = 2**20 + 22  # the scans' spawn key: no mover's index (movers use 0, 1, ...)


@dataclass(frozen=True)
class ScanParams:
    """A planar range sensor (`[scan]` in a robot.toml)."""

    site: str = "lidar"
    beams: int = param(360, ge=1, le=4096, doc="rays per scan, evenly over the field of view")
    fov: float = param(
        360.0, gt=0, le=360, unit="deg", doc="field of view, centred on the robot's heading"
    )
    range: float = param(8.0, gt=0, le=100, unit="m", doc="farthest return; beyond it: inf")
    min_range: float = param(0.05, ge=0, unit="m", doc="nearest return the noise may give")
    rate: float = param(10.0, gt=0, le=100, unit="Hz", doc="scans per second")
    noise: float = param(0.01, ge=0, le=1, unit="m", doc="standard deviation of range noise")
    dropout: float = param(0.0, ge=0, lt=1, doc="probability that a beam returns nothing")

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.min_range >= self.range:
            raise FieldError("min_range", f"{self.min_range!r} must be below range {self.range!r}")

    @property
    def bearings(self) -> np.ndarray:
        """Each beam's bearing in the robot frame (beams,) [rad], counter-clockwise positive."""
        fov = math.radians(self.fov)
        return -fov / 2 + (np.arange(self.beams) + 0.5) * fov / self.beams


class Scanner:
    """The range scans of a scene's robots: one `ScanParams` and site per robot.

    Args:
        scene: the built scene.
        params: each robot's scanner (R,), None for a robot without one.
        sites: each scanning robot's site id (R,), ignored where params is None.
        seed: seeds the noise and dropout draws (`reset(seed)` starts them again).
    """

    def __init__(
        self,
        scene: Scene,
        params: list[ScanParams | None],
        sites: list[int],
        seed: int = 0,
    ) -> None:
        import mujoco  # here, not at the top: robot.toml's ScanParams load without MuJoCo

        self._multi_ray = mujoco.mj_multiRay
        self._model, self._data = scene.model, scene.data
        self.params = params
        self.sites = self._sites = sites
        self._bodies = [int(b) for b in scene.robot_body_ids]
        # Which human each geom is (-1: none), and a last entry for a beam that hit nothing
        # (geomid -1 indexes it): who a beam hit is one lookup (`visible`).
        self._who = np.full(scene.model.ngeom + 1, -1, dtype=np.intp)
        self._who[np.asarray(scene.human_geom_ids, dtype=np.intp)] = np.arange(scene.n_humans)
        self._n_humans = scene.n_humans
        self._bearings = [p.bearings if p is not None else None for p in params]
        # Each beam's unit direction in the robot frame (beams, 3), z = 0: a horizontal scan.
        self._dirs = [
            None if b is None else np.stack([np.cos(b), np.sin(b), np.zeros_like(b)], axis=1)
            for b in self._bearings
        ]
        n = max((p.beams for p in params if p is not None), default=0)
        self._geomid = np.zeros(n, dtype=np.int32)
        self._dist = np.zeros(n)
        self._vec = np.zeros(3 * n)
        self.reset(seed)

    @classmethod
    def of_scene(cls, scene: Scene, seed: int = 0) -> Scanner:
        """The scanners the scene's robot models declare (robot.toml `[scan]`; KeyError naming
        a site the MJCF does not have)."""
        params = [r.scan for r in scene.robots]
        sites = []
        for name, p in zip(scene.robot_names, params, strict=True):
            sites.append(scene.model.site(f"{name}/{p.site}").id if p is not None else -1)
        return cls(scene, params, sites, seed)

    def reset(self, seed: int = 0) -> None:
        """Forget the last scans; the next one is due at once; the draws start again (a
        generator of their own: `SeedSequence(seed, spawn_key=(SCAN_STREAM,))`, apart from the
        movers' and the controller's draws of the same seed)."""
        state = np.random.SeedSequence(seed, spawn_key=(SCAN_STREAM,))
        self._rng = np.random.default_rng(state)
        self._next = 0.0
        # The last scans' ground truth, for an audit (never for a perception): when they were
        # cast [s], and the geom each beam returned from (-1: none).
        self.cast_time: float | None = None
        self.hits: list[np.ndarray | None] = [None] * len(self.params)

    def visible_at(self, t: float) -> np.ndarray | None:
        """`visible()` if the last scans were cast at time t [s], else None (no scan then)."""
        if self.cast_time is None or abs(self.cast_time - t) >= 1e-9:
            return None
        return self.visible()

    def visible(self) -> np.ndarray:
        """(R, M) bool: which humans each robot's last scan returned from (the ground truth of
        what it could see, for an audit or a recording; never for a perception); all False
        before the first scan and for a robot without a scanner."""
        out = np.zeros((len(self.params), self._n_humans), dtype=bool)
        for i, hits in enumerate(self.hits):
            if hits is not None:
                who = self._who[hits]
                out[i, who[who >= 0]] = True
        return out

    def due(self, t: float) -> bool:
        """Whether a scan is due at time t [s] (the scanners share one clock)."""
        return t + 1e-9 >= self._next

    def scan(self, t: float) -> list[Scan | None]:
        """Every robot's scan now (`core.readings.Scan`: its pose, ranges [m] per beam, inf: no
        return; None: no scanner), and the next one due 1 / rate later."""
        out: list[Scan | None] = []
        rate = max((p.rate for p in self.params if p is not None), default=1.0)
        self._next = t + 1.0 / rate
        self.cast_time = t
        for i, p in enumerate(self.params):
            out.append(None if p is None else self._cast(i, p, t))
        return out

    def _cast(self, i: int, p: ScanParams, t: float) -> Scan:
        m, d, n = self._model, self._data, p.beams
        site = self._sites[i]
        origin = d.site_xpos[site].copy()
        x_axis = d.site_xmat[site].reshape(3, 3)[:, 0]
        heading = math.atan2(x_axis[1], x_axis[0])
        c, s = math.cos(heading), math.sin(heading)
        # The beams' world directions: their robot-frame unit vectors turned by the heading,
        # one small matrix product into the buffer mj_multiRay reads.
        vec = self._vec[: 3 * n].reshape(n, 3)
        np.dot(self._dirs[i], np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]), out=vec)
        geomid, dist = self._geomid[:n], self._dist[:n]
        self._multi_ray(
            m,
            d,
            origin,
            self._vec[: 3 * n],
            SCANNED_GROUPS,
            1,  # static (world) geoms too
            self._bodies[i],  # not its own chassis
            geomid,
            dist,
            None,
            n,
            p.range,
        )
        # A beam that hits nothing has geomid -1; the cutoff prunes geoms by their bounding
        # volumes only, so a hit beyond the range can come back too.
        hit = (geomid >= 0) & (dist <= p.range)
        self.hits[i] = np.where(hit, geomid, -1)
        ranges = np.full(n, np.inf)
        if p.noise > 0:  # one draw per beam, hit or not: the stream does not depend on hits
            noisy = dist + p.noise * self._rng.standard_normal(n)
            ranges[hit] = np.clip(noisy[hit], p.min_range, p.range)
        else:
            ranges[hit] = dist[hit]
        if p.dropout > 0:
            ranges[self._rng.random(n) < p.dropout] = np.inf
        return Scan(t, (float(origin[0]), float(origin[1]), heading), ranges, self._bearings[i])
