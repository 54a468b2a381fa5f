"""Scripted human movers: waypoint walkers and constant-velocity walkers -> mocap poses.

Two scripts, both frozen dataclasses whose fields map keyword for keyword onto scenario TOML:

- `WaypointWalker`: stands at `start` until `delay`, then walks the polyline `start ->
  waypoints[0] -> waypoints[1] ...`, segment k at `speeds[k]`, and stands at the last waypoint.
  The *position* follows the polyline exactly (corners are sharp: "walk toward the robot, then
  turn sharply at a corner"); the body's *orientation* turns toward each new segment at most at
  `turn_rate`.
- `ConstantVelocityWalker`: stands at `start` facing `heading` until `delay`, then walks at
  `speed`. At each timed turn `(time, new_heading)` the heading turns toward `new_heading` (the
  shorter way) at `turn_rate`, and the walker moves along the heading, so a turn is a circular
  arc of radius `speed / turn_rate` (0.4 m at 1.2 m/s and 3 rad/s): sharp but not a kink.

Both are pure closed-form functions of time (`pose_at(t)`, vectorised `poses(t)`), evaluated from
piecewise tables built once. `HumanDriver` precomputes the mocap poses of all humans for a chunk
of physics steps and copies one row per step into `data.mocap_pos` / `data.mocap_quat`, so the
per-step cost is two small array copies. Times are simulated time since the start of the run [s].
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from snod_mujoco.params import check_ranges, param

if TYPE_CHECKING:
    import mujoco

    from snod_mujoco.scene import Scene

DEFAULT_TURN_RATE = 3.0  # [rad/s]: a brisk human turn, 90 degrees in about half a second


def _wrap(a: np.ndarray | float) -> np.ndarray | float:
    """Wrap an angle to [-pi, pi) [rad]."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}: must be finite, got {value}")
    return value


def _point(name: str, p: tuple[float, float] | list[float]) -> tuple[float, float]:
    if len(p) != 2:
        raise ValueError(f"{name}: must be (x, y), got {p!r}")
    return (_finite(name, p[0]), _finite(name, p[1]))


def _heading_table(
    psi0: float, t_cmd: list[float], psi_cmd: list[float], rate: float, extra: list[float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Piecewise-linear heading profile under a turn-rate limit.

    The heading starts at `psi0`; at each command time it turns toward the commanded heading
    (the shorter way) at `rate` until reached or until the next command. `extra` are additional
    breakpoints (e.g. the start of walking) that split pieces without changing the heading.

    Returns:
        (T, P, W): piece start times [s], unwrapped heading at each start [rad], rate [rad/s];
        heading(t) = P[k] + W[k] (t - T[k]) for T[k] <= t < T[k+1].
    """
    T, P, W = [0.0], [psi0], [0.0]
    for k, (tc, target) in enumerate(zip(t_cmd, psi_cmd, strict=True)):
        t_next = t_cmd[k + 1] if k + 1 < len(t_cmd) else math.inf
        psi = P[-1] + W[-1] * (tc - T[-1])
        delta = float(_wrap(target - psi))
        if T[-1] == tc:  # a piece that starts now is replaced, not followed
            T.pop(), P.pop(), W.pop()
        if delta == 0.0:
            T.append(tc), P.append(psi), W.append(0.0)
            continue
        T.append(tc), P.append(psi), W.append(math.copysign(rate, delta))
        t_done = tc + abs(delta) / rate
        if t_done < t_next:
            T.append(t_done), P.append(psi + delta), W.append(0.0)
    for te in extra:
        k = int(np.searchsorted(T, te, side="right")) - 1
        if T[k] != te:
            T.insert(k + 1, te)
            P.insert(k + 1, P[k] + W[k] * (te - T[k]))
            W.insert(k + 1, W[k])
    return np.array(T), np.array(P), np.array(W)


def _eval_heading(table: tuple[np.ndarray, np.ndarray, np.ndarray], t: np.ndarray) -> np.ndarray:
    T, P, W = table
    k = np.maximum(np.searchsorted(T, t, side="right") - 1, 0)
    return P[k] + W[k] * (t - T[k])


class _Script:
    """Shared evaluation: subclasses fill `_pos_fn` via `_poses`."""

    def poses(self, t: np.ndarray | float) -> np.ndarray:
        """Poses at times t [s]: array (..., 3) of (x [m], y [m], heading [rad] in [-pi, pi))."""
        t = np.maximum(np.asarray(t, dtype=float), 0.0)  # before t=0 the human is at t=0
        out = self._poses(t)  # type: ignore[attr-defined]
        out[..., 2] = _wrap(out[..., 2])
        return out

    def pose_at(self, t: float) -> tuple[float, float, float]:
        """Pose at time t [s]: (x [m], y [m], heading [rad] in [-pi, pi))."""
        x, y, h = self.poses(np.array([t]))[0]
        return float(x), float(y), float(h)


@dataclass(frozen=True)
class WaypointWalker(_Script):
    """Walk a polyline: start -> waypoints[0] -> ... at one speed per segment.

    Attributes:
        start: (x, y) start position [m].
        waypoints: sequence of (x, y) [m]; empty: stand still at start.
        speeds: walking speed of each segment [m/s], one per waypoint, each > 0.
        delay: time standing at start before walking [s], >= 0.
        heading: orientation while standing before the first segment [rad]; None: face the
            first segment (or +x when there is none).
        turn_rate: maximum rate of change of the body's orientation [rad/s], > 0.
    """

    start: tuple[float, float]
    waypoints: tuple[tuple[float, float], ...] = ()
    speeds: tuple[float, ...] = param((), gt=0)
    delay: float = param(0.0, ge=0)
    heading: float | None = None
    turn_rate: float = param(DEFAULT_TURN_RATE, gt=0)
    _seg: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)
    _head: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        start = _point("start", self.start)
        wps = tuple(_point("waypoints", p) for p in self.waypoints)
        speeds = tuple(_finite("speeds", s) for s in self.speeds)
        if len(speeds) != len(wps):
            raise ValueError(f"speeds: {len(speeds)} entries for {len(wps)} waypoints")
        delay = _finite("delay", self.delay)
        rate = _finite("turn_rate", self.turn_rate)
        heading = None if self.heading is None else _finite("heading", self.heading)
        for name, value in (
            ("start", start),
            ("waypoints", wps),
            ("speeds", speeds),
            ("delay", delay),
            ("heading", heading),
            ("turn_rate", rate),
        ):
            object.__setattr__(self, name, value)
        check_ranges(self)

        pts = np.array((start, *wps), dtype=float)  # (K+1, 2)
        d = np.diff(pts, axis=0)
        length = np.hypot(d[:, 0], d[:, 1])
        t_seg = delay + np.concatenate(([0.0], np.cumsum(length / np.array(speeds, dtype=float))))
        unit = np.zeros_like(d)
        moving = length > 0
        unit[moving] = d[moving] / length[moving, None]
        vel = unit * np.array(speeds, dtype=float).reshape(-1, 1)  # (K, 2) [m/s]
        object.__setattr__(self, "_seg", (t_seg, pts, vel))
        # Orientation: commanded to each non-degenerate segment's direction at its start time.
        t_cmd = [float(t_seg[k]) for k in range(len(wps)) if length[k] > 0]
        psi_cmd = [math.atan2(d[k, 1], d[k, 0]) for k in range(len(wps)) if length[k] > 0]
        psi0 = heading if heading is not None else (psi_cmd[0] if psi_cmd else 0.0)
        object.__setattr__(self, "_head", _heading_table(psi0, t_cmd, psi_cmd, rate, []))

    @property
    def max_speed(self) -> float:
        """The fastest this walker ever moves [m/s]."""
        return max(self.speeds, default=0.0)

    def _poses(self, t: np.ndarray) -> np.ndarray:
        t_seg, pts, vel = self._seg
        out = np.empty((*t.shape, 3))
        n_seg = len(vel)
        if n_seg == 0:
            out[..., 0], out[..., 1] = pts[0]
        else:
            k = np.clip(np.searchsorted(t_seg, t, side="right") - 1, 0, n_seg - 1)
            tau = np.clip(t - t_seg[k], 0.0, t_seg[k + 1] - t_seg[k])
            out[..., :2] = pts[k] + vel[k] * tau[..., None]
        out[..., 2] = _eval_heading(self._head, t)
        return out


@dataclass(frozen=True)
class ConstantVelocityWalker(_Script):
    """Walk at constant speed along a heading that changes at timed sharp turns.

    Attributes:
        start: (x, y) start position [m].
        heading: initial heading, counter-clockwise from +x [rad].
        speed: walking speed [m/s], >= 0.
        delay: time standing at start before walking [s], >= 0.
        turns: sequence of (time [s] since the start of the run, new_heading [rad]), times
            increasing; at each the walker turns toward new_heading at `turn_rate`.
        turn_rate: maximum turn rate [rad/s], > 0 (turn radius speed / turn_rate).
    """

    start: tuple[float, float]
    heading: float = 0.0
    speed: float = param(1.0, ge=0)
    delay: float = param(0.0, ge=0)
    turns: tuple[tuple[float, float], ...] = ()
    turn_rate: float = param(DEFAULT_TURN_RATE, gt=0)
    _table: tuple[np.ndarray, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        start = _point("start", self.start)
        heading = _finite("heading", self.heading)
        speed = _finite("speed", self.speed)
        delay = _finite("delay", self.delay)
        rate = _finite("turn_rate", self.turn_rate)
        turns = tuple(_point("turns", tr) for tr in self.turns)
        times = [tr[0] for tr in turns]
        if any(t < 0 for t in times) or any(b <= a for a, b in itertools.pairwise(times)):
            raise ValueError(f"turns: times must be >= 0 and increasing, got {times}")
        for name, value in (
            ("start", start),
            ("heading", heading),
            ("speed", speed),
            ("delay", delay),
            ("turns", turns),
            ("turn_rate", rate),
        ):
            object.__setattr__(self, name, value)
        check_ranges(self)

        T, P, W = _heading_table(heading, times, [tr[1] for tr in turns], rate, [delay])
        V = np.where(delay <= T, speed, 0.0)  # standing until the delay
        # Integrate the position piece by piece in closed form (straight lines and arcs).
        X = np.empty((len(T), 2))
        X[0] = start
        for k in range(len(T) - 1):
            X[k + 1] = X[k] + self._displacement(V[k], P[k], W[k], T[k + 1] - T[k])
        object.__setattr__(self, "_table", (T, P, W, V, X))

    @staticmethod
    def _displacement(v: np.ndarray, p: np.ndarray, w: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Displacement [m] after tau [s] at speed v [m/s] from heading p [rad] turning at w."""
        v, p, w, tau = np.broadcast_arrays(*map(np.asarray, (v, p, w, tau)))
        straight = w == 0
        w_safe = np.where(straight, 1.0, w)
        dx = np.where(straight, v * tau * np.cos(p), v / w_safe * (np.sin(p + w * tau) - np.sin(p)))
        dy = np.where(straight, v * tau * np.sin(p), v / w_safe * (np.cos(p) - np.cos(p + w * tau)))
        return np.stack((dx, dy), axis=-1)

    @property
    def max_speed(self) -> float:
        """The fastest this walker ever moves [m/s]."""
        return float(self.speed)

    def _poses(self, t: np.ndarray) -> np.ndarray:
        T, P, W, V, X = self._table
        k = np.maximum(np.searchsorted(T, t, side="right") - 1, 0)
        tau = t - T[k]
        out = np.empty((*t.shape, 3))
        out[..., :2] = X[k] + self._displacement(V[k], P[k], W[k], tau)
        out[..., 2] = P[k] + W[k] * tau
        return out


HumanScript = WaypointWalker | ConstantVelocityWalker


def _mocap_table(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mocap positions (..., 3) on the floor and quaternions (..., 4) (wxyz, about +z) from
    planar poses (..., 3) of (x [m], y [m], heading [rad])."""
    pos = np.zeros((*poses.shape[:-1], 3))
    pos[..., :2] = poses[..., :2]
    half = 0.5 * poses[..., 2]
    quat = np.zeros((*poses.shape[:-1], 4))
    quat[..., 0] = np.cos(half)
    quat[..., 3] = np.sin(half)
    return pos, quat


class HumanDriver:
    """Writes every human's scripted pose into the mocap arrays before each physics step.

    Poses are precomputed for `chunk_steps` physics steps at a time (the step grid t = k dt), so
    `apply` costs an index computation and two array copies.
    """

    def __init__(
        self,
        scene: Scene,
        scripts: list[HumanScript] | tuple[HumanScript, ...] | None = None,
        chunk_steps: int = 2500,
    ) -> None:
        self.scripts = list(scene.human_scripts if scripts is None else scripts)
        if len(self.scripts) != scene.n_humans:
            raise ValueError(
                f"{len(self.scripts)} scripts for {scene.n_humans} humans in the scene"
            )
        self._dt = scene.timestep
        self._inv_dt = 1.0 / scene.timestep
        self._ids = scene.human_mocap_ids
        n = len(self._ids)
        # The usual case (humans are the only mocap bodies, in order) copies whole arrays.
        self._slice = slice(0, n) if np.array_equal(self._ids, np.arange(n)) else self._ids
        self._chunk = int(chunk_steps)
        self._k0 = 0
        self._pos = np.zeros((0, n, 3))
        self._quat = np.zeros((0, n, 4))
        self._same_quat: list[bool] = []
        # The strided table of `row_at`.
        self._sk0, self._stride = 0, 0
        self._spos = np.zeros((0, n, 3))
        self._squat = np.zeros((0, n, 4))
        self._data: mujoco.MjData | None = None

    def poses(self, t: np.ndarray | float) -> np.ndarray:
        """Poses of all humans at times t: array (..., M, 3) of (x [m], y [m], heading [rad])."""
        t = np.asarray(t, dtype=float)
        if not self.scripts:
            return np.zeros((*t.shape, 0, 3))
        return np.stack([s.poses(t) for s in self.scripts], axis=-2)

    def _fill(self, k0: int, n: int) -> None:
        """Precompute the poses of steps k0 .. k0 + max(n, chunk) - 1."""
        size = max(self._chunk, n)
        t = (k0 + np.arange(size)) * self._dt
        self._pos, self._quat = _mocap_table(self.poses(t))
        self._k0 = k0
        # Where the heading did not change since the previous step (walking straight) the
        # quaternion needs no copy: `rows` hands None there, so the stepping loop skips it.
        self._same_quat = [False, *np.all(self._quat[1:] == self._quat[:-1], axis=(1, 2)).tolist()]

    def rows(self, k: int, n: int) -> tuple[list, list, slice | np.ndarray]:
        """Mocap poses of physics steps k .. k+n-1 (t = step * timestep) for a stepping loop.

        Returns:
            (pos, quat, index): lists of n rows, (M, 3) and (M, 4); write pos[i] into
            `mocap_pos[index]` and, unless quat[i] is None (heading unchanged since the
            previous step), quat[i] into `mocap_quat[index]` before step k + i. quat[0] is
            never None, so a loop may start at any step.
        """
        i = k - self._k0
        if i < 0 or i + n > len(self._pos):
            self._fill(max(k, 0), n)
            i = k - self._k0
        # Row lists are built per call, not per chunk: coarse stepping asks for one row per
        # control period, and most rows of a chunk are never used.
        pos = list(self._pos[i : i + n])
        quat = [
            None if same and r > 0 else q
            for r, (same, q) in enumerate(
                zip(self._same_quat[i : i + n], self._quat[i : i + n], strict=True)
            )
        ]
        return pos, quat, self._slice

    def row_at(self, k: int, stride: int) -> tuple[np.ndarray, np.ndarray, slice | np.ndarray]:
        """Mocap pose of physics step k alone: (pos (M, 3), quat (M, 4), index).

        For coarse stepping, which needs one pose every `stride` steps: poses are precomputed
        for steps k, k + stride, k + 2 stride, ... (the same times, hence the same values, as
        `rows`), instead of for every step.
        """
        i, rem = divmod(k - self._sk0, stride) if stride == self._stride else (-1, 0)
        if rem or not 0 <= i < len(self._spos):
            count = max(self._chunk // stride, 16)
            times = (k + stride * np.arange(count)) * self._dt
            self._spos, self._squat = _mocap_table(self.poses(times))
            self._sk0, self._stride, i = k, stride, 0
        return self._spos[i], self._squat[i], self._slice

    def apply(self, data: mujoco.MjData, t: float) -> None:
        """Set each human's mocap pose to its scripted pose at time t [s] (nearest step)."""
        if data is not self._data:  # cache the array views of this data
            self._data = data
            self._mpos = data.mocap_pos
            self._mquat = data.mocap_quat
        k = int(t * self._inv_dt + 0.5) - self._k0
        if not 0 <= k < len(self._pos):
            self._fill(max(k + self._k0, 0), 1)
            k = int(t * self._inv_dt + 0.5) - self._k0
        self._mpos[self._slice] = self._pos[k]
        self._mquat[self._slice] = self._quat[k]
