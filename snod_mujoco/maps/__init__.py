"""Two-parameter maps of single-agent S-NOD: spike frequency over a (u0, b) grid.

    from snod_mujoco.maps import MapSpec, frequency_map, write_map, plot_map
    fmap = frequency_map(MapSpec(n_u0=500, n_b=500), workers=2)   # the CDC-2025 map
    write_map(fmap, "runs/maps/freqmap.parquet"); plot_map(fmap, "runs/maps/freqmap.png")

`grid` (the spec and the batched RK4 kernel), `run` (local processes or Ray, progress),
`output` (Parquet, figure), `cli` (`snod map`). The analytic threshold b*(u0) that the map is
checked against is `snod_mujoco.model.threshold`. Imports numpy only; pyarrow, matplotlib and
ray when used.
"""

from snod_mujoco.maps.grid import CDC2025, MapSpec, PointResult, integrate_points
from snod_mujoco.maps.output import plot_map, read_map, write_map
from snod_mujoco.maps.run import BACKENDS, FrequencyMap, frequency_map, run_batch

__all__ = [
    "BACKENDS",
    "CDC2025",
    "FrequencyMap",
    "MapSpec",
    "PointResult",
    "frequency_map",
    "integrate_points",
    "plot_map",
    "read_map",
    "run_batch",
    "write_map",
]
