"""Worlds as data: every `models/worlds/<name>.xml` is a world named `<name>`, and every
registered world type (`world.layouts`) a world generated from its parameters.

A world is the static environment (floor, walls, lights); robots and humans are attached to it
by `world.scene`. Geoms of the world that a robot chassis can collide with (by their contype /
conaffinity bits) count as walls. A scenario's `world` is a shipped world's name (a string) or
an instance of a world type (its `[world]` table). Listing worlds imports no MuJoCo.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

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


def world_label(world: Any) -> str:
    """How messages name a world: a shipped world's name, or a world type's name (of an
    instance, or of a `[world]` table not yet parsed)."""
    if isinstance(world, str):
        return world
    if isinstance(world, dict):
        return str(world.get("type", "?"))
    return str(type(world).name)


def world_source(world: Any) -> str:
    """The file a world comes from (its MJCF), or for a generated one its type's label."""
    if isinstance(world, str):
        return str(world_path(world))
    return f"[world] type = {world_label(world)!r}"
