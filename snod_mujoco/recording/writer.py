"""`Recording`: buffers a run's control steps and writes them to an .rrd file with a blueprint."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import rerun as rr

from snod_mujoco.errors import InputError
from snod_mujoco.outputs import output_path_problem
from snod_mujoco.recording.events import Collision, Spike, send_events
from snod_mujoco.recording.layout import (
    HUMAN_PATH_COLOR,
    PATH_HEIGHT,
    SERIES,
    TIMELINE,
    blueprint,
    drawn_geoms,
    geom_archetype,
    geom_rgba,
    object_name,
    path_part,
    robot_color,
    scene_box,
)
from snod_mujoco.recording.sink import RrdSink
from snod_mujoco.sim.framing import Region


class Recording:
    """A `.rrd` recording of one run; see the module docstring for the entity layout.

    Args:
        path: output file [.rrd]; its folder is created if missing.
        scene: object with `model`, `data`, `robot_names`, `robot_body_ids`, `human_names`,
            `human_body_ids`, `goals` ((R, 2) [m]). Bodies named f"{robot_names[i]}/..." belong
            to robot i, f"{human_names[j]}/..." to human j; fixed bodies are world geometry.
        app_id: Rerun application id.
        scenario, controller: shown as the recording's name and properties.
        properties: more recording properties, {name: {key: value}} (values: numbers,
            strings, booleans), e.g. `recording.properties.run_properties(episode)`.
        region: the floor region the 3D view frames (`sim.framing.Region`, [m]); default:
            around the robots, humans and goals at the start.
        playback_speed: the viewer's initial playback speed (1: real time).
        flush_every: control steps buffered before they are written to the file. Each write
            costs ~5 ms (one `send_columns` per entity), so larger values are cheaper per step;
            the file itself is written at `close()` (`sink.RrdSink`).
        recording_id: fixes the recording's id (default: a random one, so that two runs opened
            together in the viewer stay apart).

    Raises:
        InputError: the path (field "path") is not a writable `.rrd` file; no file is left
            behind.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        scene: Any,
        *,
        app_id: str = "snod_mujoco",
        scenario: str = "",
        controller: str = "",
        flush_every: int = 500,
        recording_id: str | None = None,
        properties: Mapping[str, Mapping[str, Any]] | None = None,
        region: Region | None = None,
        playback_speed: float = 1.0,
    ) -> None:
        self.path = Path(path)
        problem = output_path_problem(self.path, ".rrd")
        if problem is not None:
            raise InputError(str(path), "path", problem)
        if flush_every < 1:
            raise ValueError(f"flush_every must be >= 1, got {flush_every}")
        self._closed = True  # until the file is open, close() has nothing to do
        model = scene.model
        self.robot_names = [str(n) for n in scene.robot_names]
        self.human_names = [str(n) for n in scene.human_names]
        goals = np.asarray(scene.goals, dtype=float).reshape(len(self.robot_names), 2)
        self._plan_bodies(model, scene)
        R = len(self.robot_names)
        self._n = 0
        self._cap = flush_every
        self._t = np.empty(flush_every)
        # All bodies are copied per step (one contiguous copy is ~5x cheaper than a fancy-indexed
        # gather); the moving ones are picked out at flush time.
        # float32, as Rerun stores poses: converting here is cheaper than at write time.
        self._pos = np.empty((flush_every, model.nbody, 3), dtype=np.float32)
        self._quat = np.empty((flush_every, model.nbody, 4), dtype=np.float32)
        self._scalars = np.empty((flush_every, len(SERIES), R))  # one row per SERIES entry
        self._last_pos: np.ndarray | None = None  # last step's body positions, joins chunks
        self._last_z = np.zeros(R)  # z of the last flushed step, for spike markers
        self._spikes: list[Spike] = []
        self._collisions: list[Collision] = []
        self.steps = 0
        kin = self._initial_kinematics(model, scene)
        agents = np.concatenate((self._robot_roots, self._human_roots))
        if region is None:
            center, half = scene_box(np.concatenate((kin.xpos[agents, :2], goals)))
            region = Region(center[:2], np.array([half, half]))
        half = float(np.max(region.half))
        # Folders this call creates, removed again if the file cannot be written.
        self._made_dirs = [
            p for p in (self.path.parent, *self.path.parent.parents) if not p.exists()
        ]
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            self._remove_made_dirs()
            raise InputError(str(path), "path", f"cannot create the folder: {err}") from None
        self._rec = rr.RecordingStream(app_id, recording_id=recording_id)
        self._rec.set_log_time_enabled(False)  # sim_time is the only meaningful clock
        try:
            # Written by Python at close (sink.py): Rerun's file sink can hang on a full disk.
            self._sink = RrdSink(self._rec, self.path, blueprint(region, playback_speed))
            self._closed = False
            name = " / ".join(s for s in (scenario, controller) if s)
            if name:
                self._rec.send_recording_name(name)
                self._rec.send_property(
                    "run", rr.AnyValues(scenario=scenario, controller=controller)
                )
            for key, values in (properties or {}).items():
                self._rec.send_property(key, rr.AnyValues(**values))
            self._log_static(model, kin, goals, half)
        except Exception as err:
            self._closed = False
            self.discard()
            self._remove_made_dirs()
            if isinstance(err, OSError):
                raise InputError(str(path), "path", f"cannot write: {err}") from None
            raise

    def _remove_made_dirs(self) -> None:
        for folder in self._made_dirs:  # innermost first; only folders left empty
            try:
                folder.rmdir()
            except OSError:
                return

    # ---------------------------------------------------------------- setup

    def _plan_bodies(self, model: mujoco.MjModel, scene: Any) -> None:
        """Decide the entity of every body and which bodies move (and so are logged per step)."""
        owners = [(f"{n}/", f"world/robots/{path_part(n)}") for n in self.robot_names]
        owners += [(f"{n}/", f"world/humans/{path_part(n)}") for n in self.human_names]
        self._robot_roots = np.asarray(scene.robot_body_ids, dtype=int).reshape(-1)
        self._human_roots = np.asarray(scene.human_body_ids, dtype=int).reshape(-1)
        if len(self._robot_roots) != len(self.robot_names) or len(self._human_roots) != len(
            self.human_names
        ):
            raise ValueError("scene: robot/human names and body ids differ in length")
        roots = set(self._robot_roots.tolist()) | set(self._human_roots.tolist())
        self._bodies: list[int] = []  # moving bodies, logged every step
        self._entity: dict[int, str] = {}
        for b in range(1, model.nbody):
            name = object_name(model, mujoco.mjtObj.mjOBJ_BODY, b, "body")
            moving = model.body_weldid[b] != 0  # mocap bodies weld to themselves, not world
            if not moving:
                continue
            ent = f"world/objects/{path_part(name)}"
            for prefix, base in owners:
                if name.startswith(prefix):
                    ent = f"{base}/{path_part(name[len(prefix) :])}"
                    break
            if drawn_geoms(model, b) or b in roots:
                self._bodies.append(b)
                self._entity[b] = ent

    def _initial_kinematics(self, model: mujoco.MjModel, scene: Any) -> mujoco.MjData:
        """World poses at the scene's current state, computed on a copy: recording only observes."""
        d = mujoco.MjData(model)
        d.qpos[:] = scene.data.qpos
        d.mocap_pos[:] = scene.data.mocap_pos
        d.mocap_quat[:] = scene.data.mocap_quat
        mujoco.mj_kinematics(model, d)
        return d

    def _log_static(
        self, model: mujoco.MjModel, d: mujoco.MjData, goals: np.ndarray, half: float
    ) -> None:
        rec = self._rec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        # Fixed geometry, already in the world frame.
        for b in range(model.nbody):
            if model.body_weldid[b] != 0:
                continue
            for g in drawn_geoms(model, b):
                quat = np.empty(4)
                mujoco.mju_mat2Quat(quat, d.geom_xmat[g])
                arch = geom_archetype(
                    model, g, d.geom_xpos[g], quat, geom_rgba(model, g), half + 5.0, None
                )
                if arch is not None:
                    gname = object_name(model, mujoco.mjtObj.mjOBJ_GEOM, g, "geom")
                    rec.log(f"world/env/{path_part(gname)}", arch, static=True)
        # Moving bodies: geoms in the body frame; the robot's chassis takes the robot's colour.
        labels = {b: n for b, n in zip(self._robot_roots, self.robot_names, strict=True)}
        labels.update({b: n for b, n in zip(self._human_roots, self.human_names, strict=True)})
        # The chassis is the largest drawn geom of the robot's root body (by bounding radius);
        # its other geoms (caster, heading marker) keep the model's colours.
        tint: dict[int, np.ndarray] = {}
        for i, root in enumerate(self._robot_roots):
            geoms = drawn_geoms(model, root)
            if geoms:
                tint[max(geoms, key=lambda g: model.geom_rbound[g])] = robot_color(i)
        for b in self._bodies:
            label = labels.get(b)
            for g in drawn_geoms(model, b):
                color = tint.get(g, geom_rgba(model, g))
                arch = geom_archetype(
                    model, g, model.geom_pos[g], model.geom_quat[g], color, half, label
                )
                if arch is None:
                    continue
                label = None  # one label per robot / human
                gname = object_name(model, mujoco.mjtObj.mjOBJ_GEOM, g, "geom")
                for prefix in (f"{n}/" for n in self.robot_names + self.human_names):
                    if gname.startswith(prefix):
                        gname = gname[len(prefix) :]
                        break
                rec.log(f"{self._entity[b]}/{path_part(gname)}", arch, static=True)
        if len(goals):
            rec.log(
                "world/goals",
                rr.Points3D(
                    np.column_stack([goals, np.full(len(goals), PATH_HEIGHT)]),
                    radii=0.12,
                    colors=[robot_color(i) for i in range(len(goals))],
                    labels=[f"goal {n}" for n in self.robot_names],
                    show_labels=True,
                ),
                static=True,
            )
        # All paths are one entity: row k holds every agent's segment of step k, robots first.
        n_r, n_h = len(self.robot_names), len(self.human_names)
        rec.log(
            "world/trajectories",
            rr.LineStrips3D.from_fields(
                colors=[robot_color(i) for i in range(n_r)] + [HUMAN_PATH_COLOR] * n_h,
                radii=[0.02] * n_r + [0.015] * n_h,
            ),
            static=True,
        )
        for i, n in enumerate(self.robot_names):
            rec.log(
                f"opinion/spikes/{path_part(n)}",
                rr.SeriesPoints(colors=[robot_color(i)], names=[f"{n} spike"], marker_sizes=5.0),
                static=True,
            )
        # One entity per quantity holds every robot's series (a row has R scalars): a quarter
        # of the entities, and the file's fixed cost is mostly per entity.
        line = rr.SeriesLines(
            colors=[robot_color(i) for i in range(len(self.robot_names))], names=self.robot_names
        )
        for root in SERIES:
            rec.log(root, line, static=True)

    # ---------------------------------------------------------------- per step

    def log_step(
        self, t: float, data: Any, z: Any, us: Any, u: Any, gain: Any, *,
        h: Any = None, clearance: Any = None, v: Any = None, omega: Any = None,
    ) -> None:  # fmt: skip
        """Buffer one control step (a few us: numpy copies only; the file is written in chunks).

        Args:
            t: simulated time [s].
            data: the run's mujoco.MjData; body poses are read from xpos [m] / xquat (wxyz),
                as mj_step leaves them (computed at the start of its last physics step).
            z, us, u, gain: arrays (R,) of the controller's opinion, slow regulator, attention
                and effective gain u - u_s + Ku z^2 (dimensionless).
            h: (R,) the human-opinion proxy inside the coupling sum (dimensionless).
            clearance: (R,) surface gap to the nearest human [m] (inf: no human).
            v, omega: (R,) the commands, forward speed [m/s] and yaw rate [rad/s].
            Any of the four left out (None) is a gap (NaN) in its plot.
        """
        if self._closed:
            raise RuntimeError("log_step on a closed Recording")
        k = self._n
        self._t[k] = t
        self._pos[k] = data.xpos
        self._quat[k] = data.xquat
        row = self._scalars[k]
        row[:4] = (z, us, u, gain)
        for q, values in ((4, h), (5, clearance), (6, v), (7, omega)):
            row[q] = np.nan if values is None else values
        row[5][np.isinf(row[5])] = np.nan  # no human: no clearance to plot
        self._n = k + 1
        self.steps += 1
        if self._n == self._cap:
            self._flush()

    def log_spike(self, t: float, robot: int, direction: int, position: Any) -> None:
        """A decision spike onset of robot index `robot` at time t [s].

        Args:
            direction: +1 up (left), -1 down (right).
            position: the robot's position (2,) or (3,) [m]; the marker sits on its path.
        """
        self._check_open()
        xy = np.array(position, dtype=float).reshape(-1)[:2]  # a copy: data.xpos moves on
        z = self._scalars[self._n - 1, 0, robot] if self._n else self._last_z[robot]
        self._spikes.append((float(t), int(robot), int(np.sign(direction)), xy, float(z)))

    def log_collision(self, t: float, robot: int, kind: str, other: str, position: Any) -> None:
        """A contact onset at time t [s] between robot index `robot` and body `other`.

        Args:
            kind: "human", "robot" or "wall".
            other: name of the other body.
            position: where it happened, (2,) or (3,) [m].
        """
        self._check_open()
        p = np.array(position, dtype=float).reshape(-1)
        xyz = np.array([p[0], p[1], p[2] if len(p) > 2 else PATH_HEIGHT])
        self._collisions.append((float(t), int(robot), str(kind), str(other), xyz))

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("logging to a closed Recording")

    # ---------------------------------------------------------------- writing

    def _flush(self) -> None:
        """Write every buffered row to the file and empty the buffers."""
        rec, n = self._rec, self._n
        if n:
            times = [rr.TimeColumn(TIMELINE, duration=self._t[:n])]
            pos, quat = self._pos[:n], self._quat[:n]
            for b in self._bodies:
                rec.send_columns(
                    self._entity[b],
                    times,
                    rr.Transform3D.columns(
                        translation=pos[:, b],
                        quaternion=quat[:, b][:, [1, 2, 3, 0]],  # MuJoCo is wxyz, rerun xyzw
                    ),
                )
            # Paths: one segment per step, from the previous step's position (carried across
            # chunks) to this one, so that the view's time range draws the path grown so far.
            first = pos[:1] if self._last_pos is None else self._last_pos[None]
            prev = np.concatenate([first, pos[:-1]])
            agents = [*self._robot_roots, *self._human_roots]
            segs = np.stack([prev[:, agents], pos[:, agents]], axis=2)  # (n, agents, 2, 3)
            segs[..., 2] = PATH_HEIGHT
            strips = rr.LineStrips3D.columns(strips=segs.reshape(-1, 2, 3))
            rec.send_columns("world/trajectories", times, strips.partition([len(agents)] * n))
            self._last_pos = pos[-1].copy()
            for q, root in enumerate(SERIES):
                rec.send_columns(root, times, rr.Scalars.columns(scalars=self._scalars[:n, q]))
            self._last_z[:] = self._scalars[n - 1, 0]
            self._n = 0
        self._flush_events()

    def _flush_events(self) -> None:
        send_events(self._rec, self.robot_names, self._spikes, self._collisions)
        self._spikes.clear()
        self._collisions.clear()

    def close(self) -> None:
        """Write all buffered data and close the file. Idempotent; safe in `finally`."""
        if self._closed:
            return
        self._closed = True
        try:
            self._flush()
        finally:
            self._sink.close()  # bounded waits on Rerun, then the file (OSError: ENOSPC)

    def discard(self) -> None:
        """Close and delete the file: for a run rejected as bad input after it was opened."""
        try:
            self.close()
        finally:
            if self.path.is_file():
                self.path.unlink()

    def __enter__(self) -> Recording:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
