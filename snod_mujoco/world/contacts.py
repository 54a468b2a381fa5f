"""Collisions from MuJoCo contacts: onset events per robot.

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
force, so a human mover never pushes or launches a robot.

Nothing else lives here: the gaps to what a chassis could touch are `world.gaps`, the proximity
metrics (clearance, Hall zones) `sim.proximity`.
"""

from __future__ import annotations

import math

import numpy as np

from snod_mujoco.core.events import COLLISION_KINDS, CollisionEvent
from snod_mujoco.world.scene import Scene

# Kind of each geom, as an index into COLLISION_KINDS (-1: not an obstacle).
_NONE, _HUMAN, _ROBOT, _WALL = -1, 0, 1, 2


class ContactMonitor:
    """Counts collision onsets on `scene.data`.

    Attributes:
        events: every CollisionEvent since the last reset, in time order (the run's one record
            of them).
        counts: (R, 3) int array of onsets per robot and kind (columns as `COLLISION_KINDS`).
    """

    def __init__(self, scene: Scene) -> None:
        m = scene.model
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
        self.events: list[CollisionEvent] = []
        self.counts = np.zeros((len(self._chassis), len(COLLISION_KINDS)), dtype=int)
        self._deepest = np.full(len(self._chassis), math.inf)

    @property
    def deepest_human_onset(self) -> np.ndarray:
        """Per robot (R,), the smallest MuJoCo contact distance [m] (< 0) at any of its
        human-contact onsets since the last reset; inf if none (a new array)."""
        return self._deepest.copy()

    def reset(self) -> None:
        """Forget contact state, events and counts."""
        self._last_pairs = None
        self._active.clear()
        self.events.clear()
        self.counts[:] = 0
        self._deepest[:] = math.inf

    def update(self) -> list[CollisionEvent]:
        """Call after each mj_step; returns the collision onsets of that step (usually [])."""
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

    def walls_touched(self) -> list[bool]:
        """Per robot, whether its chassis touches a wall or obstacle after the last `update()`
        (the pairs its last scan found, kept while the contact list stays the same)."""
        out = [False] * len(self._robot_names)
        for robot, geom in self._active:
            if self._geom_kind[geom] == _WALL:
                out[robot] = True
        return out

    def untouched(self) -> None:
        """`update()` for a step after which `touching()` is False (it returns no onset), without
        reading the sensors again: forgets the contact state."""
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
                    if dist < self._deepest[robot]:
                        self._deepest[robot] = dist
        self._active = current
        self.events.extend(new)
        return new
