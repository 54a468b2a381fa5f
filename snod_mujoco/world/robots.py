"""Robot models as data: a `robot.toml` beside each robot's MJCF says which element is what.

A robot model is a folder holding an MJCF file and a `robot.toml` (see
`models/diffdrive/robot.toml`): one of `models/<name>/` by its name, or any other folder by its
path (absolute, or relative to the working directory). The robot.toml names, inside the MJCF,
the root body and its free joint, the chassis collision geom, the (left, right) wheel geoms and
velocity actuators, and the sensors on the base site. Scene assembly, sensing and actuation read
element names from here and every number (wheel radius, track width, chassis radius, speed
limits, collision bits) from the compiled model, so a second robot model is a new folder and no
code. Reading a description imports no MuJoCo: scenario validation uses it.
"""

from __future__ import annotations

import functools
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

from snod_mujoco.core.errors import FieldError, InputError
from snod_mujoco.io.resources import models_dir
from snod_mujoco.world.scan import ScanParams

DESCRIPTION = "robot.toml"
DEFAULT_ROBOT = "diffdrive"
KINEMATICS = ("diffdrive",)


@dataclass(frozen=True)
class RobotSensors:
    """Names of the sensors on the robot's base site."""

    position: str  # framepos [m]
    forward_axis: str  # framexaxis (unit heading vector)
    velocity: str  # velocimeter [m/s], robot frame
    gyro: str  # gyro [rad/s], robot frame
    touch: str  # contact sensor counting contacts on the chassis geom


@dataclass(frozen=True)
class RobotDescription:
    """One robot model: its MJCF file and the names of the elements the package uses.

    Attributes:
        name: the model's folder name, e.g. "diffdrive".
        mjcf: path of the MJCF file.
        kinematics: "diffdrive" (two driven wheels on one axle).
        root_body, free_joint, chassis_geom: element names inside the MJCF.
        wheel_geoms, wheel_actuators: (left, right) element names.
        sensors: the base-site sensors.
        scan: its planar range sensor (`[scan]`, `world.scan.ScanParams`), or None.
    """

    name: str
    mjcf: Path
    kinematics: str
    root_body: str
    free_joint: str
    chassis_geom: str
    wheel_geoms: tuple[str, str]
    wheel_actuators: tuple[str, str]
    sensors: RobotSensors
    scan: ScanParams | None = None


def _scan(table: object, file: str) -> ScanParams | None:
    """The `[scan]` table as ScanParams (InputError naming `scan.<field>`), None without one."""
    if table is None:
        return None
    if not isinstance(table, dict):
        raise InputError(file, "scan", f"expected a table, got {type(table).__name__}")
    names = {f.name: f for f in fields(ScanParams)}
    for key, value in table.items():
        if key not in names:
            valid = ", ".join(names)
            raise InputError(file, f"scan.{key}", f"unknown field (valid: {valid})")
        want = str if key == "site" else (int if key == "beams" else (int, float))
        if isinstance(value, bool) or not isinstance(value, want):
            kind = "a name" if key == "site" else "a number"
            raise InputError(file, f"scan.{key}", f"expected {kind}, got {value!r}")
    try:
        return ScanParams(**table)
    except FieldError as err:
        raise InputError(file, f"scan.{err.field}", err.what) from None


def robot_models() -> list[str]:
    """Names of the robot models that ship (folders of `models/` with a robot.toml), sorted."""
    return sorted(p.parent.name for p in models_dir().glob(f"*/{DESCRIPTION}"))


def robot_folder(model: str) -> Path:
    """The folder of robot model `model`: a shipped name, or a path to a folder with a
    robot.toml.

    Raises:
        InputError: neither (field "model"; the message lists the shipped names).
    """
    shipped = models_dir() / model
    for folder in (shipped, Path(model)):
        if model and (folder / DESCRIPTION).is_file():
            return folder
    valid = ", ".join(robot_models())
    what = f"unknown robot model (valid: {valid}, or a folder with a {DESCRIPTION})"
    raise InputError(model, "model", what)


def _require(table: dict, key: str, kind: type, file: str) -> object:
    if key not in table:
        raise InputError(file, key, "missing required field")
    value = table[key]
    if kind is tuple:
        if not (
            isinstance(value, list) and len(value) == 2 and all(isinstance(v, str) for v in value)
        ):
            raise InputError(file, key, "expected two names [left, right]")
        return tuple(value)
    if not isinstance(value, kind):
        raise InputError(file, key, f"expected {kind.__name__}, got {type(value).__name__}")
    return value


@functools.cache
def load_robot(name: str = DEFAULT_ROBOT) -> RobotDescription:
    """The description of robot model `name` (see `robot_folder`; read once per process).

    Raises:
        InputError: no such model (the message lists the valid names), or a malformed robot.toml.
    """
    folder = robot_folder(name)
    path = folder / DESCRIPTION
    file = str(path)
    try:
        table = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise InputError(file, "toml", f"malformed TOML: {err}") from None
    known = {f.name for f in fields(RobotDescription)} - {"name"}
    for key in table:
        if key not in known:
            raise InputError(file, key, f"unknown field (valid: {', '.join(sorted(known))})")
    sensors = _require(table, "sensors", dict, file)
    sensor_names = {f.name for f in fields(RobotSensors)}
    for key in sensors:  # type: ignore[union-attr]
        if key not in sensor_names:
            valid = ", ".join(sorted(sensor_names))
            raise InputError(file, f"sensors.{key}", f"unknown sensor (valid: {valid})")
    kinematics = _require(table, "kinematics", str, file)
    if kinematics not in KINEMATICS:
        raise InputError(file, "kinematics", f"{kinematics!r} is not one of {KINEMATICS}")
    mjcf = folder / str(_require(table, "mjcf", str, file))
    if not mjcf.is_file():
        raise InputError(file, "mjcf", f"no such file: {mjcf}")
    return RobotDescription(
        name=name,
        mjcf=mjcf,
        kinematics=str(kinematics),
        root_body=str(_require(table, "root_body", str, file)),
        free_joint=str(_require(table, "free_joint", str, file)),
        chassis_geom=str(_require(table, "chassis_geom", str, file)),
        wheel_geoms=_require(table, "wheel_geoms", tuple, file),  # type: ignore[arg-type]
        wheel_actuators=_require(table, "wheel_actuators", tuple, file),  # type: ignore[arg-type]
        scan=_scan(table.get("scan"), file),
        sensors=RobotSensors(
            **{k: str(_require(sensors, k, str, f"{file} [sensors]")) for k in sensor_names}  # type: ignore[arg-type]
        ),
    )
