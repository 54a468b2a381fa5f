"""Shared test helpers: MuJoCo world checks, and Rerun's own verdict on a recording."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np


def yaw_of(quat: np.ndarray) -> float:
    """Yaw [rad] of a (w, x, y, z) unit quaternion."""
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def warning_count(data: mujoco.MjData) -> int:
    """Total number of MuJoCo warnings raised so far on `data`."""
    return int(np.sum(data.warning.number))


def step_random_wheels(
    model: mujoco.MjModel, data: mujoco.MjData, seconds: float, seed: int = 0
) -> None:
    """Step `seconds` of uniformly random wheel commands within ctrlrange, new every 20 ms."""
    rng = np.random.default_rng(seed)
    lo, hi = model.actuator_ctrlrange.T
    per_cmd = max(1, round(0.02 / model.opt.timestep))
    for k in range(round(seconds / model.opt.timestep)):
        if k % per_cmd == 0:
            data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data)


# (object type, count attribute) for every kind of element that must carry a name.
NAMED = [
    (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    (mujoco.mjtObj.mjOBJ_SENSOR, "nsensor"),
    (mujoco.mjtObj.mjOBJ_LIGHT, "nlight"),
    (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"),
    (mujoco.mjtObj.mjOBJ_MATERIAL, "nmat"),
    (mujoco.mjtObj.mjOBJ_TEXTURE, "ntex"),
]


def unnamed(model: mujoco.MjModel) -> list[str]:
    """Elements without a name (the world body is named 'world' by MuJoCo)."""
    missing = []
    for obj, count in NAMED:
        for i in range(getattr(model, count)):
            if not mujoco.mj_id2name(model, obj, i):
                missing.append(f"{obj.name}[{i}]")
    return missing


def assert_rrd_verifies(path: Path) -> None:
    """`rerun rrd verify FILE` (Rerun's own checker, run as a user would) accepts the file."""
    res = subprocess.run(
        [sys.executable, "-m", "rerun", "rrd", "verify", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stdout + res.stderr


def toml_value(value: object) -> str:
    """A Python value as a TOML value, inline: any mix of tables, arrays, strings, booleans,
    integers of any size, and floats including nan and the infinities (hostile-input tests)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if value != value:
            return "nan"
        if value in (float("inf"), float("-inf")):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # JSON string escapes are TOML basic-string escapes
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML for {value!r}")


def toml_text(document: dict) -> str:
    """A document as TOML text: one `key = value` line per top-level key, tables inline."""
    return "".join(f"{json.dumps(k)} = {toml_value(v)}\n" for k, v in document.items())
