"""The robots' sensors: MuJoCo's sensordata as plain readings, uninterpreted.

Sensors read (all on sites, defined in the MJCF files and named in each robot's robot.toml): for
each robot, `framepos`, `framexaxis`, `velocimeter` and `gyro` on its base site (wheel-axle
midpoint); for each human, `framepos` on its base site (on the floor under its centre). Never
qpos / xpos ground truth.

`Sensors.read()` returns a `core.readings.SensorReadings`, with the robots' range scans
(`world.scan.Scanner`) when it was given a scanner and a scan is due; what a controller sees is
made from it by a perception (`snod_mujoco.perception`), which this module knows nothing of.
`Sensors.known` is what the scene tells a perception without sensing (`core.readings.Known`:
goals, radii, and the walls' footprints, `world.statics`, for an oracle).

Note: MuJoCo computes sensors at the start of `mj_step`, so after a step `sensordata` describes
the state one physics step before `data.time` (true of every MuJoCo sensor; 2 ms by default).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from snod_mujoco.core.readings import Known, SensorReadings
from snod_mujoco.world.statics import static_segments

if TYPE_CHECKING:
    from snod_mujoco.world.scan import Scanner
    from snod_mujoco.world.scene import Scene

_new_tuple = tuple.__new__  # builds a NamedTuple from all its fields, skipping the checks


class Sensors:
    """Reads `scene.data.sensordata` with one gather per call.

    Args:
        scene: the built scene.
        scanner: the robots' range scanners, for a perception that reads scans (None: no
            scans are cast).

    Attributes:
        known: the scene's goals and radii (`core.readings.Known`), fixed.
    """

    def __init__(self, scene: Scene, scanner: Scanner | None = None) -> None:
        self.scanner = scanner
        self._no_scan = [None] * scene.n_robots
        n_r, n_h = scene.n_robots, scene.n_humans
        self._n_r, self._n_p = n_r, n_r + n_h
        # One gather from sensordata: [x, y of each robot, then of each human | x, y of each
        # robot's forward axis | forward speeds | yaw rates].
        pos = np.concatenate((scene.robot_pos_adr, scene.human_pos_adr))
        ax = scene.robot_xaxis_adr
        self._idx = np.concatenate(
            (
                np.stack((pos, pos + 1), axis=-1).ravel(),
                np.stack((ax, ax + 1), axis=-1).ravel(),
                scene.robot_vel_adr,
                scene.robot_gyro_adr + 2,
            )
        ).astype(np.intp)
        self._data = scene.data
        self._sd = scene.data.sensordata
        adr = np.asarray(scene.human_pos_adr, dtype=np.intp)
        self._human_idx = np.stack((adr, adr + 1), axis=-1)  # (M, 2): x, y of each human
        self.known = Known(
            goal=scene.goals.tolist(),
            robot_radius=scene.robot_radius.tolist(),
            human_radius=scene.human_radius.tolist(),
            walls=tuple(static_segments(scene.model, scene.wall_geom_ids)),
        )

    def human_positions(self) -> np.ndarray:
        """(M, 2) the humans' sensed positions now [m] (a new array): what the readings'
        `human_position` holds, for an audit or a drawing of the truth."""
        return self._sd[self._human_idx]

    def reset(self, seed: int) -> None:
        """The scanners' draws start again from `seed` (the episode's), the next scan due now."""
        if self.scanner is not None:
            self.scanner.reset(seed)

    def read(self) -> SensorReadings:
        """The readings at `data.time` (new lists every call), with the scans cast now if one
        is due (each robot's None otherwise)."""
        n_r, n_p = self._n_r, self._n_p
        g = self._sd[self._idx].tolist()
        # C-level zip and slices rather than comprehensions (each costs a frame): this runs
        # every control period.
        end = 2 * (n_p + n_r)
        # The positions and axes are one run of (x, y) pairs: one zip makes them all.
        pairs = list(zip(g[0:end:2], g[1:end:2], strict=True))
        return _new_tuple(
            SensorReadings,
            (
                float(self._data.time),  # time
                pairs[:n_r],  # robot_position
                pairs[n_p:],  # robot_axis
                g[end : end + n_r],  # speed
                g[end + n_r :],  # yaw_rate
                pairs[n_r:n_p],  # human_position
                self._scans(),  # scans
            ),
        )

    def _scans(self) -> list | None:
        scanner = self.scanner
        if scanner is None:
            return None
        t = float(self._data.time)
        return scanner.scan(t) if scanner.due(t) else self._no_scan
