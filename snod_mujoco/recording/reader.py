"""Reading a recording back with Rerun's own reader (`rerun.chunk.RrdReader`)."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from snod_mujoco.recording.layout import TIMELINE


def _chunks(path: str | os.PathLike, entity: str | None = None) -> list[Any]:
    """Record batches of the recording's chunks (all, or those of one entity)."""
    from rerun.chunk import RrdReader

    want = None if entity is None else "/" + entity.strip("/")
    out = []
    # stream() also reads a file cut short by a hard kill (no footer), which store() refuses.
    for chunk in RrdReader(str(path)).stream():
        if want is None or chunk.entity_path == want:
            out.append((chunk.entity_path, chunk.is_static, chunk.to_record_batch()))
    return out


def entity_paths(path: str | os.PathLike) -> set[str]:
    """Every entity path in a recording, without the leading '/'."""
    return {ent.lstrip("/") for ent, _, _ in _chunks(path)}


def read_column(
    path: str | os.PathLike, entity: str, component: str
) -> tuple[np.ndarray, list[Any]]:
    """Time-stamped rows of one component of one entity, sorted by time.

    Args:
        component: e.g. "Scalars:scalars", "TextLog:text", "Points3D:positions".

    Returns:
        (times [s] (n,), values: one Python list per row).
    """
    times: list[np.ndarray] = []
    values: list[Any] = []
    for _, static, batch in _chunks(path, entity):
        if static or TIMELINE not in batch.schema.names or component not in batch.schema.names:
            continue
        t_ns = batch.column(TIMELINE).cast("int64").to_numpy()
        times.append(t_ns / 1e9)
        values.extend(batch.column(component).to_pylist())
    if not times:
        return np.zeros(0), []
    t = np.concatenate(times)
    order = np.argsort(t, kind="stable")
    return t[order], [values[i] for i in order]


def read_scalars(path: str | os.PathLike, entity: str) -> tuple[np.ndarray, np.ndarray]:
    """The scalar series of an entity: (times [s] (n,), values (n, k)), one column per series,
    e.g. `t, z = read_scalars(f, "opinion/z")`; `z[:, i]` is robot i's opinion."""
    t, rows = read_column(path, entity, "Scalars:scalars")
    return t, np.array(rows, dtype=float).reshape(len(t), -1)


def read_events(path: str | os.PathLike) -> list[tuple[float, str, str]]:
    """The event log as (time [s], level, text), sorted by time."""
    t, texts = read_column(path, "events/log", "TextLog:text")
    _, levels = read_column(path, "events/log", "TextLog:level")
    return [(float(ti), lv[0], tx[0]) for ti, lv, tx in zip(t, levels, texts, strict=True)]


def read_properties(path: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """The recording's properties, {name: {key: value}} (`recording.properties`), without
    Rerun's own (`RecordingInfo`)."""
    out: dict[str, dict[str, Any]] = {}
    for ent, _, batch in _chunks(path):
        if not ent.startswith("/__properties/"):
            continue
        row = batch.to_pylist()[-1]
        values = {k: v[0] if isinstance(v, list) and len(v) == 1 else v for k, v in row.items()}
        values.pop("rerun.controls.RowId", None)
        out.setdefault(ent.removeprefix("/__properties/"), {}).update(values)
    return out


def read_blueprint(path: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """The recording's default blueprint, by view: {display name: {"Archetype:field": value}},
    each view's own components (`ViewBlueprint:...`) merged with those of its properties
    (`EyeControls3D:position`, `ScalarAxis:range`, `PlotLegend:corner`, ...); {} without one."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(path))
    entities: dict[str, dict[str, Any]] = {}
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            values = entities.setdefault(chunk.entity_path, {})
            for name in batch.schema.names:
                if ":" in name:  # components; not the row ids or the "blueprint" timeline
                    values[name] = batch.column(name).to_pylist()[-1]
    views: dict[str, dict[str, Any]] = {}
    for ent, values in entities.items():
        names = values.get("ViewBlueprint:display_name")
        if names:
            view = views.setdefault(names[0], {})
            view.update(values)
            for sub, more in entities.items():
                if sub.startswith(ent + "/"):
                    view.update(more)
    return views
