"""Many entities' columns built as Arrow arrays (`Columns`: rows on a timeline, one record
batch sent with one call; `StaticColumns`: static values and the recording's properties).

`RecordingStream.send_columns` costs about 0.15-0.3 ms of Python per entity (building the
component columns, then one call into Rerun); a flush of a recording has a dozen entities or
more (every moving body, the paths, every series), so it cost more than the numbers it wrote.
Here the columns are built directly with pyarrow, each field carrying Rerun's column metadata
(entity path, archetype, component, component type: the "sorbet" schema that
`rerun.chunk.Chunk.from_record_batch` documents), and `send_record_batch` hands the whole batch
to Rerun, which splits it into one chunk per entity: the same chunks `send_columns` makes.

Component descriptors come from the archetypes (`rr.Transform3D.descriptor_translation()`, ...)
and datatypes from Rerun's own component batches, once per process. `StaticColumns.fields`
converts an archetype's fields the same way (an archetype's constructor, `rr.Boxes3D(...)`,
costs about 0.4 ms of attrs converters per geom; the arrays here, 5 us per component).
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr


@cache
def _kinds() -> dict[str, tuple[Any, pa.DataType]]:
    """(descriptor, datatype of one instance) of each component written here."""
    one = np.zeros((1, 3), dtype=np.float32)
    return {
        "translation": (
            rr.Transform3D.descriptor_translation(),
            rr.components.Translation3DBatch(one).as_arrow_array().type,
        ),
        "quaternion": (
            rr.Transform3D.descriptor_quaternion(),
            rr.components.RotationQuatBatch([rr.Quaternion(xyzw=[0, 0, 0, 1])])
            .as_arrow_array()
            .type,
        ),
        "scalars": (rr.Scalars.descriptor_scalars(), pa.float64()),
        "strips": (
            rr.LineStrips3D.descriptor_strips(),
            rr.components.LineStrip3DBatch([one]).as_arrow_array().type,
        ),
    }


@cache
def _field_kind(archetype: str, field: str) -> tuple[Any, str, pa.DataType]:
    """(descriptor, component type, datatype of one instance) of `rr.<archetype>`'s field
    `field` (e.g. "Boxes3D", "half_sizes"): as the archetype logs it."""
    d = getattr(getattr(rr, archetype), f"descriptor_{field}")()
    return d, d.component_type, _batch(archetype, field)._ARROW_DATATYPE


def _batch(archetype: str, field: str) -> Any:
    """Rerun's own component batch class of `rr.<archetype>`'s field."""
    d = getattr(getattr(rr, archetype), f"descriptor_{field}")()
    return getattr(rr.components, d.component_type.rsplit(".", 1)[-1] + "Batch")


@cache
def _enum_array(archetype: str, field: str, value: str) -> pa.Array:
    """An enum component (e.g. fill_mode "solid") as Rerun's own batch converts it."""
    return _batch(archetype, field)(value).as_arrow_array()


_NUMBERS = {pa.float32(): np.float32, pa.float64(): np.float64}
_NUMBERS.update({pa.uint32(): np.uint32, pa.uint8(): np.uint8})
_COLORS = ("rerun.components.Color", "rerun.components.AlbedoFactor")


def _colors(values: Any) -> pa.Array:
    """uint8 RGB or RGBA rows (k, 3 | 4) as Rerun's packed 0xRRGGBBAA (alpha 255 if left out)."""
    c = np.asarray(values, dtype=np.uint8)
    c = c.reshape(-1, c.shape[-1]).astype(np.uint32)
    alpha = c[:, 3] if c.shape[1] == 4 else np.uint32(255)
    return pa.array((c[:, 0] << 24) | (c[:, 1] << 16) | (c[:, 2] << 8) | alpha)


def instances(archetype: str, field: str, value: Any) -> pa.Array:
    """The instances of `rr.<archetype>`'s field `field` (a list or array, k rows for k
    instances) as the archetype converts them: floats to float32, uint8 colours packed to RGBA,
    strings and booleans as given, enums (strings) and anything else through Rerun's own
    component batch. E.g. `instances("Boxes3D", "half_sizes", [[1, 1, 1]])`."""
    _, kind, datatype = _field_kind(archetype, field)
    if kind in _COLORS and np.asarray(value).dtype == np.uint8:
        return _colors(value)
    if pa.types.is_fixed_size_list(datatype) and datatype.value_type in _NUMBERS:
        item = _NUMBERS[datatype.value_type]
        flat = pa.array(np.ascontiguousarray(value, dtype=item).reshape(-1))
        return pa.FixedSizeListArray.from_arrays(flat, type=datatype)
    if datatype in (pa.float32(), pa.float64()):
        return pa.array(np.asarray(value, dtype=_NUMBERS[datatype]).reshape(-1))
    if datatype in (pa.string(), pa.bool_()):
        return pa.array(value if isinstance(value, list) else [value], datatype)
    if isinstance(value, str):  # an enum
        return _enum_array(archetype, field, value)
    return _batch(archetype, field)(value).as_arrow_array()


@cache
def _field_meta(archetype: str, field: str) -> dict[bytes, bytes]:
    """The record-batch column metadata of `rr.<archetype>`'s field `field`, but the entity."""
    d = _field_kind(archetype, field)[0]
    return {
        b"rerun:kind": b"data",
        b"rerun:component": d.component.encode(),
        b"rerun:archetype": d.archetype.encode(),
        b"rerun:component_type": d.component_type.encode(),
    }


def _offsets(n: int, per_row: int) -> pa.Array:
    return pa.array(np.arange(0, n * per_row + 1, per_row, dtype=np.int32))


class Columns:
    """Columns of n rows sharing the times `seconds` (n,) [s] on `timeline`, for any number of
    entities; `send(rec)` writes them all with one `send_record_batch`."""

    def __init__(self, timeline: str, seconds: np.ndarray) -> None:
        seconds = np.asarray(seconds, dtype=np.float64)
        self.n = len(seconds)
        # As rr.TimeColumn(duration=seconds) converts: nanoseconds, rounded.
        nanos = np.round(seconds * 1e9).astype(np.int64).astype("timedelta64[ns]")
        meta = {b"rerun:kind": b"index", b"rerun:index_name": timeline.encode()}
        self._fields = [pa.field(timeline, pa.duration("ns"), metadata=meta)]
        self._arrays: list[pa.Array] = [pa.array(nanos, pa.duration("ns"))]
        self._one = _offsets(self.n, 1)

    def _add(self, entity: str, kind: str, values: pa.Array, offsets: pa.Array) -> None:
        descriptor, _ = _kinds()[kind]
        column = pa.ListArray.from_arrays(offsets, values)
        path = "/" + entity.strip("/")
        meta = {
            b"rerun:kind": b"data",
            b"rerun:entity_path": path.encode(),
            b"rerun:component": descriptor.component.encode(),
            b"rerun:archetype": descriptor.archetype.encode(),
            b"rerun:component_type": descriptor.component_type.encode(),
        }
        name = f"{path}:{descriptor.component}"
        self._fields.append(pa.field(name, column.type, metadata=meta))
        self._arrays.append(column)

    def _points(self, kind: str, xyz: np.ndarray) -> pa.Array:
        """Flat float32 points (k, width) as the fixed-size lists of component `kind`."""
        datatype = _kinds()[kind][1]
        flat = pa.array(np.ascontiguousarray(xyz, dtype=np.float32).reshape(-1))
        return pa.FixedSizeListArray.from_arrays(flat, type=datatype)

    def transforms(self, entity: str, translation: np.ndarray, quaternion: np.ndarray) -> None:
        """Transform3D rows: translation (n, 3) [m], quaternion (n, 4) xyzw."""
        self._add(entity, "translation", self._points("translation", translation), self._one)
        self._add(entity, "quaternion", self._points("quaternion", quaternion), self._one)

    def scalars(self, entity: str, values: np.ndarray) -> None:
        """Scalars rows: values (n, k), k series (one per robot)."""
        values = np.ascontiguousarray(values, dtype=np.float64).reshape(self.n, -1)
        per_row = values.shape[1]
        self._add(entity, "scalars", pa.array(values.reshape(-1)), _offsets(self.n, per_row))

    def strips(self, entity: str, segments: np.ndarray) -> None:
        """LineStrips3D rows: segments (n, k, points, 3) [m], k strips per row."""
        n, k, points, _ = segments.shape
        xyz = self._points("translation", segments.reshape(-1, 3))
        # Built with the component's type (not cast to it: a cast imports pyarrow.compute,
        # 0.1 s of a process's start-up).
        strip_type = _kinds()["strips"][1]
        strip = pa.ListArray.from_arrays(_offsets(n * k, points), xyz, type=strip_type)
        self._add(entity, "strips", strip, _offsets(n, k))

    def fields(self, entity: str, archetype: str, **fields: Any) -> None:
        """Rows of `rr.<archetype>.columns(**fields)`: each field n values, one per row
        (converted as `instances` converts them), e.g. `fields("log", "TextLog", text=[...])`."""
        path = "/" + entity.strip("/")
        for name, value in fields.items():
            values = instances(archetype, name, value)
            if len(values) != self.n:
                raise ValueError(f"{entity}: {archetype}.{name}: {len(values)} rows, not {self.n}")
            meta = {b"rerun:entity_path": path.encode(), **_field_meta(archetype, name)}
            component = meta[b"rerun:component"].decode()
            column = pa.ListArray.from_arrays(self._one, values)
            self._fields.append(pa.field(f"{path}:{component}", column.type, metadata=meta))
            self._arrays.append(column)

    def send(self, rec: rr.RecordingStream) -> None:
        """Write every column added, as one chunk per entity."""
        if len(self._arrays) > 1:
            batch = pa.RecordBatch.from_arrays(self._arrays, schema=pa.schema(self._fields))
            rec.send_record_batch(batch)


class _Described:
    """One component as `rr.log` takes it (a `ComponentBatchLike`): descriptor and array."""

    __slots__ = ("_array", "_descriptor")

    def __init__(self, descriptor: Any, array: pa.Array) -> None:
        self._descriptor, self._array = descriptor, array

    def component_descriptor(self) -> Any:
        return self._descriptor

    def as_arrow_array(self) -> pa.Array:
        return self._array


@cache
def _untyped(key: str) -> Any:
    """The descriptor `rr.AnyValues` gives a value named `key` (no archetype, no type)."""
    return rr.ComponentDescriptor(key)


class StaticColumns:
    """Static components of any number of entities (one row each) and recording properties,
    built here as arrays and written by `send(rec)` with one `rec.log(entity, ...,
    static=True)` per entity and one `rec.send_property` per property: what the archetypes and
    `rr.AnyValues` log, without building them (an archetype's attrs converters cost about
    0.4 ms per geom; AnyValues builds every value's array through numpy and pyarrow one by one:
    1.7 ms for a run's 60 properties). One call per entity, not one `send_record_batch`:
    Rerun reads a record batch's column metadata at about 15 us a column, `log` takes the
    arrays as they are (about 6 us a column)."""

    def __init__(self) -> None:
        self._entities: dict[str, list[Any]] = {}
        self._properties: dict[str, list[Any]] = {}

    def properties(self, name: str, values: dict[str, Any]) -> None:
        """A recording property (`rec.send_property(name, rr.AnyValues(**values))`): numbers,
        strings and booleans, one instance each, named by their keys."""
        self._properties.setdefault(name, []).extend(
            _Described(_untyped(key), pa.array([value])) for key, value in values.items()
        )

    def fields(self, entity: str, archetype: str, **fields: Any) -> None:
        """The fields of `rr.<archetype>(**fields)` (a field's instances as a list or array, k
        rows for k instances), converted as Rerun converts them: floats to float32, uint8
        colours packed to RGBA, strings and booleans as given, enums (strings) through Rerun's
        own batch. E.g. `fields("world/box", "Boxes3D", half_sizes=[[1, 1, 1]])`."""
        out = self._entities.setdefault(entity, [])
        for name, value in fields.items():
            descriptor = _field_kind(archetype, name)[0]
            out.append(_Described(descriptor, instances(archetype, name, value)))

    def archetype(self, entity: str, batches: list[Any]) -> None:
        """The component batches of an archetype (`arch.as_component_batches()`, which may be
        taken once and given to many entities)."""
        self._entities.setdefault(entity, []).extend(batches)

    def send(self, rec: rr.RecordingStream) -> None:
        """Write every entity and property added, one static chunk each."""
        for entity, components in self._entities.items():
            rec.log(entity, components, static=True)
        for name, components in self._properties.items():
            rec.send_property(name, components)
