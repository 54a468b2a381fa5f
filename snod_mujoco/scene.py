"""Assemble a MuJoCo world with N wheeled robots and M human movers, and cache its ids.

`build_scene` loads a world from `models/worlds/<name>.xml`, attaches `models/diffdrive` once per
robot with the prefix `robot{i}/` and `models/human` once per human with the prefix `human{j}/`
(MjSpec.attach onto a frame that carries the start pose), adds one visual goal marker per robot
(site `robot{i}/goal`), compiles, and returns a `Scene` holding the model, the data and every id
and address that the loop and the sensing / actuation / contact modules need, as numpy arrays.

Collision bits (contype / conaffinity, set in the MJCF files): 1 floor, 2 robot chassis, 4 walls,
8 humans. Wheels and casters touch only the floor; a chassis touches other chassis, walls and
humans. Human geoms use margin=-1, gap=1 (DESIGN.md section 5): contact at touching, zero force.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from snod_mujoco.errors import SimulationError

if TYPE_CHECKING:
    from snod_mujoco.contacts import CollisionEvent, ContactMonitor
    from snod_mujoco.humans import HumanDriver, HumanScript

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
ROBOT_XML = MODELS_DIR / "diffdrive" / "diffdrive.xml"
HUMAN_XML = MODELS_DIR / "human" / "human.xml"
WORLDS = ("open", "corridor")
# State saved before a coarse stretch of steps, enough to redo it exactly (includes mocap).
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
_GAP_MARGIN = 0.02  # [m] extra room when deciding that no contact can begin
_DOF_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQPOS),
    int(mujoco.mjtWarning.mjWARN_BADQVEL),
    int(mujoco.mjtWarning.mjWARN_BADQACC),
}


def world_path(world: str) -> Path:
    """Path of the world MJCF for a world name ("open", "corridor")."""
    if world not in WORLDS:
        raise ValueError(f"unknown world {world!r}; known: {', '.join(WORLDS)}")
    return MODELS_DIR / "worlds" / f"{world}.xml"


@dataclass(frozen=True)
class RobotPlacement:
    """Where a robot starts and where it should go.

    Attributes:
        start: (x, y) of the wheel-axle midpoint on the floor [m].
        heading: initial yaw, counter-clockwise from +x [rad].
        goal: (x, y) of the goal [m] (shown as a visual marker, no collision).
    """

    start: tuple[float, float]
    heading: float
    goal: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ("start", "goal"):
            value = tuple(float(c) for c in getattr(self, name))
            if len(value) != 2 or not all(math.isfinite(c) for c in value):
                raise ValueError(f"{name}: must be two finite numbers (x, y), got {value}")
            object.__setattr__(self, name, value)
        if not math.isfinite(float(self.heading)):
            raise ValueError(f"heading: must be finite, got {self.heading}")
        object.__setattr__(self, "heading", float(self.heading))


def _yaw_quat(yaw: float) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation by `yaw` [rad] about +z."""
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


class Scene:
    """A compiled scene and the ids and addresses the loop needs (all cached at build time).

    Attributes:
        model, data: the MuJoCo model and its data.
        world: world name.
        timestep: physics step [s].
        robot_names: ["robot0", ...]; human_names: ["human0", ...].
        placements: the RobotPlacement of each robot; human_scripts: the scripts given to
            `build_scene` (used by `humans.HumanDriver` by default).
        goals: (R, 2) goal positions [m].
        robot_body_ids, human_body_ids: body ids (R,), (M,).
        human_mocap_ids: mocap index of each human (M,).
        chassis_geom_ids: (R,) collision geom of each robot; human_geom_ids: (M,).
        wall_geom_ids: collision geoms of the world that robots can hit (contype 4).
        wheel_radius [m], track_width (distance between wheel contact centres) [m],
        robot_radius (chassis) [m], human_radius [m].
        actuator_ids: (R, 2) ids of the (left, right) wheel velocity actuators (= ctrl index).
        wheel_speed_limit: (R, 2) symmetric ctrl limit of each actuator [rad/s].
        robot_pos_adr, robot_quat_adr, robot_xaxis_adr, robot_vel_adr, robot_gyro_adr,
        robot_touch_adr: (R,) sensordata addresses of the base-site framepos (3), framequat (4),
            framexaxis (3), velocimeter (3), gyro (3) and chassis contact count (1).
        human_pos_adr: (M,) sensordata address of each human's base framepos (3).
        robot_qpos_adr, robot_dof_adr: (R,) first qpos / qvel address of each robot's free joint;
            each robot owns 9 qpos (7 free + 2 wheels) and 8 dofs.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        world: str,
        placements: list[RobotPlacement],
        human_scripts: list[HumanScript],
    ) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.world = world
        self.timestep = float(model.opt.timestep)
        self.placements = list(placements)
        self.human_scripts = list(human_scripts)
        n_r, n_h = len(placements), len(human_scripts)
        self.robot_names = [f"robot{i}" for i in range(n_r)]
        self.human_names = [f"human{j}" for j in range(n_h)]
        self.goals = np.array([p.goal for p in placements], dtype=float).reshape(n_r, 2)

        def body(name: str) -> int:
            return model.body(name).id

        def geom(name: str) -> int:
            return model.geom(name).id

        def sensor_adr(name: str) -> int:
            return int(model.sensor_adr[model.sensor(name).id])

        def ids(values: list[int]) -> np.ndarray:
            return np.array(values, dtype=np.intp)

        r = self.robot_names
        h = self.human_names
        self.robot_body_ids = ids([body(f"{n}/chassis") for n in r])
        self.human_body_ids = ids([body(f"{n}/human") for n in h])
        self.human_mocap_ids = ids([model.body_mocapid[b] for b in self.human_body_ids])
        self.chassis_geom_ids = ids([geom(f"{n}/chassis") for n in r])
        self.human_geom_ids = ids([geom(f"{n}/body") for n in h])
        # Walls are world geoms that a chassis can touch (contype bit 4).
        self.wall_geom_ids = ids(
            [
                g
                for g in range(model.ngeom)
                if model.geom_bodyid[g] == 0 and model.geom_contype[g] & 4
            ]
        )
        self.actuator_ids = ids(
            [[model.actuator(f"{n}/{side}_wheel").id for side in ("left", "right")] for n in r]
        ).reshape(n_r, 2)
        ranges = model.actuator_ctrlrange[self.actuator_ids.ravel()].reshape(n_r, 2, 2)
        self.wheel_speed_limit = np.minimum(-ranges[..., 0], ranges[..., 1])
        self.robot_pos_adr = ids([sensor_adr(f"{n}/pos") for n in r])
        self.robot_quat_adr = ids([sensor_adr(f"{n}/quat") for n in r])
        self.robot_xaxis_adr = ids([sensor_adr(f"{n}/xaxis") for n in r])
        self.robot_vel_adr = ids([sensor_adr(f"{n}/vel") for n in r])
        self.robot_gyro_adr = ids([sensor_adr(f"{n}/gyro") for n in r])
        self.robot_touch_adr = ids([sensor_adr(f"{n}/touch") for n in r])
        self.human_pos_adr = ids([sensor_adr(f"{n}/pos") for n in h])
        free = [model.joint(f"{n}/root").id for n in r]
        self.robot_qpos_adr = ids([model.jnt_qposadr[j] for j in free])
        self.robot_dof_adr = ids([model.jnt_dofadr[j] for j in free])

        # Wheel geometry read from the model (robot0; every robot uses the same MJCF).
        if n_r:
            left = geom(f"{r[0]}/left_wheel")
            right = geom(f"{r[0]}/right_wheel")
            self.wheel_radius = float(model.geom_size[left, 0])
            lb, rb = model.geom_bodyid[left], model.geom_bodyid[right]
            self.track_width = float(abs(model.body_pos[lb, 1] - model.body_pos[rb, 1]))
            self.robot_radius = float(model.geom_size[self.chassis_geom_ids[0], 0])
        else:
            self.wheel_radius = self.track_width = self.robot_radius = float("nan")
        self.human_radius = (
            float(model.geom_size[self.human_geom_ids[0], 0]) if n_h else float("nan")
        )
        self._warn_data: mujoco.MjData | None = None
        # Speed bounds for coarse stepping: a chassis centre moves no faster than its wheel
        # rims (the chassis is coaxial with the axle midpoint, so spinning moves no surface
        # toward anything) unless something pushes it, which is a contact; 1.1x for slip.
        self.robot_max_speed = (
            1.1 * float(self.wheel_speed_limit.max()) * self.wheel_radius if n_r else 0.0
        )
        self.human_max_speed = max((s.max_speed for s in self.human_scripts), default=0.0)
        self._state = np.empty(mujoco.mj_stateSize(model, _STATE))

    @property
    def n_robots(self) -> int:
        """Number of robots R."""
        return len(self.robot_names)

    @property
    def n_humans(self) -> int:
        """Number of humans M."""
        return len(self.human_names)

    def check_finite(self, t: float | None = None) -> None:
        """Raise SimulationError if any qpos/qvel is not finite or MuJoCo raised a warning.

        Args:
            t: simulated time to report [s]; defaults to `data.time`.

        The error names the robot whose state is not finite, or for a bad-qpos/qvel/qacc
        warning the robot owning the dof MuJoCo reports ("" when not tied to a robot). MuJoCo
        itself resets the state after such a warning, so the warning counters are the signal
        that matters. Cheap enough for every control period (a few µs).
        """
        d = self.data
        if d is not self._warn_data:  # cache the arrays of this data
            self._warn_data = d
            self._qpos, self._qvel = d.qpos, d.qvel
            self._warn = d.warning.number
            self._warn_info = d.warning.lastinfo
            self._warn_seen = np.zeros_like(self._warn)  # every warning on record counts
        # One sum per array: NaN or inf anywhere makes it non-finite.
        if not math.isfinite(float(self._qpos.sum()) + float(self._qvel.sum())):
            t = float(d.time) if t is None else float(t)
            for name, qa, va in zip(
                self.robot_names, self.robot_qpos_adr, self.robot_dof_adr, strict=True
            ):
                q_ok = np.isfinite(d.qpos[qa : qa + 9]).all()
                if not (q_ok and np.isfinite(d.qvel[va : va + 8]).all()):
                    raise SimulationError(t, name, "non-finite state (qpos/qvel)")
            raise SimulationError(t, "", "non-finite state (qpos/qvel)")
        if (self._warn != self._warn_seen).any():
            t = float(d.time) if t is None else float(t)
            new = np.flatnonzero(self._warn != self._warn_seen)
            self._warn_seen = self._warn.copy()
            kinds = [mujoco.mjtWarning(int(i)).name for i in new]
            # For bad qpos/qvel/qacc MuJoCo stores the offending dof in lastinfo (and resets
            # the state, so the NaN itself is gone): map it back to its robot.
            robot = ""
            for i in new:
                if int(i) in _DOF_WARNINGS:
                    robot = self._robot_of_dof(int(self._warn_info[i]))
                    break
            raise SimulationError(t, robot, f"MuJoCo warning: {', '.join(kinds)}")

    def _robot_of_dof(self, dof: int) -> str:
        """Name of the robot owning dof index `dof` ("" if none)."""
        for name, va in zip(self.robot_names, self.robot_dof_adr, strict=True):
            if va <= dof < va + 8:
                return name
        return ""

    def step(
        self,
        n: int,
        humans: HumanDriver | None = None,
        contacts: ContactMonitor | None = None,
        coarse: bool = True,
    ) -> list[CollisionEvent]:
        """Advance n physics steps: human mocap poses, mj_step, contact onsets.

        While no chassis is near anything it could touch (see `_contact_possible`), the n steps
        are one call into MuJoCo (`coarse`, bit-identical to stepping one by one: tested);
        otherwise they go one by one with the mocap poses written and contacts checked after
        each step. `coarse=False` always steps one by one.

        Args:
            n: number of physics steps.
            humans: writes the mocap poses before each step (None: humans stay where they are).
            contacts: watches contact onsets after each step (None: not watched).

        Returns:
            The collision onsets of these n steps, in time order ([] without `contacts`).
        """
        if (
            coarse
            and contacts is not None
            and n > 1
            and not self._contact_possible(n, humans, contacts)
        ):
            return self._step_coarse(n, humans, contacts)
        return self._step_fine(n, humans, contacts)

    def _contact_possible(
        self, n: int, humans: HumanDriver | None, contacts: ContactMonitor
    ) -> bool:
        """Could any chassis touch anything during the next n steps? Conservative.

        Each chassis centre moves at most `robot_max_speed`, each human at its script's
        maximum speed; a gap larger than what both can close in n steps (plus a margin for
        one step of sensor lag and rounding) cannot close.
        """
        horizon = (n + 2) * self.timestep
        v_robot = self.robot_max_speed
        v_human = self.human_max_speed if humans is not None else 0.0
        reach_wall = v_robot * horizon + _GAP_MARGIN
        human, robot, wall = contacts.nearest_gaps(self.data, reach_wall + 0.1)
        return (
            human <= (v_robot + v_human) * horizon + _GAP_MARGIN
            or robot <= 2.0 * v_robot * horizon + _GAP_MARGIN
            or wall <= reach_wall
        )

    def _step_coarse(
        self, n: int, humans: HumanDriver | None, contacts: ContactMonitor
    ) -> list[CollisionEvent]:
        """n steps in one call into MuJoCo, when nothing can touch meanwhile.

        Bit-identical to `_step_fine`: the humans' mocap poses act on nothing but contacts, so
        only their pose before the last step matters (it is what sensors and `xpos` show
        afterwards). If a contact shows up anyway, the n steps are redone one by one from the
        saved state, so an onset is never timed coarsely.
        """
        m, d = self.model, self.data
        mujoco.mj_getState(m, d, self._state, _STATE)
        if humans is not None and self.n_humans:
            k0 = int(d.time / self.timestep + 0.5)
            pos, quat, idx = humans.row_at(k0 + n - 1, stride=n)
            d.mocap_pos[idx] = pos
            d.mocap_quat[idx] = quat
        mujoco.mj_step(m, d, nstep=n)
        if contacts.touching(d):
            mujoco.mj_setState(m, d, self._state, _STATE)
            return self._step_fine(n, humans, contacts)
        contacts.update(d)
        return []

    def _step_fine(
        self,
        n: int,
        humans: HumanDriver | None,
        contacts: ContactMonitor | None,
    ) -> list[CollisionEvent]:
        """n steps one by one: mocap poses before each, contact onsets after each."""
        m, d = self.model, self.data
        step = mujoco.mj_step
        events: list[CollisionEvent] = []
        update = contacts.update if contacts is not None else None
        if humans is not None and self.n_humans:
            # Poses for these n steps as precomputed rows: one or two small copies per step.
            k0 = int(d.time / self.timestep + 0.5)
            pos, quat, idx = humans.rows(k0, n)
            if isinstance(idx, slice) and idx == slice(0, self.model.nmocap):
                idx = ...  # the humans are all the mocap bodies: whole-array copies
            mpos, mquat = d.mocap_pos, d.mocap_quat
            for p, q in zip(pos, quat, strict=True):
                mpos[idx] = p
                if q is not None:
                    mquat[idx] = q
                step(m, d)
                if update is not None:
                    new = update(d)
                    if new:
                        events.extend(new)
        elif update is not None:
            for _ in range(n):
                step(m, d)
                new = update(d)
                if new:
                    events.extend(new)
        elif n > 0:
            step(m, d, nstep=n)  # nothing to do between steps: one call into MuJoCo
        return events


@functools.cache
def _parsed(path: Path) -> mujoco.MjSpec:
    """The parsed MJCF file (parsed once per process; callers modify copies only)."""
    return mujoco.MjSpec.from_file(str(path))


def build_scene(
    world: str = "open",
    robots: list[RobotPlacement] | tuple[RobotPlacement, ...] = (),
    humans: list[HumanScript] | tuple[HumanScript, ...] = (),
    timestep: float = 0.002,
) -> Scene:
    """Build a scene: a world, robots at their start poses, humans at their script's t=0 pose.

    Args:
        world: "open" (40 m x 40 m floor) or "corridor" (4 m wide, 20 m long, along x).
        robots: one RobotPlacement per robot; robot i gets the prefix `robot{i}/`.
        humans: one script (see `humans.py`) per human; human j gets the prefix `human{j}/`.
        timestep: physics step [s] (integrator implicitfast, required by velocity actuators).

    Returns:
        A Scene, forward-computed (sensors valid) at t = 0.
    """
    if not timestep > 0:
        raise ValueError(f"timestep must be > 0, got {timestep}")
    spec = _parsed(world_path(world)).copy()
    spec.copy_during_attach = True  # the robot and human specs are attached several times
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    robot_spec = _parsed(ROBOT_XML).copy()
    human_spec = _parsed(HUMAN_XML).copy()
    # The frame is on the floor; the chassis body inside the robot MJCF sits at wheel-axle
    # height, so the wheels start just touching the floor.
    for i, p in enumerate(robots):
        frame = spec.worldbody.add_frame(
            pos=[p.start[0], p.start[1], 0.0], quat=_yaw_quat(p.heading)
        )
        spec.attach(robot_spec, prefix=f"robot{i}/", frame=frame)
        # Goal marker: a flat disc site (sites never collide and have no mass).
        spec.worldbody.add_site(
            name=f"robot{i}/goal",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            pos=[p.goal[0], p.goal[1], 0.002],
            size=[0.15, 0.002, 0.0],
            rgba=[0.1, 0.8, 0.2, 0.6],
            group=2,
        )
    for j, script in enumerate(humans):
        x, y, yaw = script.pose_at(0.0)
        frame = spec.worldbody.add_frame(pos=[x, y, 0.0], quat=_yaw_quat(yaw))
        spec.attach(human_spec, prefix=f"human{j}/", frame=frame)
    model = spec.compile()
    scene = Scene(model, world, list(robots), list(humans))
    mujoco.mj_forward(model, scene.data)
    return scene
