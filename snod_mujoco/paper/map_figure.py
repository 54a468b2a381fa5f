"""The figure of a frequency map: the spike frequency over (u0, b) with the analytic threshold
b*(u0) over it (`plot_map`, for `snod map`), and the CDC-2025 map for `snod figures`
(`cdc2025_figure`). matplotlib through `paper.plotting`, imported on use.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from snod_mujoco.core.provenance import provenance, versions_line
from snod_mujoco.io.outputs import atomic_path
from snod_mujoco.maps.grid import MapSpec
from snod_mujoco.maps.run import FrequencyMap, frequency_map
from snod_mujoco.model.threshold import onset_threshold
from snod_mujoco.paper.plotting import pyplot

__all__ = ["cdc2025_figure", "plot_map"]


def plot_map(fmap: FrequencyMap, path: str | os.PathLike) -> Path:
    """The frequency [1/s] over (u0, b) with the analytic b*(u0) over it: solid black where the
    onset is a Hopf bifurcation, grey at a saddle-node (SNIC), dotted where b* = 0 (no stable
    rest at b = 0). Writes a PNG at `path`; needs matplotlib (the `figures` extra)."""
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
