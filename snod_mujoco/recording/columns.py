"""Many entities' columns in one Arrow record batch, sent with one call (`Columns`: rows on a
timeline; `StaticColumns`: static values, e.g. the recording's properties).

`RecordingStream.send_columns` costs about 0.15-0.3 ms of Python per entity (building the
component columns, then one call into Rerun); a flush of a recording has a dozen entities or
more (every moving body, the paths, every series), so it cost more than the numbers it wrote.
Here the columns are built directly with pyarrow, each field carrying Rerun's column metadata
(entity path, archetype, component, component type: the "sorbet" schema that
`rerun.chunk.Chunk.from_record_batch` documents), and `send_record_batch` hands the whole batch
to Rerun, which splits it into one chunk per entity: the same chunks `send_columns` makes.

Component descriptors come from the archetypes (`rr.Transform3D.descriptor_translation()`, ...)
and datatypes from Rerun's own component batches, once per process.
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

    def send(self, rec: rr.RecordingStream) -> None:
        """Write every column added, as one chunk per entity."""
        if len(self._arrays) > 1:
            batch = pa.RecordBatch.from_arrays(self._arrays, schema=pa.schema(self._fields))
            rec.send_record_batch(batch)


class StaticColumns:
    """Static components of any number of entities (one row each), written by `send(rec)` with
    one `send_record_batch(..., index=None)`: what `rec.log(entity, ..., static=True)` and
    `rec.send_property` write, without their per-call cost (AnyValues builds every value's
    array through numpy and pyarrow one by one: 1.7 ms for a run's 60 properties)."""

    def __init__(self) -> None:
        self._fields: list[pa.Field] = []
        self._arrays: list[pa.Array] = []
        self._single = pa.array([0, 1], pa.int32())  # one instance: the usual case

    def _add(self, entity: str, values: pa.Array, meta: dict[bytes, bytes], name: str) -> None:
        path = "/" + entity.strip("/")
        n = len(values)
        offsets = self._single if n == 1 else pa.array([0, n], pa.int32())
        column = pa.ListArray.from_arrays(offsets, values)
        meta = {b"rerun:kind": b"data", b"rerun:entity_path": path.encode(), **meta}
        self._fields.append(pa.field(f"{path}:{name}", column.type, metadata=meta))
        self._arrays.append(column)

    def values(self, entity: str, values: dict[str, Any]) -> None:
        """Untyped components named by their keys, as `rr.AnyValues(**values)` logs them:
        numbers, strings and booleans, one instance each."""
        for key, value in values.items():
            self._add(entity, pa.array([value]), {b"rerun:component": key.encode()}, key)

    def archetype(self, entity: str, batches: list[Any]) -> None:
        """The component batches of an archetype (`arch.as_component_batches()`, which may be
        taken once and given to many entities)."""
        for batch in batches:
            d = batch.component_descriptor()
            meta = {b"rerun:component": d.component.encode()}
            if d.archetype:
                meta[b"rerun:archetype"] = d.archetype.encode()
            if d.component_type:
                meta[b"rerun:component_type"] = d.component_type.encode()
            self._add(entity, batch.as_arrow_array(), meta, d.component)

    def send(self, rec: rr.RecordingStream) -> None:
        """Write every entity added, one static chunk each."""
        if self._arrays:
            batch = pa.RecordBatch.from_arrays(self._arrays, schema=pa.schema(self._fields))
            rec.send_record_batch(batch, index=None)
