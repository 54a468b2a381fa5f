"""Worlds as data: every `models/worlds/<name>.xml` is a world named `<name>`.

A world is the static environment (floor, walls, lights); robots and humans are attached to it
by `world.scene`. Geoms of the world that a robot chassis can collide with (by their contype /
conaffinity bits) count as walls. Listing worlds imports no MuJoCo.
"""

from __future__ import annotations

from pathlib import Path

from snod_mujoco.core.errors import InputError
from snod_mujoco.io.resources import models_dir


def world_names() -> list[str]:
    """Names of the worlds that ship, sorted."""
    return sorted(p.stem for p in (models_dir() / "worlds").glob("*.xml"))


def world_path(world: str) -> Path:
    """Path of the MJCF file of world `world`.

    Raises:
        InputError: no such world (the message lists the valid names).
    """
    path = models_dir() / "worlds" / f"{world}.xml"
    if not path.is_file():
        raise InputError(world, "world", f"unknown world (valid: {', '.join(world_names())})")
    return path
