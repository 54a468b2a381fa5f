"""Collisions from MuJoCo contacts: onset events per robot, and robot-human surface clearance.

Only robot chassis geoms can touch walls, other chassis and humans (collision bits in the MJCF
files, see `world.scene`); each robot carries a MuJoCo `contact` sensor counting contacts on its
chassis, so on a step where nothing touches a chassis `ContactMonitor.update` reads R numbers and
returns.
When something touches, the contact list is scanned and every (robot, other geom) pair that was
not in contact at the previous step is an *onset*: one `CollisionEvent`. A pair that stays in
contact over many steps is one event; separating and touching again is a new one.

A robot-robot contact gives one event for each of the two robots (each with its own `robot` and
`other`), so per-robot counts are simply the events of that robot.

Timing: `mj_step` detects contacts at the state at the start of the step, so an event's `time`
is `data.time - timestep`, the time of the geometry that touched. Human geoms use margin=-1,
gap=1: a robot-human contact exists as soon as the surfaces touch (distance < 0) and carries no
force, so a scripted human never pushes or launches a robot.

Per-step proximity: the stepper hands the geom positions of every step it takes one by one
(fine or near, `world.stepping`) to `step_log`, one bytes copy per step; `proximity()` reduces
them (numpy, a few thousand steps at a time) to each robot's smallest chassis-human gap, the steps
spent within the intimate and personal zones, and the deepest contact at a human-contact onset.
Coarse stepping happens only while no human can come within `PERSONAL_ZONE` of a chassis, so
below that distance every step is seen.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import mujoco
import numpy as np

from snod_mujoco.core.events import COLLISION_KINDS, CollisionEvent
from snod_mujoco.world.scene import Scene

# Kind of each geom, as an index into COLLISION_KINDS (-1: not an obstacle).
_NONE, _HUMAN, _ROBOT, _WALL = -1, 0, 1, 2
# Hall's proxemic zones, as surface-to-surface distances [m]: intimate below 0.45 m, personal
# below 1.2 m. The stepper logs every step where a human could come within PERSONAL_ZONE.
INTIMATE_ZONE = 0.45
PERSONAL_ZONE = 1.2
_LOG_STEPS = 2048  # logged steps reduced at a time (about 2 MB for 3 robots and 2 humans)


class Proximity(NamedTuple):
    """Robot-human proximity over every logged physics step, per robot (R,).

    Attributes:
        min_gap: smallest horizontal gap of the upright cylinders, centre distance - r_robot -
            r_human [m] (negative: the horizontal overlap); inf if no step was logged.
        min_contact: smallest MuJoCo contact distance at a human-contact onset [m] (< 0); inf
            if none.
        intimate_steps, personal_steps: steps whose gap to the nearest human was below
            `INTIMATE_ZONE`, `PERSONAL_ZONE`.
        steps: steps logged (the same for every robot).
    """

    min_gap: np.ndarray
    min_contact: np.ndarray
    intimate_steps: np.ndarray
    personal_steps: np.ndarray
    steps: int


class ContactMonitor:
    """Counts collision onsets and measures robot-human clearance on `scene.data`.

    Attributes:
        events: every CollisionEvent since the last reset, in time order (the run's one record
            of them).
        counts: (R, 3) int array of onsets per robot and kind (columns as `COLLISION_KINDS`).
    """

    def __init__(self, scene: Scene) -> None:
        m = scene.model
        self._model = m
        self._data = scene.data
        self._sd = scene.data.sensordata
        self._dt = scene.timestep
        self._robot_names = list(scene.robot_names)
        # Scalar reads of R contact-count sensors beat a numpy gather for a few robots.
        self._touch_adr = tuple(int(a) for a in scene.robot_touch_adr)
        self._chassis = scene.chassis_geom_ids
        self._humans = scene.human_geom_ids
        # Per-geom lookup tables: which robot owns it, what kind of obstacle it is, its owner.
        self._geom_robot = np.full(m.ngeom, -1, dtype=np.intp)
        self._geom_robot[self._chassis] = np.arange(len(self._chassis))
        self._geom_kind = np.full(m.ngeom, _NONE, dtype=np.intp)
        self._geom_kind[self._humans] = _HUMAN
        self._geom_kind[self._chassis] = _ROBOT
        self._geom_kind[scene.wall_geom_ids] = _WALL
        self._geom_name = [m.geom(g).name for g in range(m.ngeom)]
        self._owner = {int(g): n for g, n in zip(self._chassis, scene.robot_names, strict=True)}
        self._owner.update(
            {int(g): n for g, n in zip(self._humans, scene.human_names, strict=True)}
        )
        self._active: set[tuple[int, int]] = set()
        self._last_pairs: bytes | None = None  # contact geom pairs of the last scanned step
        self._gaps: tuple[list[list[float]], float, float] | None = None  # see _planar_gaps
        size = m.geom_size
        self._r_sum = size[self._chassis, 0][:, None] + size[self._humans, 0][None, :]
        self._walls = scene.wall_geom_ids
        self._geom_flat = scene.data.geom_xpos.reshape(-1)  # a view: x, y, z of every geom
        self._chassis_at = [3 * int(g) for g in self._chassis]
        self._chassis_list = [int(g) for g in self._chassis]
        self._humans_list = [int(g) for g in self._humans]
        self._walls_list = [int(g) for g in self._walls]
        self._humans_at = [3 * int(g) for g in self._humans]
        self._chassis_radius = float(size[self._chassis, 0].max()) if len(self._chassis) else 0.0
        # The largest radii give the smallest (conservative) gaps for mixed sizes.
        self._r_robot_human = float(self._r_sum.max()) if self._r_sum.size else 0.0
        self.events: list[CollisionEvent] = []
        self.counts = np.zeros((len(self._chassis), len(COLLISION_KINDS)), dtype=int)
        # Per-step proximity (module docstring): the stepper appends `geom_snapshot()` to
        # `step_log` after every step it takes one by one while `logs_steps`.
        self.logs_steps = bool(len(self._chassis) and len(self._humans))
        self.geom_snapshot = scene.data.geom_xpos.tobytes
        self.step_log: list[bytes] = []
        # Stretches of the log whose human poses were not written step by step (the stepper's
        # `near` mode): (first log index, first physics step, steps). Their human centres come
        # from `script_positions(steps)` -> (S, M, 2), which the stepper provides.
        self._scripted: list[tuple[int, int, int]] = []
        self.script_positions: Callable[[np.ndarray], np.ndarray] | None = None
        self._ngeom = m.ngeom
        n = len(self._chassis)
        self._min_gap = np.full(n, math.inf)
        self._min_contact = np.full(n, math.inf)
        self._zone_steps = np.zeros((2, n), dtype=int)
        self._steps = 0
        # The cached clearance: of the state of these gaps, for this exact_within.
        self._clearance_of: tuple[tuple | None, float] = (None, math.nan)
        self._clearance = np.zeros(0)

    @property
    def radius_sums(self) -> np.ndarray:
        """r_robot + r_human of every chassis-human pair (R, M) [m]."""
        return self._r_sum.copy()

    def reset(self) -> None:
        """Forget contact state, events, counts and the per-step proximity."""
        self._gaps = None
        self._last_pairs = None
        self._active.clear()
        self.events.clear()
        self.counts[:] = 0
        self.step_log.clear()
        self._scripted.clear()
        self._min_gap[:] = math.inf
        self._min_contact[:] = math.inf
        self._zone_steps[:] = 0
        self._steps = 0
        self._clearance_of = (None, math.nan)

    def log_scripted(self, k0: int, n: int) -> int:
        """Mark the next n logged steps (physics steps k0 .. k0 + n - 1) as having their human
        poses from the scripts; returns the log length before them (for `drop_log`)."""
        start = len(self.step_log)
        self._scripted.append((start, k0, n))
        return start

    def drop_log(self, start: int) -> None:
        """Forget the steps logged from index `start` on (a stretch that is redone)."""
        del self.step_log[start:]
        self._scripted = [s for s in self._scripted if s[0] < start]

    def compact(self) -> None:
        """Reduce the step log if it has grown long (the stepper calls it after a logged period)."""
        if len(self.step_log) >= _LOG_STEPS:
            self._reduce_log()

    def _reduce_log(self) -> None:
        log = self.step_log
        if not log:
            return
        xyz = np.frombuffer(b"".join(log), dtype=float).reshape(len(log), self._ngeom, 3)
        self._steps += len(log)
        log.clear()
        humans = xyz[:, self._humans, :2]  # (S, M, 2), a copy
        if self._scripted and self.script_positions is not None:
            first, k0, n = (np.array(c) for c in zip(*self._scripted, strict=True))
            # Every stretch's own step offsets 0 .. n - 1, in one go.
            offset = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
            humans[np.repeat(first, n) + offset] = self.script_positions(np.repeat(k0, n) + offset)
        self._scripted.clear()
        d = xyz[:, self._chassis, None, :2] - humans[:, None]  # (S, R, M, 2)
        gap = (np.hypot(d[..., 0], d[..., 1]) - self._r_sum).min(axis=2)  # (S, R)
        np.minimum(self._min_gap, gap.min(axis=0), out=self._min_gap)
        self._zone_steps[0] += np.count_nonzero(gap < INTIMATE_ZONE, axis=0)
        self._zone_steps[1] += np.count_nonzero(gap < PERSONAL_ZONE, axis=0)

    def proximity(self) -> Proximity:
        """Per-step robot-human proximity since the last reset (see `Proximity`)."""
        self._reduce_log()
        return Proximity(
            self._min_gap.copy(),
            self._min_contact.copy(),
            self._zone_steps[0].copy(),
            self._zone_steps[1].copy(),
            self._steps,
        )

    def update(self) -> list[CollisionEvent]:
        """Call after each mj_step; returns the collision onsets of that step (usually [])."""
        self._gaps = None  # a new state
        sd = self._sd
        for a in self._touch_adr:
            if sd[a]:
                # The same contact list as at the previous step means the same touching pairs:
                # no onset. One bytes comparison, where a scan costs ~10x more (a robot
                # pushing a wall or another robot touches it for many steps in a row).
                data = self._data
                pairs = data.contact.geom[: data.ncon].tobytes()
                if pairs == self._last_pairs:
                    return []
                self._last_pairs = pairs
                return self._scan()
        self.untouched()
        return []

    def touching(self) -> bool:
        """Is any chassis in contact with anything right now (by the contact-count sensors)?"""
        sd, hit = self._sd, False
        for a in self._touch_adr:  # a loop: half the time of any(generator) per period
            if sd[a]:
                hit = True
                break
        return hit

    def untouched(self) -> None:
        """`update()` for a step after which `touching()` is False (it returns no onset), without
        reading the sensors again: forgets the contact state and the last state's gaps."""
        self._gaps = None
        self._last_pairs = None
        if self._active:
            self._active.clear()

    def _scan(self) -> list[CollisionEvent]:
        data = self._data
        geom = data.contact.geom[: data.ncon]  # (ncon, 2)
        owner1 = self._geom_robot[geom[:, 0]]
        owner2 = self._geom_robot[geom[:, 1]]
        rows = np.flatnonzero((owner1 >= 0) | (owner2 >= 0))
        current: set[tuple[int, int]] = set()
        new: list[CollisionEvent] = []
        for c in rows:
            g1, g2 = int(geom[c, 0]), int(geom[c, 1])
            for own, oth, robot in ((g1, g2, owner1[c]), (g2, g1, owner2[c])):
                if robot < 0:
                    continue
                key = (int(robot), oth)
                if key in current:
                    continue
                current.add(key)
                kind = int(self._geom_kind[oth])
                if key in self._active or kind == _NONE:
                    continue
                event = CollisionEvent(
                    time=float(data.time) - self._dt,
                    robot=self._robot_names[robot],
                    kind=COLLISION_KINDS[kind],  # type: ignore[arg-type]
                    other=self._owner.get(oth, self._geom_name[oth]),
                    geom1=self._geom_name[own],
                    geom2=self._geom_name[oth],
                    position=data.contact.pos[c].copy(),
                )
                new.append(event)
                self.counts[robot, kind] += 1
                if kind == _HUMAN:  # MuJoCo's (negative) distance at the onset
                    dist = float(data.contact.dist[c])
                    if dist < self._min_contact[robot]:
                        self._min_contact[robot] = dist
        self._active = current
        self.events.extend(new)
        return new

    def _planar_gaps(self) -> tuple[list[list[float]], float, float]:
        """Surface gaps of upright cylinders from MuJoCo's geom positions [m]: chassis i to
        human j (R x M), the smallest chassis-chassis gap and the smallest chassis-human gap.
        Plain floats: a few pairs.

        Computed once per state: the metrics' clearance after a control period and the next
        period's coarse-stepping test ask about the same state. `update()` (after every
        physics step), `untouched()` and `reset()` forget it (and with it the cached
        `human_clearance`); code that moves bodies by hand calls one of them.
        """
        if self._gaps is None:
            self._gaps = self._compute_gaps()
        return self._gaps

    def _compute_gaps(self) -> tuple[list[list[float]], float, float]:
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

    def nearest_gaps(self, wall_within: float) -> tuple[float, float, float]:
        """Smallest surface gaps [m] from any chassis to (a human, another chassis, a wall).

        Humans and chassis are upright cylinders: horizontal centre distance minus radii, from
        MuJoCo's geom positions (exact while the robots stand upright). Walls use
        `mj_geomDistance` up to `wall_within` [m] (reported as `wall_within` beyond it). inf
        where there is nothing of that kind.
        """
        _, robot, human = self._planar_gaps()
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
        metric needs, use MuJoCo's geom positions and the closed form for two upright
        cylinders whose heights overlap: horizontal centre distance - r_robot - r_human (exact
        while the robot is upright; a tilt of a few mrad changes it by well under 1 mm). This
        keeps the cost at a few µs when nobody is near. inf when there are no humans.
        The result is kept as long as the planar gaps are (`_planar_gaps`: until the next
        physics step; the metrics and the recording both ask each period): callers must not
        change it.
        """
        gaps = self._planar_gaps()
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
