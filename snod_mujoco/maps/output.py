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
`plot_map` draws the map with the analytic curve over it (matplotlib, imported on use).
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from snod_mujoco.core.provenance import provenance, versions_line
from snod_mujoco.io.outputs import atomic_path
from snod_mujoco.maps.grid import MapSpec
from snod_mujoco.maps.run import FrequencyMap, frequency_map
from snod_mujoco.model.params import SnodParams
from snod_mujoco.model.threshold import ONSET_KINDS, onset_threshold

__all__ = ["plot_map", "read_map", "read_map_provenance", "write_map"]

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


def plot_map(fmap: FrequencyMap, path: str | os.PathLike) -> Path:
    """The frequency [1/s] over (u0, b) with the analytic b*(u0) over it: solid black where the
    onset is a Hopf bifurcation, grey at a saddle-node (SNIC), dotted where b* = 0 (no stable
    rest at b = 0). Writes a PNG at `path`; needs matplotlib (the `figures` extra)."""
    from snod_mujoco.paper.plotting import pyplot

    plt = pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    u0, b = fmap.u0, fmap.b
    fig, ax = plt.subplots(figsize=(7, 4.8))
    du = (u0[-1] - u0[0]) / max(len(u0) - 1, 1) / 2
    db = (b[-1] - b[0]) / max(len(b) - 1, 1) / 2
    extent = (u0[0] - du, u0[-1] + du, b[0] - db, b[-1] + db)
    freq = np.where(fmap.spikes >= 2, fmap.frequency, np.nan)
    img = ax.imshow(
        freq.T, origin="lower", extent=extent, aspect="auto", cmap="hot_r", interpolation="nearest"
    )
    fig.colorbar(img, ax=ax, label="spike frequency [1/s]")
    # The analytic curve, drawn on a fine u0 grid of its own (it costs nothing).
    fine = np.linspace(u0[0], u0[-1], 2001)
    curve = onset_threshold(fine, fmap.spec.params, fmap.spec.a)
    styles = {
        "hopf": ("k", "-", "Hopf"),
        "saddle-node": ("0.55", "-", "saddle-node (SNIC)"),
        "unstable-rest": ("k", ":", "no stable rest at b = 0"),
    }
    kinds = curve.kind
    for kind, (colour, ls, label) in styles.items():
        mask = kinds == kind
        if mask.any():
            ax.plot(
                fine,
                np.where(mask, curve.b_star, np.nan),
                color=colour,
                ls=ls,
                lw=2.5,
                label=f"b*(u0): {label}",
            )
    onset = fmap.numeric_onset()
    ax.plot(u0, onset, ".", color="tab:blue", ms=2, label="first spiking grid b")
    ax.set(xlim=extent[:2], ylim=extent[2:], xlabel="basal attention $u_0$", ylabel="input $b$")
    p = fmap.spec.params
    ax.set_title(
        f"S-NOD spike frequency, {len(u0)} x {len(b)} grid, t in [0, "
        f"{fmap.spec.t_end:g}] s (Ku={p.Ku:g}, Kus={p.Kus:g}, "
        f"eps={p.tau_z / p.tau_us:g})",
        fontsize=9,
    )
    ax.grid(False)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:  # a whole file or none
        # PNG text chunks: what made the figure (`identify -verbose`, or PIL's `.text`)
        fig.savefig(
            tmp,
            dpi=150,
            metadata={"Software": versions_line(provenance()), "Comment": json.dumps(provenance())},
        )
    plt.close(fig)
    return path


def cdc2025_figure(path: str | os.PathLike, grid: int = 100) -> Path:
    """The CDC-2025 frequency map on a grid x grid grid (RK4 dt 0.2 s, the step bench_map
    checks) drawn to `path`, for `snod figures` (about 1.5 s at 100 x 100)."""
    spec = MapSpec(n_u0=grid, n_b=grid, dt=0.2)
    return plot_map(frequency_map(spec, progress=False), path)
