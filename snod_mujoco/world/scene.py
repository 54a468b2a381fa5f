"""Assemble a MuJoCo world with N wheeled robots and M human movers, and cache its ids.

`build_scene` loads a world (`world.worlds`), attaches each robot's model (`world.robots`) with
the prefix `robot{i}/` and `models/human` once per human with the prefix `human{j}/` (MjSpec.attach
onto a frame that carries the start pose), adds one visual goal marker per robot (site
`robot{i}/goal`), compiles, and returns a `Scene`: the model, the data and every id and address
that stepping, contacts, sensing and actuation need, as numpy arrays over robots and humans.

Collision bits are the MJCF files' own (floor 1, robot chassis 2, walls 4, humans 8 in the shipped
models): a world geom that a robot's chassis can collide with is a wall. Human geoms use
margin=-1, gap=1 (models/human/README.md): contact exactly at touching, zero force.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import mujoco
import numpy as np

from snod_mujoco.io.resources import models_dir
from snod_mujoco.world.generate import world_spec
from snod_mujoco.world.robots import RobotDescription, load_robot
from snod_mujoco.world.worlds import world_path

if TYPE_CHECKING:
    from snod_mujoco.humans.base import MoverType

# Element names inside models/human/human.xml (the one human model).
HUMAN_XML = "human/human.xml"
HUMAN_BODY, HUMAN_GEOM, HUMAN_POS_SENSOR = "human", "body", "pos"


class Placement(Protocol):
    """Where a robot starts and goes, and its model (a scenario's `RobotPlacement`)."""

    @property
    def start(self) -> tuple[float, float]:
        """(x, y) [m] at t = 0."""
        ...

    @property
    def heading(self) -> float:
        """Yaw at t = 0 [rad]."""
        ...

    @property
    def goal(self) -> tuple[float, float]:
        """(x, y) [m]."""
        ...

    @property
    def model(self) -> str:
        """A robot model (`world.robots.load_robot`)."""
        ...


def _yaw_quat(yaw: float) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation by `yaw` [rad] about +z."""
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


def _can_collide(m: mujoco.MjModel, g1: int, g2: int) -> bool:
    """MuJoCo's contype / conaffinity filter for a geom pair."""
    return bool(
        (m.geom_contype[g1] & m.geom_conaffinity[g2])
        or (m.geom_contype[g2] & m.geom_conaffinity[g1])
    )


class Scene:
    """A compiled scene and the ids and addresses its users need (all cached at build time).

    Attributes:
        model, data: the MuJoCo model and its data.
        world: the world (a shipped world's name, or a world type's instance);
        timestep: physics step [s].
        robot_names: ["robot0", ...]; human_names: ["human0", ...].
        robots: the RobotDescription of each robot. (Of the humans the scene holds ids only:
            what moves them is `world.mocap.MoverDriver`'s.)
        goals: (R, 2) goal positions [m].
        robot_body_ids, human_body_ids: body ids (R,), (M,); human_mocap_ids: (M,).
        chassis_geom_ids: (R,) collision geom of each robot; human_geom_ids: (M,).
        wall_geom_ids: world geoms that a chassis can collide with.
        wheel_radius, track_width, robot_radius: (R,) [m], from each robot's geoms and bodies.
        human_radius: (M,) [m].
        actuator_ids: (R, 2) (left, right) wheel velocity actuators (= ctrl index).
        wheel_speed_limit: (R, 2) symmetric ctrl limit of each actuator [rad/s].
        robot_pos_adr, robot_xaxis_adr, robot_vel_adr, robot_gyro_adr, robot_touch_adr: (R,)
            sensordata addresses of each robot's base-site sensors (3, 3, 3, 3 and 1 values).
        human_pos_adr: (M,) sensordata address of each human's base framepos (3).
        robot_qpos, robot_dofs: (R, 2) [start, stop) of each robot's qpos / qvel entries.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        world: Any,
        robots: Sequence[RobotDescription],
        goals: np.ndarray,
        n_humans: int,
    ) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.world = world
        self.timestep = float(model.opt.timestep)
        self.robots = list(robots)
        n_r, n_h = len(self.robots), int(n_humans)
        self.robot_names = [f"robot{i}" for i in range(n_r)]
        self.human_names = [f"human{j}" for j in range(n_h)]
        self.goals = np.asarray(goals, dtype=float).reshape(n_r, 2)

        def ids(values: list) -> np.ndarray:
            return np.array(values, dtype=np.intp)

        def sensor_adr(name: str) -> int:
            return int(model.sensor_adr[model.sensor(name).id])

        pairs = list(zip(self.robot_names, self.robots, strict=True))
        self.robot_body_ids = ids([model.body(f"{n}/{r.root_body}").id for n, r in pairs])
        self.chassis_geom_ids = ids([model.geom(f"{n}/{r.chassis_geom}").id for n, r in pairs])
        self.actuator_ids = ids(
            [[model.actuator(f"{n}/{a}").id for a in r.wheel_actuators] for n, r in pairs]
        ).reshape(n_r, 2)
        ranges = model.actuator_ctrlrange[self.actuator_ids.ravel()].reshape(n_r, 2, 2)
        self.wheel_speed_limit = np.minimum(-ranges[..., 0], ranges[..., 1])
        sensors = [(n, r.sensors) for n, r in pairs]
        self.robot_pos_adr = ids([sensor_adr(f"{n}/{s.position}") for n, s in sensors])
        self.robot_xaxis_adr = ids([sensor_adr(f"{n}/{s.forward_axis}") for n, s in sensors])
        self.robot_vel_adr = ids([sensor_adr(f"{n}/{s.velocity}") for n, s in sensors])
        self.robot_gyro_adr = ids([sensor_adr(f"{n}/{s.gyro}") for n, s in sensors])
        self.robot_touch_adr = ids([sensor_adr(f"{n}/{s.touch}") for n, s in sensors])
        for n, r in pairs:  # the description's free joint is the robot's root
            joint = model.joint(f"{n}/{r.free_joint}")
            if joint.type[0] != mujoco.mjtJoint.mjJNT_FREE or model.jnt_bodyid[joint.id] != (
                model.body(f"{n}/{r.root_body}").id
            ):
                raise ValueError(f"{n}: {r.free_joint!r} is not a free joint of {r.root_body!r}")
        self.robot_qpos = ids([_span(model, n, "qpos") for n in self.robot_names]).reshape(n_r, 2)
        self.robot_dofs = ids([_span(model, n, "dof") for n in self.robot_names]).reshape(n_r, 2)

        # Geometry of each robot, from its compiled geoms: wheel radius (the wheel geom's first
        # size), track width (distance between the two wheel bodies), chassis radius.
        wheels = ids(
            [[model.geom(f"{n}/{g}").id for g in r.wheel_geoms] for n, r in pairs]
        ).reshape(n_r, 2)
        self.wheel_radius = model.geom_size[wheels[:, 0], 0].astype(float)
        wheel_bodies = model.geom_bodyid[wheels]
        self.track_width = np.abs(
            model.body_pos[wheel_bodies[:, 0], 1] - model.body_pos[wheel_bodies[:, 1], 1]
        ).astype(float)
        self.robot_radius = model.geom_size[self.chassis_geom_ids, 0].astype(float)

        h = self.human_names
        self.human_body_ids = ids([model.body(f"{n}/{HUMAN_BODY}").id for n in h])
        self.human_mocap_ids = ids([model.body_mocapid[b] for b in self.human_body_ids])
        self.human_geom_ids = ids([model.geom(f"{n}/{HUMAN_GEOM}").id for n in h])
        self.human_pos_adr = ids([sensor_adr(f"{n}/{HUMAN_POS_SENSOR}") for n in h])
        self.human_radius = model.geom_size[self.human_geom_ids, 0].astype(float)
        # Walls: world geoms that some chassis can collide with (by their collision bits).
        self.wall_geom_ids = ids(
            [
                g
                for g in range(model.ngeom)
                if model.geom_bodyid[g] == 0
                and any(_can_collide(model, g, int(c)) for c in self.chassis_geom_ids)
            ]
        )

    @property
    def n_robots(self) -> int:
        """Number of robots R."""
        return len(self.robot_names)

    @property
    def n_humans(self) -> int:
        """Number of humans M."""
        return len(self.human_names)

    def robot_of_dof(self, dof: int) -> str:
        """Name of the robot owning dof index `dof` ("" if none)."""
        for name, (lo, hi) in zip(self.robot_names, self.robot_dofs.tolist(), strict=True):
            if lo <= dof < hi:
                return name
        return ""

    def reset(self) -> None:
        """Back to the state at t = 0: robots at their start poses, humans at their t = 0 pose
        (both are the compiled model's defaults), then forward-computed (sensors valid)."""
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)


# qpos / qvel sizes of each joint type (free, ball, slide, hinge).
_NQ = {0: 7, 1: 4, 2: 1, 3: 1}
_NV = {0: 6, 1: 3, 2: 1, 3: 1}


def _span(model: mujoco.MjModel, robot: str, kind: str) -> tuple[int, int]:
    """[start, stop) of the qpos ("qpos") or qvel ("dof") entries of robot's joints."""
    prefix = f"{robot}/"
    adr, count = (model.jnt_qposadr, _NQ) if kind == "qpos" else (model.jnt_dofadr, _NV)
    spans = [
        (int(adr[j]), int(adr[j]) + count[int(model.jnt_type[j])])
        for j in range(model.njnt)
        if model.joint(j).name.startswith(prefix)
    ]
    lo, hi = min(s[0] for s in spans), max(s[1] for s in spans)
    if hi - lo != sum(b - a for a, b in spans):
        raise ValueError(f"{robot}: its joints' {kind} entries are not contiguous")
    return lo, hi


@functools.cache
def _parsed(path: Path) -> mujoco.MjSpec:
    """The parsed MJCF file, once per process (parsing costs more than the copy each build
    takes; callers only ever modify copies)."""
    return mujoco.MjSpec.from_file(str(path))


def build_scene(
    world: Any = "open",
    robots: Sequence[Placement] = (),
    humans: Sequence[MoverType] = (),
    timestep: float = 0.002,
) -> Scene:
    """Build a scene: a world, robots at their start poses, humans at their start poses.

    Args:
        world: a name from `world.worlds.world_names()` ("open", "corridor", ...), or an
            instance of a world type (`world.layouts`), generated by `world.generate`.
        robots: one placement per robot (start, heading, goal, model: a scenario's
            `RobotPlacement`); robot i gets the prefix `robot{i}/`.
        humans: one mover type (`humans.base.MoverType`) per human, of which only the start
            pose is read; human j gets the prefix `human{j}/`.
        timestep: physics step [s] (integrator implicitfast, required by velocity actuators).

    Returns:
        A Scene, forward-computed (sensors valid) at t = 0.
    """
    if not timestep > 0:
        raise ValueError(f"timestep must be > 0, got {timestep}")
    spec = _parsed(world_path(world)).copy() if isinstance(world, str) else world_spec(world)
    spec.copy_during_attach = True  # the robot and human specs are attached several times
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    descriptions = [load_robot(p.model) for p in robots]
    robot_specs = {d.name: _parsed(d.mjcf).copy() for d in descriptions}
    human_spec = _parsed(models_dir() / HUMAN_XML).copy()
    # The frame is on the floor; a robot's root body sits at wheel-axle height inside its MJCF,
    # so the wheels start just touching the floor.
    for i, (p, desc) in enumerate(zip(robots, descriptions, strict=True)):
        frame = spec.worldbody.add_frame(
            pos=[p.start[0], p.start[1], 0.0], quat=_yaw_quat(p.heading)
        )
        spec.attach(robot_specs[desc.name], prefix=f"robot{i}/", frame=frame)
        # Goal marker: a flat disc site (sites never collide and have no mass).
        spec.worldbody.add_site(
            name=f"robot{i}/goal",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            pos=[p.goal[0], p.goal[1], 0.002],
            size=[0.15, 0.002, 0.0],
            rgba=[0.1, 0.8, 0.2, 0.6],
            group=2,
        )
    for j, human in enumerate(humans):
        x, y, yaw = human.start_pose()
        frame = spec.worldbody.add_frame(pos=[x, y, 0.0], quat=_yaw_quat(yaw))
        spec.attach(human_spec, prefix=f"human{j}/", frame=frame)
    model = spec.compile()
    goals = np.array([p.goal for p in robots], dtype=float).reshape(len(robots), 2)
    scene = Scene(model, world, descriptions, goals, len(humans))
    mujoco.mj_forward(model, scene.data)
    return scene
