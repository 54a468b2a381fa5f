"""A frequency map on disk: one Parquet file (one row per grid point) and a figure.

Columns of `freqmap.parquet`, rows in grid order (u0-major):

    u0, b                 the grid point (dimensionless)
    frequency             spikes per second after the transient [1/s] (0: fewer than 2 spikes)
    spikes                spike count after the transient
    t_first, t_last       first and last counted spike [s] (null without spikes)
    b_star, onset         the analytic threshold b*(u0) and its kind ("hopf", "saddle-node",
                          "unstable-rest", "never"; `model.threshold`) at the row's u0

The file's metadata key `snod_map` holds the `MapSpec` as JSON, the wall time and the provenance
(`snod_mujoco.core.provenance`: versions and machine; also in the PNG's text chunks), so `read_map`
rebuilds the `FrequencyMap` and `read_map_provenance` says what made it. Writes are atomic
(temporary file + os.replace).
The figure of a map is `paper.map_figure.plot_map`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from snod_mujoco.core.provenance import provenance
from snod_mujoco.maps.grid import MapSpec
from snod_mujoco.maps.run import FrequencyMap
from snod_mujoco.model.params import SnodParams
from snod_mujoco.model.threshold import ONSET_KINDS, onset_threshold

__all__ = ["read_map", "read_map_provenance", "write_map"]

META_KEY = b"snod_map"


def _spec_json(spec: MapSpec) -> dict:
    d = dataclasses.asdict(spec)
    d["params"] = {
        f.name: getattr(spec.params, f.name) for f in dataclasses.fields(SnodParams) if f.init
    }
    return d


def _spec_from(d: dict) -> MapSpec:
    d = dict(d)
    d["params"] = SnodParams(**d["params"])
    d["u0_range"], d["b_range"] = tuple(d["u0_range"]), tuple(d["b_range"])
    return MapSpec(**d)


def write_map(fmap: FrequencyMap, path: str | os.PathLike) -> Path:
    """Write the map as Parquet at `path` (folders created); returns the path."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n_u0, n_b = fmap.spikes.shape
    kinds = np.asarray(ONSET_KINDS, dtype=object)[fmap.onset.code]
    table = pa.table(
        {
            "u0": np.repeat(fmap.u0, n_b),
            "b": np.tile(fmap.b, n_u0),
            "frequency": fmap.frequency.ravel(),
            "spikes": fmap.spikes.ravel(),
            "t_first": pa.array(fmap.t_first.ravel(), from_pandas=True),
            "t_last": pa.array(fmap.t_last.ravel(), from_pandas=True),
            "b_star": np.repeat(fmap.onset.b_star, n_b),
            "onset": pa.array(np.repeat(kinds, n_b).tolist(), pa.string()),
        }
    )
    meta = {"spec": _spec_json(fmap.spec), "wall_time": fmap.wall_time, "provenance": provenance()}
    table = table.replace_schema_metadata({META_KEY: json.dumps(meta).encode()})
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes it private
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_map_provenance(path: str | os.PathLike) -> dict | None:
    """What made the map file at `path` (None for a file written before it was recorded)."""
    import pyarrow.parquet as pq

    meta = json.loads(pq.read_schema(path).metadata[META_KEY])
    return meta.get("provenance")


def read_map(path: str | os.PathLike) -> FrequencyMap:
    """The `FrequencyMap` written by `write_map` (onset recomputed from the stored spec)."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    meta = json.loads(table.schema.metadata[META_KEY])
    spec = _spec_from(meta["spec"])
    shape = (spec.n_u0, spec.n_b)

    def col(name: str, dtype: type = float) -> np.ndarray:
        values = table.column(name).to_numpy(zero_copy_only=False)
        return np.asarray(values, dtype=dtype).reshape(shape)

    u0, b = col("u0")[:, 0].copy(), col("b")[0].copy()
    onset = onset_threshold(u0, spec.params, spec.a)
    return FrequencyMap(
        spec,
        u0,
        b,
        col("spikes", np.int64),
        col("frequency"),
        col("t_first"),
        col("t_last"),
        onset,
        float(meta.get("wall_time") or np.nan),
    )
