"""How each time-series view of a recording is drawn: its y range and its legend's corner,
chosen from the recorded series once the run is over (the blueprint is written at the end).

- The clearance plot shows 0 to 3 m (below 0 too, for an overlap): the minima that matter are
  about 1 m, and with the viewer's automatic range a human walking away drew the axis to 35 m
  and flattened them. Above 3 m no metric or zone cares (`world.contacts`: 1.2 m personal zone).
- Only the top view of each column (z, clearance) has a legend: a robot has one colour in every
  panel, and in the shorter views a legend of three robots is half the plot's height.
- A legend goes in the corner where it covers the fewest samples of the plotted series (the end
  of a run, where the robots have parked, is usually flat). If every corner would cover some,
  the y range gets room for the legend above or below the data, so that no curve is hidden.

The legend's size is estimated from the default layout (`layout.blueprint`): one row of about
LEGEND_ROW_PX pixels per robot in a view ROW_PX pixels high per row share, about LEGEND_WIDTH of
the plot wide.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

CLEARANCE_TOP = 3.0  # [m] the clearance plot's upper end
CORNERS = ("RightTop", "RightBottom", "LeftTop", "LeftBottom")  # the order ties are broken in
LEGEND_WIDTH = 0.32  # legend width / plot width
LEGEND_ROW_PX = 20.0  # [px] one legend entry
LEGEND_PAD_PX = 14.0  # [px] the legend's frame
ROW_PX = 58.0  # [px] plot height per row share in the default layout (1600 x 1000 window)
AUTO_MARGIN = 0.05  # the viewer's own margin around the data, each side, as a share of the span
COVERED = 0.005  # share of the samples a legend may cover before the range makes room for it


class PlotStyle(NamedTuple):
    """A time-series view's y range (None: the viewer's own) and legend corner (`CORNERS`;
    None: no legend)."""

    y_range: tuple[float, float] | None
    legend: str | None


def plot_style(
    t: np.ndarray,
    y: np.ndarray,
    entries: int,
    row_share: float,
    *,
    clearance: bool = False,
    legend: bool = True,
) -> PlotStyle:
    """The style of a view plotting the series y (K, S) over times t (K,) [s], `row_share` row
    shares high, with a legend of `entries` entries (`legend`: shown at all); `clearance`: the
    clearance plot's range."""
    t = np.asarray(t, dtype=float).reshape(-1)
    y = np.asarray(y, dtype=float).reshape(len(t), -1)
    ok = np.isfinite(y)
    if not ok.any() or len(t) < 2:
        corner = CORNERS[0] if legend else None
        return PlotStyle((0.0, CLEARANCE_TOP) if clearance else None, corner)
    tt, yy = np.broadcast_to(t[:, None], y.shape)[ok], y[ok]
    if clearance:  # the minima read; an overlap (negative) stays in view
        lo, hi = min(0.0, float(yy.min()) - 0.1), max(CLEARANCE_TOP, float(yy.min()) + 1.0)
        fixed = True
    else:
        lo, hi = float(yy.min()), float(yy.max())
        if hi - lo < 1e-9:  # a constant: the viewer centres it in a unit span
            lo, hi = lo - 0.5, hi + 0.5
        pad = AUTO_MARGIN * (hi - lo)
        lo, hi = lo - pad, hi + pad
        fixed = False
    if not legend:
        return PlotStyle((lo, hi) if fixed else None, None)
    height = min((entries * LEGEND_ROW_PX + LEGEND_PAD_PX) / (ROW_PX * row_share), 0.9)
    t0, t1 = float(t[0]), float(t[-1])
    counts = [_covered(tt, yy, corner, t0, t1, lo, hi, height) for corner in CORNERS]
    best = int(np.argmin(counts))
    corner = CORNERS[best]
    if counts[best] <= COVERED * yy.size:
        return PlotStyle((lo, hi) if fixed else None, corner)
    # Room for the legend beyond the data, on the side of the best corner: the legend's height
    # is its share of the new span.
    span = (hi - lo) / (1.0 - height)
    if corner.endswith("Top"):
        return PlotStyle((lo, lo + span), corner)
    return PlotStyle((hi - span, hi), corner)


def _covered(
    t: np.ndarray,
    y: np.ndarray,
    corner: str,
    t0: float,
    t1: float,
    lo: float,
    hi: float,
    height: float,
) -> int:
    """Samples (t, y) under a legend `height` (share of the plot) high in `corner`."""
    width = LEGEND_WIDTH * (t1 - t0)
    in_t = t >= t1 - width if corner.startswith("Right") else t <= t0 + width
    band = height * (hi - lo)
    in_y = (y >= hi - band) & (y <= hi) if corner.endswith("Top") else (y <= lo + band) & (y >= lo)
    return int(np.count_nonzero(in_t & in_y))
