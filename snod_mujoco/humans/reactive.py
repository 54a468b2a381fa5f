"""Reactive pedestrians: what every model of `humans.social_force` and `humans.orca` shares.

A reactive human stands at its start for `delay` s, then walks its `waypoints` in order at its
desired `speed` and stands at the last one. With `pauses` (one per waypoint, [s]) it stands at
waypoint k for `pauses[k]` s when it reaches it (within `tolerance`, at a decision), then walks on
at its first decision at or after the pause's end: a pause is decided at decision instants only,
so it keeps coarse stepping exact and the peers' loop the MuJoCo loop's, and it rounds up to a
whole number of decision periods. A robot's touch is felt during a pause as at any time.
It is a planned mover (`humans.base.PlannedMover`):
every `decision_period` (0.2 s: about a human's reaction time, and half the cost of 0.1 s;
rounded to a whole number of physics steps, at least one) it looks at the world and picks a
velocity that it keeps until its next decision, so between decisions it is a straight line in
time, as a script is, and the world steps it coarse (`world.stepping` splits a control period
at the decision instants). What it sees (`plan(t, view)`, ground truth):

- the other humans whose centres are within `view_range`, with the velocities of their last
  moves (`humans.base.Sighting`), and the robots within that range too unless `sees_robots` is
  false (a distracted human: it never sees a robot);
- the walls' and obstacles' footprint edges (`bind`), which its model avoids, and which it never
  crosses: its move over a decision is cut where its body (the human model's cylinder) would
  touch an edge (`core.segments.disc_travel`), so it stops at a wall;
- a robot touching it (centre distance below the two radii plus `TOUCH_MARGIN`), which it feels
  whether it sees robots or not: it steps straight back from that robot at `recoil_speed` (0:
  it stops) and then stands for `recoil_time` before it walks on.

Otherwise its model's command (a subclass's `_commands`, for all the walkers of the model that
decide at one instant at once: `plan_all`, `humans.sight`) is taken, limited to `MAX_SPEED_RATIO`
times the desired speed (Helbing & Molnar's v_max = 1.3 v0). Its heading is the direction of its
velocity while it moves (`heading`, or facing the first waypoint, while it stands). Its path is
kept for the whole run (`poses(t)` for any t so far), so the world may look back at it (the
proximity log). It draws nothing: the seed changes nothing. Pure numpy (a model may use
navground, imported when the mover is made).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np

from snod_mujoco.humans.base import Pose, States, Surroundings, WorldView
from snod_mujoco.humans.reactive_type import ReactiveType
from snod_mujoco.humans.sight import Sight, WallEdges, as_complex, as_plane, within_walls

MAX_SPEED_RATIO = 1.3  # the fastest a reactive human goes, in desired speeds (Helbing's 1.3)
TOUCH_MARGIN = 0.02  # [m] a robot this close to a human's body touches it (contact onset: 0)
_MOVING = 1e-3  # [m/s] slower than this a human is standing: its heading stays


class _Path:
    """A path of straight pieces: piece k starts at time T[k] [s] at X[k] [m], moves at V[k]
    [m/s] facing H[k] [rad]. Kept as Python lists (one append per decision is what the run
    pays); arrays are made when a look back asks for them."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.rows: list[tuple[float, float, float, float, float, float]] = []
        self._arrays: np.ndarray | None = None

    def append(self, t: float, x: list[float], v: list[float], h: float) -> None:
        if self.rows and self.rows[-1][0] == t:
            self.rows.pop()  # a piece that starts now replaces the one that did
        self.rows.append((t, x[0], x[1], v[0], v[1], h))
        self._arrays = None

    def poses(self, t: np.ndarray) -> np.ndarray:
        if self._arrays is None:
            self._arrays = np.array(self.rows)
        rows = self._arrays
        k = np.maximum(np.searchsorted(rows[:, 0], t, side="right") - 1, 0)
        out = np.empty((*t.shape, 3))
        out[..., :2] = rows[k, 1:3] + rows[k, 3:5] * (t - rows[k, 0])[..., None]
        out[..., 2] = rows[k, 5]
        return out


class ReactiveWalker:
    """The run-time reactive human (module docstring); a model's subclass gives `_commands`.

    The walkers of one model decide together (`plan_all`, which `humans.base.plan_movers`
    calls once for all of them that are due): one numpy evaluation over all of them instead of
    one per human, the cost that matters with a crowd. `plan(t, view)` is the same code for
    one walker.

    Attributes:
        spec: its mover type (the table's fields).
        decision_steps: physics steps between decisions (after `bind`).
        decisions: decisions taken since the reset.
    """

    planned: ClassVar[bool] = True

    def __init__(self, spec: ReactiveType) -> None:
        self.spec = spec
        self.decision_steps = 1
        self._period = spec.decision_period
        self._walls = WallEdges(np.zeros((0, 4)))
        self._robot_radius = np.zeros(0)
        self._body = spec.radius
        self._path = _Path()
        self._row = self._params()
        self.reset(0)

    def _params(self) -> tuple[float, ...]:
        """Its constants as `plan_all` stacks them: (body radius [m], top speed [m/s], view
        range [m], sees robots (1/0), recoil speed [m/s], recoil time [s], decision period
        [s], delay [s])."""
        s = self.spec
        top = MAX_SPEED_RATIO * s.speed
        return (self._body, top, s.view_range, float(s.sees_robots), s.recoil_speed,
                s.recoil_time, self._period, s.delay)  # fmt: skip

    @property
    def max_speed(self) -> float:
        """The fastest it ever moves [m/s]."""
        return max(MAX_SPEED_RATIO * self.spec.speed, self.spec.recoil_speed)

    def bind(self, surroundings: Surroundings) -> None:
        """Take the walls, the robots' radii, its body's radius and the physics step."""
        dt = float(surroundings.timestep)
        self.decision_steps = max(1, round(self.spec.decision_period / dt))
        self._period = self.decision_steps * dt
        self._walls = WallEdges(np.asarray(surroundings.walls, dtype=float).reshape(-1, 4))
        self._robot_radius = np.asarray(surroundings.robot_radius, dtype=float)
        self._body = float(surroundings.body_radius)
        self._row = self._params()
        self._bound(surroundings)

    def _bound(self, surroundings: Surroundings) -> None:
        """A model's hook: the static scene is known (navground's obstacles, say)."""

    def reset(self, seed: int) -> None:
        """Back to the start, standing; the seed changes nothing (it draws nothing)."""
        x, y, h = self.spec.start_pose()
        self._h = h
        self._goal = 0  # the waypoint it walks to
        self._paused_until = -math.inf  # [s]: standing at a waypoint's pause until then
        # Its current piece and the end of a recoil's stand, as `plan_all` stacks them:
        # (x [m], y [m], vx [m/s], vy [m/s], start time [s], stands until [s]).
        self._state = (x, y, 0.0, 0.0, 0.0, -math.inf)
        self._path.clear()
        self._path.append(0.0, [x, y], [0.0, 0.0], h)
        self.decisions = 0
        self._reset_model()

    def _reset_model(self) -> None:
        """A model's hook: back to its t = 0 state."""

    def poses(self, t: np.ndarray | float) -> np.ndarray:
        """Poses (..., 3) at times t [s] from 0 to the end of the current decision."""
        t = np.asarray(t, dtype=float)
        x, y, vx, vy, t0, _ = self._state
        if t.size == 1:
            if (tt := t.item()) >= t0:  # on the current piece: the stepper's case
                dt = tt - t0
                return np.array([x + vx * dt, y + vy * dt, self._h]).reshape(*t.shape, 3)
        elif t.size and t.min() >= t0:
            out = np.empty((*t.shape, 3))
            dt = t - t0
            out[..., 0], out[..., 1], out[..., 2] = x + vx * dt, y + vy * dt, self._h
            return out
        return self._path.poses(np.maximum(t, 0.0))

    @classmethod
    def poses_all(cls, walkers: Sequence[ReactiveWalker], t: np.ndarray) -> np.ndarray:
        """Poses (..., M, 3) of walkers (M) at times t [s] (each one's `poses(t)`): at once
        where every t is on every walker's current piece (the stepper's case)."""
        if not (t.size and t.min() >= max(w._state[4] for w in walkers)):
            return np.stack([w.poses(t) for w in walkers], axis=-2)
        table = np.array([(*w._state[:5], w._h) for w in walkers])  # (M, 6)
        dt = t[..., None] - table[:, 4]  # (..., M)
        out = np.empty((*dt.shape, 3))
        out[..., :2] = table[:, 0:2] + table[:, 2:4] * dt[..., None]
        out[..., 2] = table[:, 5]
        return out

    def step(self, t: float, view: WorldView) -> Pose:
        """The protocol's per-step call: plans when t is a decision instant, then its pose."""
        k = round(t / (self._period / self.decision_steps))
        if k % self.decision_steps == 0:
            self.plan(t, view)
        x, y, h = self.poses(t)
        return float(x), float(y), float(h)

    def plan(self, t: float, view: WorldView) -> None:
        """Decide its velocity for [t, t + decision period) from what it sees (module
        docstring) and append that piece to its path (`plan_all` for this walker alone)."""
        type(self).plan_all([self], [-1], t, view.robots, view.movers)

    @classmethod
    def plan_all(
        cls,
        walkers: Sequence[ReactiveWalker],
        index: Sequence[int],
        t: float,
        robots: States,
        humans: States,
    ) -> None:
        """Let walkers of this model, bound to one scene, decide together at t [s] (`plan`
        for each, module docstring), each seeing the robots and the humans (`humans`; walker
        i is `humans`' row index[i], which it does not see; -1: not among them)."""
        m = len(walkers)
        table = np.array([w._state + w._row for w in walkers])  # (M, 14)
        body, top, view_range, sees, recoil_speed, recoil_time, period, delay = table[:, 6:].T
        # Where its piece took it (complex x + iy, as all the geometry below).
        x = as_complex(table[:, 0:2] + table[:, 2:4] * (t - table[:, 4:5]))
        v = np.zeros(m, dtype=complex)
        free = (t >= table[:, 5]) & (t >= delay)  # not standing: after a touch, or at the start
        touched = None
        n_r = len(robots.position)
        robot_radius = walkers[0]._robot_radius
        robot_x = as_complex(robots.position)
        if n_r:  # touched: step back from the nearest robot
            dr = robot_x[None, :] - x[:, None]  # (M, R)
            dist = np.abs(dr)
            gap = dist - robot_radius - body[:, None]
            touch = gap.min(axis=1) < TOUCH_MARGIN
            if touch.any():  # (rare: the nearest robot is looked up only then)
                near = gap.argmin(axis=1)
                rows = np.arange(m)
                touched = touch
                away = -dr[rows, near] / np.maximum(dist[rows, near], 1e-9)
                v[touched] = (away * recoil_speed)[touched]
                free &= ~touched
        walls = walkers[0]._walls
        if len(walls.edges):
            wall_gap, wall_away = walls.away(x)
        else:
            wall_gap, wall_away = np.zeros((m, 0)), np.zeros((m, 0), dtype=complex)
        xy = as_plane(x)
        xs, go, targets = xy.tolist(), [], []
        for i in np.flatnonzero(free).tolist():
            target = walkers[i]._target(xs[i], t)
            if target is not None:
                go.append(i)
                targets.append(target)
        if go:
            w = np.array(go)
            # Everyone walks (the usual case): slices, not the gathers of an index array.
            sel = slice(None) if len(go) == m else w
            n_h = len(humans.position)
            pos = np.concatenate([humans.position, robots.position])
            seen = np.abs(as_complex(pos)[None, :] - x[sel, None]) <= view_range[sel, None]
            me = np.asarray(index)[sel]
            mine = me >= 0
            seen[np.flatnonzero(mine), me[mine]] = False
            if n_r:
                seen[:, n_h:] &= sees[sel, None] > 0
            vel = np.concatenate([humans.velocity, robots.velocity])
            wall = wall_gap[sel], as_plane(wall_away[sel])
            sight = Sight(pos, vel, seen, n_h, robot_radius, *wall)
            groups = cls._groups(walkers)
            if groups is not None:  # a group sees its members as they all stand now
                sight = sight._replace(groups=groups, crowd=xy, crowd_index=w)
            going = list(walkers) if len(go) == m else [walkers[i] for i in go]
            u = as_complex(cls._commands(going, xy[sel], table[sel, 2:4], np.array(targets),
                                         sight, period[sel]))  # fmt: skip
            speed = np.abs(u)
            fast = speed > top[sel]
            if fast.any():
                u[fast] *= top[sel][fast] / speed[fast]
            v[sel] = u
        if len(walls.edges):
            within_walls(x, v, body, period, walls.edges, wall_gap)
        moving = np.abs(v) > _MOVING
        if touched is not None:
            moving &= ~touched  # stepping back it keeps facing the way it faced
            until = np.where(touched, t + recoil_time, table[:, 5]).tolist()
        else:
            until = table[:, 5].tolist()
        heading = np.angle(v).tolist()
        vs, moves = as_plane(v).tolist(), moving.tolist()
        for i, walker in enumerate(walkers):
            if moves[i]:
                walker._h = heading[i]  # else it keeps facing the way it faced
            walker._state = (*xs[i], *vs[i], t, until[i])
            walker._path.append(t, xs[i], vs[i], walker._h)
            walker.decisions += 1

    def _target(self, x: list[float], t: float) -> tuple[float, float] | None:
        """The waypoint it walks to at t [s] (the next once within `tolerance`), None past the
        last or while it stands a waypoint's pause (which starts at the decision that finds the
        waypoint reached)."""
        if t < self._paused_until:
            return None
        wps, pauses = self.spec.waypoints, self.spec.pauses
        while self._goal < len(wps) and math.dist(x, wps[self._goal]) < self.spec.tolerance:
            self._goal += 1
            if pauses and pauses[self._goal - 1] > 0:
                self._paused_until = t + pauses[self._goal - 1]
                return None
        return wps[self._goal] if self._goal < len(wps) else None

    @classmethod
    def _groups(cls, walkers: Sequence[ReactiveWalker]) -> Any:
        """A model's hook: the constants of the groups among walkers deciding together
        (`Sight.groups`), or None (no groups: the default)."""
        return None

    @classmethod
    def _commands(
        cls,
        walkers: list[ReactiveWalker],
        x: np.ndarray,
        v: np.ndarray,
        target: np.ndarray,
        sight: Sight,
        period: np.ndarray,
    ) -> np.ndarray:
        """The model's velocities (W, 2) [m/s], uncapped, of W walkers at x (W, 2) [m] moving
        at v (W, 2) [m/s] toward target (W, 2) [m], seeing `sight`; period: (W,) their decision
        periods [s]."""
        raise NotImplementedError
