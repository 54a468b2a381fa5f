"""How well each robot's sensed perception tracked the people, against the ground truth.

Under a perception that reads scans (`perception.sensed`), the metrics observer keeps, every
control period, the humans' true positions, which humans each robot's scan hit (the ground
truth of what it could see: a human is *visible* to robot i when some beam of its scan returned
from that human's body), and the tracks the robot's controller was given (`Observations`:
positions, velocities, track ids). At the end (`audit`), for each robot:

- each period's tracks are matched to the true humans one to one, by least total distance,
  pairs farther than `MATCH_RADIUS` apart left unmatched (`linear_sum_assignment`);
- `position_rmse` [m], `velocity_rmse` [m/s]: over every matched (track, period) pair; the
  true velocity is the central difference of the true positions over the neighbouring periods;
- `track_breaks`: over the humans, the number of times a human was matched to a track other
  than the one it was last matched to (a track lost and born again, or two tracks swapped);
- `confirm_delay_mean`, `confirm_delay_max` [s]: from a human's first visibility to its first
  match to a confirmed track, over the humans that were both; `missed`: humans visible at some
  scan and never matched;
- `false_track_share`: the share of (track, period) pairs matched to no human (a pillar or a
  corner taken for a person, a ghost coasting on after its person left);
- `first_sight` [s]: when the first human became visible to the robot (None: none ever did),
  and `sight_to_decision` [s]: from then to the robot's first decision event (the controller's
  declared decisions: S-NOD's and NOD's spikes) at or after it; None without either.

Pure numpy and scipy on what the observer kept; see docs/design.md (metrics).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

MATCH_RADIUS = 0.5  # [m]: a track farther than this from every person tracks none of them


@dataclass
class TrackingRecord:
    """What the observer keeps each period for the audit (one entry per period)."""

    times: list[float] = field(default_factory=list)  # [s] each observation's time
    truth: list[np.ndarray] = field(default_factory=list)  # (M, 2) [m] then
    visible: list[np.ndarray] = field(default_factory=list)  # (R, M) bool: hit by a beam then
    tracks: list[list[list[tuple[int, float, float, float, float]]]] = field(
        default_factory=list
    )  # per robot: (id, x, y, vx, vy) of each track given to the controller


class TrackingWatch:
    """Keeps the `TrackingRecord` of a run, one entry per period (the metrics observer's).

    Args:
        scene: the episode's scene (how many robots and humans).
        sensors: the episode's sensors (`world.sensors.Sensors`: the humans' positions, the
            truth; its scanner: which human each beam hit).
    """

    def __init__(self, scene: Any, sensors: Any) -> None:
        self._sensors, self._scanner = sensors, sensors.scanner
        self._n_r, self._n_h = scene.n_robots, scene.n_humans
        self.record = TrackingRecord()
        self._truth = sensors.human_positions()  # at the first observation (t = 0)

    def step(self, obs: Any) -> None:
        """One period: the observation's tracks, the truth and visibility at its time."""
        rec, sc = self.record, self._scanner
        rec.times.append(float(obs.time))
        rec.truth.append(self._truth)
        visible = sc.visible_at(obs.time)
        rec.visible.append(np.zeros((self._n_r, self._n_h), bool) if visible is None else visible)
        rec.tracks.append(
            [
                [(tid, p[0], p[1], v[0], v[1]) for tid, p, v in zip(ids, pos, vel, strict=True)]
                for ids, pos, vel in zip(
                    obs.human_id, obs.human_position, obs.human_velocity, strict=True
                )
            ]
        )
        self._truth = self._sensors.human_positions()  # the next observation's time: now


def _true_velocity(times: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """(K, M, 2) [m/s]: central differences of the true positions (one-sided at the ends)."""
    if len(times) < 2:
        return np.zeros_like(truth)
    return np.gradient(truth, times, axis=0)


def audit(record: TrackingRecord, decision_times: list[list[float]]) -> list[dict[str, Any]]:
    """The tracking fields of every robot (module docstring). decision_times: per robot, the
    times [s] of its decision events (empty for a controller without them)."""
    from scipy.optimize import linear_sum_assignment  # here: only runs that scan need it

    times = np.asarray(record.times, dtype=float)
    k_n = len(times)
    n_r = len(decision_times)
    if k_n == 0:
        return [_empty() for _ in range(n_r)]
    truth = np.stack(record.truth)  # (K, M, 2)
    n_h = truth.shape[1]
    velocity = _true_velocity(times, truth)
    visible = np.stack(record.visible) if n_h else np.zeros((k_n, n_r, 0), dtype=bool)
    out = []
    for i in range(n_r):
        pos_err, vel_err, unmatched, pairs = [], [], 0, 0
        last_track = [-1] * n_h
        breaks = 0
        first_match = [None] * n_h
        for k in range(k_n):
            rows = record.tracks[k][i]
            pairs += len(rows)
            if not rows or not n_h:
                unmatched += len(rows)
                continue
            est = np.array([r[1:3] for r in rows])
            cost = np.hypot(*(est[:, None, :] - truth[k][None, :, :]).transpose(2, 0, 1))
            a, b = linear_sum_assignment(cost)
            good = cost[a, b] <= MATCH_RADIUS
            unmatched += len(rows) - int(good.sum())
            for t_idx, j in zip(a[good], b[good], strict=True):
                tid, _, _, vx, vy = rows[t_idx]
                pos_err.append(cost[t_idx, j] ** 2)
                vel_err.append(float(np.sum((np.array([vx, vy]) - velocity[k, j]) ** 2)))
                if last_track[j] not in (-1, tid):
                    breaks += 1
                last_track[j] = tid
                if first_match[j] is None:
                    first_match[j] = float(times[k])
        seen = visible[:, i, :]  # (K, M)
        first_visible = [
            float(times[np.argmax(seen[:, j])]) if seen[:, j].any() else None for j in range(n_h)
        ]
        delays = [
            m - v
            for v, m in zip(first_visible, first_match, strict=True)
            if v is not None and m is not None
        ]
        missed = sum(
            v is not None and m is None for v, m in zip(first_visible, first_match, strict=True)
        )
        sights = [v for v in first_visible if v is not None]
        first_sight = min(sights) if sights else None
        after = [t for t in decision_times[i] if first_sight is not None and t >= first_sight]
        out.append(
            {
                "position_rmse": float(np.sqrt(np.mean(pos_err))) if pos_err else None,
                "velocity_rmse": float(np.sqrt(np.mean(vel_err))) if vel_err else None,
                "track_breaks": breaks,
                "confirm_delay_mean": float(np.mean(delays)) if delays else None,
                "confirm_delay_max": float(np.max(delays)) if delays else None,
                "missed": int(missed),
                "false_track_share": unmatched / pairs if pairs else 0.0,
                "first_sight": first_sight,
                "sight_to_decision": min(after) - first_sight if after else None,
            }
        )
    return out


def _empty() -> dict[str, Any]:
    return {
        "position_rmse": None,
        "velocity_rmse": None,
        "track_breaks": 0,
        "confirm_delay_mean": None,
        "confirm_delay_max": None,
        "missed": 0,
        "false_track_share": 0.0,
        "first_sight": None,
        "sight_to_decision": None,
    }


def mean_over_robots(robots: list[dict[str, Any]]) -> dict[str, Any]:
    """The episode's tracking summary (`aggregate.tracking`): RMSEs, delays and the false
    share averaged over the robots that have them, breaks and misses summed, the delays' max."""

    def mean(key: str) -> float | None:
        values = [r["tracking"][key] for r in robots if r["tracking"][key] is not None]
        return float(np.mean(values)) if values else None

    maxima = [r["tracking"]["confirm_delay_max"] for r in robots]
    present = [m for m in maxima if m is not None]
    return {
        "position_rmse": mean("position_rmse"),
        "velocity_rmse": mean("velocity_rmse"),
        "track_breaks": int(sum(r["tracking"]["track_breaks"] for r in robots)),
        "confirm_delay_mean": mean("confirm_delay_mean"),
        "confirm_delay_max": max(present) if present else None,
        "missed": int(sum(r["tracking"]["missed"] for r in robots)),
        "false_track_share": mean("false_track_share"),
        "sight_to_decision": mean("sight_to_decision"),
    }
