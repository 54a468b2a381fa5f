"""Tracks of moving things from noisy point detections: constant-velocity Kalman filters
(filterpy), gated global nearest-neighbour assignment (`scipy.optimize.linear_sum_assignment`),
birth, confirmation, coasting and death. No MuJoCo: detections in, tracks out.

Each track is a `filterpy.kalman.KalmanFilter` on the state (x, y, vx, vy) [m, m/s] with the
constant-velocity model: F the motion over the time since its last update, Q the discrete white
noise acceleration model (`filterpy.common.Q_discrete_white_noise`, variance
`accel_noise`^2 per axis), H the position, R = `position_noise`^2 I. At every `update(t,
detections)`:

1. every track is predicted to t;
2. the cost of track i for detection k is the squared Mahalanobis distance of the detection
   under the track's innovation covariance S = H P H' + R; pairs beyond the gate (chi-square,
   two degrees of freedom, `gate_probability`) cost too much to pair;
   `linear_sum_assignment` picks the cheapest pairing and gated pairs are dropped;
3. paired tracks are updated; a track is confirmed after `confirm_hits` updates; a detection
   without a track starts a tentative one at rest, with a velocity variance of
   (`max_speed` / 2)^2 (a person walks at up to `max_speed`);
4. a track not updated for more than `coast_time` is dropped (a tentative one at its first
   miss): short occlusions are coasted through on the prediction.

Track ids count up from 0 and are never reused within a run; `reset()` starts again. What a
perception reports are the confirmed tracks (`confirmed()`).

filterpy is the optional extra `tracking` (it is in `test` too): this module imports it when a
`Tracker` is built, so the perception package loads without it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from snod_mujoco.core.errors import InputError, install_hint
from snod_mujoco.core.fields import check_ranges, param

_FAR = 1e9  # the cost of a gated pair: never chosen over any pair inside the gate


@dataclass(frozen=True)
class TrackerParams:
    """The tracker's noise model, gate and track life."""

    position_noise: float = param(
        0.05, gt=0, le=5, unit="m", doc="standard deviation of a detection's position"
    )
    accel_noise: float = param(
        1.0, gt=0, le=50, unit="m/s^2", doc="standard deviation of the unmodelled acceleration"
    )
    max_speed: float = param(
        2.0, gt=0, le=10, unit="m/s", doc="a new track's velocity is unknown up to about this"
    )
    gate_probability: float = param(
        0.99, gt=0, lt=1, doc="share of true detections inside a track's gate (chi-square, 2 dof)"
    )
    confirm_hits: int = param(3, ge=1, le=100, doc="updates before a track is reported")
    coast_time: float = param(
        1.0, ge=0, le=30, unit="s", doc="longest time a confirmed track is kept without an update"
    )

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass
class Track:
    """One tracked thing: its filter and its life so far."""

    id: int
    filter: Any  # filterpy.kalman.KalmanFilter, state (x, y, vx, vy)
    born: float  # [s] its first detection
    seen: float  # [s] its last update
    at: float  # [s] the time its state refers to (its last prediction)
    hits: int = 1

    @property
    def position(self) -> tuple[float, float]:
        """Estimated position [m]."""
        return float(self.filter.x[0, 0]), float(self.filter.x[1, 0])

    @property
    def velocity(self) -> tuple[float, float]:
        """Estimated velocity [m/s]."""
        return float(self.filter.x[2, 0]), float(self.filter.x[3, 0])

    @property
    def covariance(self) -> np.ndarray:
        """Position covariance (2, 2) [m^2]."""
        return np.array(self.filter.P[:2, :2])


class Tracker:
    """Constant-velocity Kalman tracks from point detections (module docstring).

    Raises:
        InputError: filterpy is not installed (field `perception`; the line says how to install
            the `tracking` extra).
    """

    def __init__(self, params: TrackerParams | None = None) -> None:
        try:
            from filterpy.common import Q_discrete_white_noise
            from filterpy.kalman import KalmanFilter
        except ImportError:
            what = f"tracking needs filterpy: {install_hint('tracking')}"
            raise InputError("", "perception", what) from None
        self._filter_class, self._white_noise = KalmanFilter, Q_discrete_white_noise
        self.params = params or TrackerParams()
        # Imported here, as filterpy is: the perception package loads on every run, and these
        # cost most of a second of start-up.
        from scipy.optimize import linear_sum_assignment
        from scipy.stats import chi2

        self._assignment = linear_sum_assignment
        self._gate = float(chi2.ppf(self.params.gate_probability, df=2))
        self._models: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.reset()

    def reset(self) -> None:
        """No tracks; ids start again at 0."""
        self.tracks: list[Track] = []
        self._next_id = 0

    def confirmed(self) -> list[Track]:
        """The tracks confirmed so far (at least `confirm_hits` updates), in id order."""
        return [tr for tr in self.tracks if tr.hits >= self.params.confirm_hits]

    def update(self, t: float, detections: np.ndarray | list) -> list[Track]:
        """Predict every track to t [s], pair and update, start and drop tracks; the confirmed
        tracks afterwards. `detections`: (K, 2) positions [m] (K may be 0)."""
        z = np.asarray(detections, dtype=float).reshape(-1, 2)
        for tr in self.tracks:
            self._predict(tr, t)
        pairs = self._assign(z)
        paired = set()
        for i, k in pairs:
            tr = self.tracks[i]
            tr.filter.update(z[k].reshape(2, 1))
            tr.seen, tr.hits = t, tr.hits + 1
            paired.add(k)
        p = self.params
        self.tracks = [
            tr
            for tr in self.tracks
            if tr.seen == t or (tr.hits >= p.confirm_hits and t - tr.seen <= p.coast_time)
        ]
        for k in range(len(z)):
            if k not in paired:
                self.tracks.append(self._birth(t, z[k]))
        return self.confirmed()

    def _predict(self, tr: Track, t: float) -> None:
        f = tr.filter
        dt = t - tr.at
        if dt <= 0.0:
            return
        f.F, f.Q = self._motion(dt)
        f.predict()
        tr.at = t

    def _motion(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """F and Q of the constant-velocity model over dt [s] (a scanner's period is the same
        at every update: computed once per dt, not per track and update; dt to the nanosecond,
        as the simulation clock's sums of time steps differ in their last bits)."""
        dt = round(dt, 9)
        model = self._models.get(dt)
        if model is None:
            F = np.array([[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)
            Q = self._white_noise(
                dim=2, dt=dt, var=self.params.accel_noise**2, block_size=2, order_by_dim=False
            )
            model = self._models[dt] = (F, Q)
            if len(self._models) > 64:  # irregular updates: keep the cache small
                self._models.pop(next(iter(self._models)))
        return model

    def _assign(self, z: np.ndarray) -> list[tuple[int, int]]:
        """(track, detection) pairs inside the gate, by the least total Mahalanobis cost."""
        if not self.tracks or not len(z):
            return []
        # Every track's innovation covariance S = H P H' + R (H picks the position: S is P's
        # position block plus R) and predicted position, stacked: one batched inverse.
        P = np.stack([tr.filter.P[:2, :2] for tr in self.tracks])
        R = np.stack([tr.filter.R for tr in self.tracks])
        x = np.stack([tr.filter.x[:2, 0] for tr in self.tracks])
        d = z[None, :, :] - x[:, None, :]  # (tracks, detections, 2)
        m2 = np.einsum("tki,tij,tkj->tk", d, np.linalg.inv(P + R), d)
        cost = np.where(m2 <= self._gate, m2, _FAR)
        rows, cols = self._assignment(cost)
        return [(int(i), int(k)) for i, k in zip(rows, cols, strict=True) if cost[i, k] < _FAR]

    def _birth(self, t: float, z: np.ndarray) -> Track:
        p = self.params
        f = self._filter_class(dim_x=4, dim_z=2)
        f.x = np.array([[z[0]], [z[1]], [0.0], [0.0]])
        f.H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
        f.R = np.eye(2) * p.position_noise**2
        f.P = np.diag([p.position_noise**2] * 2 + [(p.max_speed / 2) ** 2] * 2)
        tr = Track(self._next_id, f, born=t, seen=t, at=t)
        self._next_id += 1
        return tr
