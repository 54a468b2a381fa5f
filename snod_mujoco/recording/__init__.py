"""Rerun recording of a run (`.rrd`): the only part of the package that imports rerun.

A `Recording` observes a run and never changes it. It logs the compiled MuJoCo model's geometry
once (static), buffers one row per control step (references and bytes copies), and writes the
buffers every `flush_every` steps and on `close()` as one Arrow record batch for all entities
(`columns`), because one `rec.log` call costs 25-50 us and one `send_columns` 0.15-0.3 ms
(docs/design.md), far more than a physics step. Replay with `rerun FILE.rrd`.

Entity layout (the world is Z-up, lengths in [m], timeline `sim_time` in [s]). The series and
their plots come from what the controller declares it reports (`core.contracts.TelemetrySpec`,
`panels.panels`): below, the opinion controllers' (snod, nod, goal); a controller with no
opinion has none of the opinion/ and attention/ entities, one whose opinion has several options
one line per robot and option.

    world/env/<geom>                      floor, walls, obstacles: static geoms, world frame
    world/robots/<robot>/<body>           pose over time (Transform3D from xpos / xquat)
    world/robots/<robot>/<body>/<geom>    the body's geoms in the body frame, static
    world/humans/<human>/<body>[/<geom>]  the same for the scripted human movers
    world/objects/<body>[/<geom>]         any other moving body
    world/goals                           one labelled marker per robot goal, static
    world/trajectories                    paths: per control step one segment per agent,
                                          robots then humans (in their scene order)
    world/events/spikes/<robot>           marker where the robot's opinion spiked (decided);
                                          any controller event: world/events/<key>/<robot>
    world/events/collisions               marker where a contact began (red, larger)
    opinion/z                             opinion z (left > 0, right < 0): one series per robot
    opinion/spikes/<robot>                spike onsets as points on the z plot
    opinion/u_s                           slow regulator u_s, one series per robot
    attention/u                           attention u, one series per robot
    attention/gain                        effective gain u - u_s + Ku z^2, one series per robot
    opinion/h                             human-opinion proxy h (where the controller reports it)
    clearance/human                       surface gap to the nearest human [m], per robot
    command/v, command/omega              forward speed [m/s] and yaw rate [rad/s] commands
                                          (these three for every controller)
    events/log                            text: "robot1: spike down (right) at 6.20 s", collisions

Properties (`properties.run_properties`, read back with `read_properties`): `run` (scenario,
controller, seed, duration, versions), `controller_params`, `network`, `physics`, and
`scenario` (the resolved scenario as TOML).

Faults: `close()` (idempotent, meant for a `finally`) writes what is buffered and the file's
footer, so a run that stops on an exception leaves a valid recording of what was simulated. The
stream is held in memory and written by Python at `close()` (`sink.py`: Rerun's file sink can
hang on a full disk), so a process killed outright leaves an empty file; the blueprint, framed
on the run, is sent at close too. A file cut short otherwise (no footer): `read_*` below still
read it, and
`rerun rrd migrate FILE.rrd` rewrites it into one that `rerun rrd verify` accepts. Bad input is
rejected before the file is created (`InputError`), and `discard()` deletes a file already open.

Each robot has one colour, used for its chassis (its largest geom), path, goal, spike markers
and plot lines.
Geoms drawn are the ones MuJoCo's viewer shows by default (groups 0-2, not transparent), so a
model's collision-only geoms (group 3) do not hide its visual ones; a body with nothing else
visible is drawn from its other geoms. Height-field and SDF geoms are not drawn.

The default blueprint, written at `close()`, puts a 3D scene view (a steep view framed on the
robots' paths and goals and the humans near them, `recording.framing.run_region`; paths and event
markers accumulating up to the time cursor) above the event log, beside time-series panels of
the controller's own series (z, u_s, u and the gain), and of the clearance (0 to 3 m), v, omega
and the controller's series of that column (h); legends on the top panel of each column only,
in a corner free of curves (`styling`).

Modules: `panels` (the series and plots, from the controller's declaration), `layout`
(timeline, colours, MuJoCo geoms as Rerun archetypes, the blueprint),
`styling` (plot ranges and legend corners), `static` (bodies to entities, static geometry),
`columns` (many entities in one record batch), `writer` (the `Recording` a run logs into),
`events` (spike and collision markers and log lines), `observer`
(`RecordingObserver`, which feeds a `Recording` from an `sim.Episode`), `record` (a run with its
recording written to a file: `record(episode, path)`), `properties` (the recording's
properties), `reader` (reading a recording back, for tests and analysis).
"""

from snod_mujoco.recording.layout import TIMELINE, robot_color
from snod_mujoco.recording.observer import RecordingObserver
from snod_mujoco.recording.panels import Panels, panels
from snod_mujoco.recording.reader import (
    entity_paths,
    read_blueprint,
    read_column,
    read_events,
    read_properties,
    read_scalars,
)
from snod_mujoco.recording.record import record
from snod_mujoco.recording.writer import Recording

__all__ = [
    "TIMELINE",
    "Panels",
    "Recording",
    "RecordingObserver",
    "entity_paths",
    "panels",
    "read_blueprint",
    "read_column",
    "read_events",
    "read_properties",
    "read_scalars",
    "record",
    "robot_color",
]
