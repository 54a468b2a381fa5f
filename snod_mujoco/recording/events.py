"""Decision spikes and collisions in a recording: markers in the scene, dots on the z plot,
lines in the event log."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from snod_mujoco.recording.layout import (
    COLLISION_COLOR,
    PATH_HEIGHT,
    TIMELINE,
    path_part,
    robot_color,
)

# (time [s], robot index, direction +1 / -1, position (2,) [m], z at the onset)
Spike = tuple[float, int, int, np.ndarray, float]
# (time [s], robot index, kind, other body, position (3,) [m])
Collision = tuple[float, int, str, str, np.ndarray]


def send_events(
    rec: rr.RecordingStream,
    robot_names: Sequence[str],
    spikes: Sequence[Spike],
    collisions: Sequence[Collision],
) -> None:
    """Write spike and collision events: per robot a marker entity and z-plot dots, one
    collision entity, and time-ordered text lines ("robot1: spike down (right) at 6.20 s")."""
    texts: list[tuple[float, str, str]] = []
    ordered = sorted(spikes, key=lambda s: (s[1], s[0]))
    for i, name in enumerate(robot_names):
        mine = [s for s in ordered if s[1] == i]
        if not mine:
            continue
        # Times as an array: TimeColumn converts a list element by element (0.1 ms per call).
        times = [rr.TimeColumn(TIMELINE, duration=np.array([s[0] for s in mine]))]
        xyz = np.array([[*s[3], PATH_HEIGHT] for s in mine])
        rec.send_columns(
            f"world/events/spikes/{path_part(name)}",
            times,
            rr.Points3D.columns(
                positions=xyz,
                radii=np.full(len(mine), 0.08, dtype=np.float32),
                colors=np.tile(robot_color(i), (len(mine), 1)),
                labels=[f"{'up' if s[2] > 0 else 'down'} {s[0]:.2f} s" for s in mine],
            ),
        )
        rec.send_columns(
            f"opinion/spikes/{path_part(name)}",
            times,
            rr.Scalars.columns(scalars=np.array([s[4] for s in mine])),
        )
        for s in mine:
            word = "up (left)" if s[2] > 0 else "down (right)"
            texts.append((s[0], "INFO", f"{name}: spike {word} at {s[0]:.2f} s"))
    if collisions:
        hits = sorted(collisions, key=lambda c: (c[0], c[1]))
        rec.send_columns(
            "world/events/collisions",
            [rr.TimeColumn(TIMELINE, duration=np.array([c[0] for c in hits]))],
            rr.Points3D.columns(
                positions=np.array([c[4] for c in hits]),
                radii=np.full(len(hits), 0.15, dtype=np.float32),
                colors=np.tile(COLLISION_COLOR, (len(hits), 1)),
                labels=[f"{robot_names[c[1]]} x {c[3]}" for c in hits],
            ),
        )
        for c in hits:
            what = f"{robot_names[c[1]]}: collision with {c[2]} {c[3]} at {c[0]:.2f} s"
            texts.append((c[0], "WARN", what))
    if texts:
        texts.sort(key=lambda x: x[0])
        rec.send_columns(
            "events/log",
            [rr.TimeColumn(TIMELINE, duration=np.array([x[0] for x in texts]))],
            rr.TextLog.columns(text=[x[2] for x in texts], level=[x[1] for x in texts]),
        )
