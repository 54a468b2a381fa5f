"""What an analysis figure drew, read back from matplotlib for the tests: `Panel` (one axes:
artists by gid, styles, limits, title, legend and where it sits) and `AnalysisFigure` (the PNG's
path, its panels, and what was computed to draw it); `finish` saves a figure and reads it back.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Panel:
    """What one axes drew. data: artist gid -> its data coordinates (n, 2), (x, y); styles:
    gid -> (colour as '#rrggbb', line width [pt]); xlim, ylim: the axis limits; title; legend:
    its labels; legend_box: (x0, y0, x1, y1) of the legend in data coordinates (None if none)."""

    data: dict[str, np.ndarray]
    styles: dict[str, tuple[str, float]]
    xlim: tuple[float, float]
    ylim: tuple[float, float]
    title: str
    legend: tuple[str, ...]
    legend_box: tuple[float, float, float, float] | None


@dataclass(frozen=True)
class AnalysisFigure:
    """A written figure: path (the PNG), panels (name -> Panel), results (what was computed
    to draw it: trajectories, cycles, spikes; keys documented by each figure function)."""

    path: pathlib.Path
    panels: dict[str, Panel]
    results: dict[str, Any] = field(default_factory=dict)


def read_panel(ax: Any, renderer: Any) -> Panel:
    from matplotlib.colors import to_hex

    data, styles = {}, {}
    for a in (*ax.lines, *ax.collections, *ax.texts):
        gid = a.get_gid()
        if not gid:
            continue
        if hasattr(a, "get_xydata"):
            xy = a.get_xydata()
            styles[gid] = (to_hex(a.get_color()), float(a.get_linewidth()))
        elif hasattr(a, "get_offsets"):
            xy = a.get_offsets()
        else:  # an annotation (network edge): from its tail to its head
            xy = [a.xyann, a.xy]
        data[gid] = np.asarray(xy, float).reshape(-1, 2)
    leg, box = ax.get_legend(), None
    if leg is not None:
        ext = leg.get_window_extent(renderer).transformed(ax.transData.inverted())
        box = (float(ext.x0), float(ext.y0), float(ext.x1), float(ext.y1))
    labels = tuple(t.get_text() for t in leg.get_texts()) if leg is not None else ()
    limits = (tuple(ax.get_xlim()), tuple(ax.get_ylim()))
    return Panel(data, styles, *limits, ax.get_title(), labels, box)


def finish(
    plt: Any, fig: Any, path: pathlib.Path, axes: dict[str, Any], dpi: int, **results: Any
) -> AnalysisFigure:
    """Save, read every named axes back, close."""
    fig.savefig(path, dpi=dpi)
    renderer = fig.canvas.get_renderer()
    panels = {name: read_panel(ax, renderer) for name, ax in axes.items()}
    plt.close(fig)
    return AnalysisFigure(pathlib.Path(path), panels, results)
