"""Two-parameter maps of single-agent S-NOD: spike frequency over a (u0, b) grid.

    from snod_mujoco.maps import MapSpec, frequency_map, write_map
    fmap = frequency_map(MapSpec(n_u0=500, n_b=500), workers=2)   # the CDC-2025 map
    write_map(fmap, "runs/maps/freqmap.parquet")

`grid` (the spec and the batched RK4 kernel), `run` (the batches through `parallel`: local
processes or Ray, progress), `output` (Parquet). The command is `cli.map` (`snod map`), the
figure `paper.map_figure.plot_map`. The analytic threshold b*(u0) that the map is checked
against is `snod_mujoco.model.threshold`. Imports numpy only; pyarrow and ray when used.
"""

from snod_mujoco.core.lazy import lazy_exports

# Each public name and the submodule that defines it. They are imported on first use
# (PEP 562), so that importing a submodule (the `snod` parser imports `cli`) costs only
# that submodule.
_EXPORTS = {
    "CDC2025": "grid",
    "MapSpec": "grid",
    "PointResult": "grid",
    "integrate_points": "grid",
    "read_map": "output",
    "write_map": "output",
    "BACKENDS": "run",
    "FrequencyMap": "run",
    "frequency_map": "run",
    "run_batch": "run",
}


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)


__all__ = [
    "BACKENDS",
    "CDC2025",
    "FrequencyMap",
    "MapSpec",
    "PointResult",
    "frequency_map",
    "integrate_points",
    "read_map",
    "run_batch",
    "write_map",
]
