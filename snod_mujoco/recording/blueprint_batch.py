"""The default blueprint (`layout.blueprint`) as one Arrow record batch, its fixed part built
once per process.

`rec.send_blueprint(layout.blueprint(...))` builds about 50 archetypes (`ViewBlueprint`,
`ContainerBlueprint`, `ViewContents`, the views' properties) and logs each into a blueprint
stream with its own `log` call: 6-7 ms a recording, about 4 % of a 30 s one-robot run, for a
layout that is the same in every run but for a few values. Here the layout (one per set of
plots, `panels.Panels`: one per controller declaration) is logged once per process into a
stand-in stream (`_Capture`, which keeps each entity's component arrays exactly as `rr.log`
converts them) and kept as record-batch columns; a recording's blueprint is that template with
the values that depend on the run swapped in: the 3D eye and its target
(`layout.eye_position` of the region), each time-series view's y range (`ScalarAxis`, logged
only where the style has one) and legend (`PlotLegend`: corner and visible, or only
visible=False; neither without a style), and the time panel's playback speed. It is written by
one `send_record_batch` into the blueprint stream that `rec.send_blueprint` makes
(`BlueprintBatch` is a `BlueprintLike`: Rerun calls its `_log_to_stream(stream)`), with the
`blueprint` (sequence 0) and `log_time` index columns that `log` adds: the same chunks, one per
entity (`tests/test_recording.py` compares the two for many regions and styles). The view and
container ids (`uuid4`, drawn when an `rrb.View` is made) are the template's, the same in every
recording of a process, as when one `rrb.Blueprint` object is sent to many recordings: each
file's blueprint is its own store (a new store id per `send_blueprint`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from functools import cache
from typing import Any, NamedTuple

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import Chunk

from snod_mujoco.recording.framing import Region
from snod_mujoco.recording.layout import blueprint_views, eye_position
from snod_mujoco.recording.panels import Panels
from snod_mujoco.recording.styling import CORNERS, PlotStyle


class _Capture:
    """Stands in for the blueprint stream `Blueprint._log_to_stream` logs into: keeps each
    entity's (descriptor, arrow array) pairs, converted as `rr.log` converts them."""

    def __init__(self) -> None:
        self.logged: list[tuple[str, list[tuple[Any, pa.Array]]]] = []

    def log(self, entity_path: str, entity: Any) -> None:
        batches = entity.as_component_batches()
        self.logged.append(
            (entity_path, [(b.component_descriptor(), b.as_arrow_array()) for b in batches])
        )


def captured(bp: rrb.Blueprint) -> list[tuple[str, list[tuple[Any, pa.Array]]]]:
    """What `bp` logs into a blueprint stream: [(entity path, [(descriptor, array)])]."""
    stream = _Capture()
    bp._log_to_stream(stream)  # type: ignore[arg-type]  # the duck-typed stream Rerun uses
    return stream.logged


class _Template(NamedTuple):
    fields: list[pa.Field]  # the index columns, then every entity's components
    columns: list[pa.Array]  # one row each
    entities: list[str]  # each column's entity path ("" for the index columns)
    at: dict[tuple[str, str], int]  # (entity path, component) -> position in `columns`
    scene: str  # the 3D view's entity path
    series: dict[str, str]  # plotted series' entity -> its view's entity path

    def varying(self) -> set[str]:
        """The entities with a value that depends on the run (`_run_columns`)."""
        return {f"{self.scene}/EyeControls3D", "time_panel"} | {
            f"{view}/{prop}"
            for view in self.series.values()
            for prop in ("ScalarAxis", "PlotLegend")
        }


@cache
def _template(panels: Panels, latest: tuple[str, ...] = ()) -> _Template:
    """The layout logged once, every optional property present (a range and a legend corner on
    every plot): per-run values are swapped in, properties a run lacks dropped."""
    plotted = [p.entity for column in panels.columns for p in column]
    styles = {e: PlotStyle((0.0, 1.0), CORNERS[0]) for e in plotted}
    bp, views = blueprint_views(Region(np.zeros(2), np.ones(2)), panels, 1.0, styles, latest)
    index = {b"rerun:kind": b"index"}
    fields = [
        pa.field(name, datatype, metadata={**index, b"rerun:index_name": name.encode()})
        for name, datatype in (("blueprint", pa.int64()), ("log_time", pa.timestamp("ns")))
    ]
    columns: list[pa.Array] = [pa.array([0], pa.int64()), pa.array([0], pa.timestamp("ns"))]
    entities = ["", ""]
    at: dict[tuple[str, str], int] = {}
    for path, pairs in captured(bp):
        entity = "/" + path
        for d, values in pairs:
            if (path, d.component) in at:  # one row per entity is what the batch writes
                raise RuntimeError(f"the blueprint logs {entity} twice")
            meta = {
                b"rerun:kind": b"data",
                b"rerun:entity_path": entity.encode(),
                b"rerun:component": d.component.encode(),
            }
            if d.archetype:
                meta[b"rerun:archetype"] = d.archetype.encode()
            if d.component_type:
                meta[b"rerun:component_type"] = d.component_type.encode()
            column = pa.ListArray.from_arrays(pa.array([0, len(values)], pa.int32()), values)
            at[(path, d.component)] = len(columns)
            fields.append(pa.field(f"{entity}:{d.component}", column.type, metadata=meta))
            columns.append(column)
            entities.append(path)
    return _Template(
        fields,
        columns,
        entities,
        at,
        views["scene"].blueprint_path(),
        {e: views[e].blueprint_path() for e in plotted},
    )


@cache
def _legend(corner: str | None) -> tuple[pa.ListArray | None, pa.ListArray]:
    """The PlotLegend columns (corner or None, visible) of a legend in `corner` (None: hidden),
    as Rerun's own batches convert them: six values, built once per process."""
    visible = pa.ListArray.from_arrays(pa.array([0, 1], pa.int32()), pa.array([corner is not None]))
    if corner is None:
        return None, visible
    value = rrb.components.Corner2DBatch(corner).as_arrow_array()
    return pa.ListArray.from_arrays(pa.array([0, 1], pa.int32()), value), visible


def _floats(template: pa.ListArray, values: list[float]) -> pa.ListArray:
    """One instance of the template's fixed-size list of floats (a point, a range)."""
    item = template.type.value_type  # e.g. fixed_size_list<float>[3]
    flat = pa.array(values, item.value_type)
    return pa.ListArray.from_arrays(
        template.offsets, pa.FixedSizeListArray.from_arrays(flat, type=item)
    )


def _run_columns(
    t: _Template, region: Region, playback_speed: float, styles: Mapping[str, PlotStyle]
) -> dict[int, pa.Array | None]:
    """{template column: this run's column, or None: not logged} for every value that
    depends on the run; the other columns are the template's."""
    eye, target = eye_position(region)
    scene = f"{t.scene}/EyeControls3D"
    i_eye = t.at[(scene, "EyeControls3D:position")]
    i_target = t.at[(scene, "EyeControls3D:look_target")]
    i_speed = t.at[("time_panel", "TimePanelBlueprint:playback_speed")]
    out: dict[int, pa.Array | None] = {
        i_eye: _floats(t.columns[i_eye], [float(v) for v in eye]),
        i_target: _floats(t.columns[i_target], [float(v) for v in target]),
        i_speed: pa.ListArray.from_arrays(
            t.columns[i_speed].offsets, pa.array([float(playback_speed)], pa.float64())
        ),
    }
    for entity, view in t.series.items():
        style = styles.get(entity)
        i_range = t.at[(f"{view}/ScalarAxis", "ScalarAxis:range")]
        i_corner = t.at[(f"{view}/PlotLegend", "PlotLegend:corner")]
        i_visible = t.at[(f"{view}/PlotLegend", "PlotLegend:visible")]
        if style is None:  # no axis_y, no plot_legend: neither property is logged
            out[i_range] = out[i_corner] = out[i_visible] = None
            continue
        rng = style.y_range
        out[i_range] = None if rng is None else _floats(t.columns[i_range], [*map(float, rng)])
        out[i_corner], out[i_visible] = _legend(style.legend)
    return out


def _batch(columns: list[tuple[pa.Field, pa.Array | None]]) -> pa.RecordBatch:
    kept = [(f, c) for f, c in columns if c is not None]  # None: a property not logged
    return pa.RecordBatch.from_arrays([c for _, c in kept], schema=pa.schema([f for f, _ in kept]))


def _now() -> pa.Array:
    """A `log_time` column: what `log` stamps a row with."""
    return pa.array([time.time_ns()], pa.timestamp("ns"))


@cache
def _fixed_chunks(panels: Panels, latest: tuple[str, ...] = ()) -> list[Chunk]:
    """The blueprint's entities that are the same in every run, as chunks, once per process:
    every recording sends these same chunks (and ids, and `log_time`, of when they were
    made), as re-sending one `rrb.Blueprint` would send the same layout."""
    t = _template(panels, latest)
    varying = t.varying()
    columns = [(t.fields[0], t.columns[0]), (t.fields[1], _now())]
    columns += [
        (f, c)
        for f, c, e in zip(t.fields, t.columns, t.entities, strict=True)
        if e and e not in varying
    ]
    return Chunk.from_record_batch(_batch(columns))


def blueprint_batch(
    region: Region,
    panels: Panels,
    playback_speed: float = 1.0,
    styles: Mapping[str, PlotStyle] | None = None,
    latest: tuple[str, ...] = (),
) -> pa.RecordBatch:
    """The entities of `layout.blueprint(region, panels, playback_speed, styles, latest)` whose
    values depend on the run (the 3D eye, the plots' ranges and legends, the time panel), as
    the one-row-per-entity record batch their archetypes make in a blueprint stream; the rest
    is `_fixed_chunks(panels, latest)`."""
    t = _template(panels, latest)
    swap = _run_columns(t, region, playback_speed, styles or {})
    varying = t.varying()
    columns = [(t.fields[0], t.columns[0]), (t.fields[1], _now())]
    at = enumerate(zip(t.fields, t.columns, t.entities, strict=True))
    columns += [(f, swap.get(i, c)) for i, (f, c, e) in at if e in varying]
    return _batch(columns)


class BlueprintBatch:
    """A `BlueprintLike` for `rec.send_blueprint`: the blueprint's fixed chunks (built once per
    process) and this run's `blueprint_batch` (Rerun makes the blueprint stream, calls
    `_log_to_stream`, and sends what was logged)."""

    def __init__(
        self,
        region: Region,
        panels: Panels,
        playback_speed: float = 1.0,
        styles: Mapping[str, PlotStyle] | None = None,
        latest: tuple[str, ...] = (),
    ) -> None:
        self.fixed = _fixed_chunks(panels, latest)
        self.batch = blueprint_batch(region, panels, playback_speed, styles, latest)

    def to_blueprint(self) -> BlueprintBatch:
        return self

    def _log_to_stream(self, stream: rr.RecordingStream) -> None:
        stream.send_chunks(self.fixed)
        stream.send_record_batch(self.batch)
