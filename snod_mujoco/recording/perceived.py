"""What each robot saw, in the recording: under a perception that scans (`perception.sensed`).

Every control period, in the 3D view (entities under `world/perceived/`):

- `<robot>/scan`: the returns of the robot's last processed scan, small points at the lidar's
  height, in the robot's colour;
- `<robot>/obstacles`: the edges its perception found (what its controller treats as walls),
  orange strips on the floor;
- `<robot>/tracks`: the tracks its controller was given, yellow spheres at the track's
  position whose radius is the track's 2-sigma position uncertainty (the largest axis of its
  covariance, at least 5 cm so it stays visible), labelled with the track id;
- `humans/seen` and `humans/hidden`: a marker over each human's head, green when some robot's
  scan returned from that human in the period's scan, grey when none did (occluded, out of
  range or behind the field of view).

Logged with `rr.log` on the recording's own stream, at the period's observation time: a few
small batches a period, only for runs under a scanning perception (the oracle's recordings are
unchanged).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import rerun as rr

from snod_mujoco.recording.layout import TIMELINE, robot_color

SCAN_HEIGHT = 0.11  # [m] the lidar site's height (models/diffdrive)
TRACK_HEIGHT = 0.9  # [m] a track's marker: at a person's chest
MARK_HEIGHT = 2.0  # [m] the seen / hidden marker: over a person's head
EDGE_HEIGHT = 0.02  # [m] the found edges: on the floor
MIN_SIGMA2 = 0.05  # [m] smallest drawn 2-sigma radius
SEEN, HIDDEN = (60, 200, 90), (150, 150, 150)
TRACK, EDGE = (240, 200, 40), (240, 130, 30)


def log_perceived(
    rec: rr.RecordingStream,
    latest: set[str],
    t: float,
    robot_names: list[str],
    perception: Any,
    obs: Any,
    visible: np.ndarray | None,
    humans: np.ndarray,
) -> None:
    """One period's perception of every robot (module docstring).

    Args:
        rec: the recording's stream. t: the observation's time [s].
        latest: the recording's entities drawn as they are now (`Recording.latest`): each
            entity logged here is added.
        robot_names: each robot's entity name.
        perception: the episode's perception (`scans_processed`, `tracks(i)`).
        obs: the period's observations (tracks, obstacles).
        visible: (R, M) whether robot i's scan hit human j this period; None: no scan now.
        humans: (M, 2) the humans' true positions [m] then.
    """
    rec.set_time(TIMELINE, duration=t)
    if not latest.issuperset(f"world/perceived/{n}/tracks" for n in robot_names):
        for name in robot_names:
            latest.update(f"world/perceived/{name}/{k}" for k in ("scan", "obstacles", "tracks"))
        latest.update(("world/perceived/humans/seen", "world/perceived/humans/hidden"))
    for i, name in enumerate(robot_names):
        base = f"world/perceived/{name}"
        scan = perception.scans_processed[i]
        if scan is not None:
            x, y, heading = scan.pose
            hit = np.isfinite(scan.ranges)
            r, a = scan.ranges[hit], heading + scan.bearings[hit]
            xyz = np.stack([x + r * np.cos(a), y + r * np.sin(a), np.full(len(r), SCAN_HEIGHT)], 1)
            color = robot_color(i)
            rec.log(f"{base}/scan", rr.Points3D(xyz, radii=0.03, colors=color))
        edges = obs.obstacles[i] if obs.obstacles is not None else []
        strips = [[(e[0], e[1], EDGE_HEIGHT), (e[2], e[3], EDGE_HEIGHT)] for e in edges]
        rec.log(f"{base}/obstacles", rr.LineStrips3D(strips, radii=0.02, colors=EDGE))
        # The perception's state has not moved since it made `obs`: its tracks are obs's.
        sigma = {
            tr.id: float(np.sqrt(np.linalg.eigvalsh(tr.covariance)[-1]))
            for tr in perception.tracks(i)
        }
        ids = obs.human_id[i]
        xyz = [(p[0], p[1], TRACK_HEIGHT) for p in obs.human_position[i]]
        radii = [max(2.0 * sigma.get(tid, 0.0), MIN_SIGMA2) for tid in ids]
        labels = [f"track {tid}" for tid in ids]
        rec.log(f"{base}/tracks", rr.Points3D(xyz, radii=radii, colors=TRACK, labels=labels))
    if visible is not None and len(humans):
        seen = visible.any(axis=0)
        for key, mask, color in (("seen", seen, SEEN), ("hidden", ~seen, HIDDEN)):
            at = humans[mask]
            xyz = np.column_stack([at, np.full(len(at), MARK_HEIGHT)])
            rec.log(f"world/perceived/humans/{key}", rr.Points3D(xyz, radii=0.08, colors=color))
