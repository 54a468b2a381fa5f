"""The controller's events (decision spikes, ...) and collisions in a recording: markers in the
scene, dots on a plot, lines in the event log."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from snod_mujoco.recording.columns import Columns
from snod_mujoco.recording.layout import (
    COLLISION_COLOR,
    PATH_HEIGHT,
    TIMELINE,
    path_part,
    robot_color,
)
from snod_mujoco.recording.panels import Panels

# (time [s], robot index, code (+1 / -1 for a spike), position (2,) [m], value of the series the
# dots sit on at the onset (NaN: none), index of the event in `Panels.events`)
Onset = tuple[float, int, int, np.ndarray, float, int]
# (time [s], robot index, kind, other body, position (3,) [m])
Collision = tuple[float, int, str, str, np.ndarray]


def send_events(
    rec: rr.RecordingStream,
    robot_names: Sequence[str],
    panels: Panels,
    onsets: Sequence[Onset],
    collisions: Sequence[Collision],
) -> None:
    """Write the controller's event onsets and the collisions: per event and robot a marker
    entity (`world/events/<key>/<robot>`) and, for an event drawn on a plot, its dots; one
    collision entity; and time-ordered text lines ("robot1: spike down (right) at 6.20 s").
    Entities whose rows share their times go in one record batch (`columns.Columns`: a robot's
    markers and dots), one `send_record_batch` each (`send_columns` cost 0.15-0.3 ms each)."""
    texts: list[tuple[float, str, str]] = []
    dots = {panels.events.index(d.event): d for d in panels.dots}
    for q, event in enumerate(panels.events):
        ordered = sorted((s for s in onsets if s[5] == q), key=lambda s: (s[1], s[0]))
        for i, name in enumerate(robot_names):
            mine = [s for s in ordered if s[1] == i]
            if not mine:
                continue
            k = len(mine)
            rows = Columns(TIMELINE, np.array([s[0] for s in mine]))
            rows.fields(
                f"world/events/{event.key}/{path_part(name)}",
                "Points3D",
                positions=np.array([[*s[3], PATH_HEIGHT] for s in mine]),
                radii=np.full(k, 0.08, dtype=np.float32),
                colors=np.tile(robot_color(i), (k, 1)),
                labels=[f"{event.word(s[2]).split(' ')[0]} {s[0]:.2f} s" for s in mine],
            )
            if q in dots:
                rows.fields(
                    f"{dots[q].root}/{path_part(name)}", "Scalars", scalars=[s[4] for s in mine]
                )
            rows.send(rec)
            for s in mine:
                line = f"{name}: {event.name} {event.word(s[2])} at {s[0]:.2f} s"
                texts.append((s[0], "INFO", line))
    if collisions:
        hits = sorted(collisions, key=lambda c: (c[0], c[1]))
        rows = Columns(TIMELINE, np.array([c[0] for c in hits]))
        rows.fields(
            "world/events/collisions",
            "Points3D",
            positions=np.array([c[4] for c in hits]),
            radii=np.full(len(hits), 0.15, dtype=np.float32),
            colors=np.tile(COLLISION_COLOR, (len(hits), 1)),
            labels=[f"{robot_names[c[1]]} x {c[3]}" for c in hits],
        )
        rows.send(rec)
        for c in hits:
            what = f"{robot_names[c[1]]}: collision with {c[2]} {c[3]} at {c[0]:.2f} s"
            texts.append((c[0], "WARN", what))
    if texts:
        texts.sort(key=lambda x: x[0])
        rows = Columns(TIMELINE, np.array([x[0] for x in texts]))
        text, level = [x[2] for x in texts], [x[1] for x in texts]
        rows.fields("events/log", "TextLog", text=text, level=level)
        rows.send(rec)
