"""A campaign's figures (matplotlib, the optional extra `figures`), from its summary groups.

- `success_collisions.png`: horizontal bars, one pair per variant (campaign order, top down):
  success and human-collision rate, with 95 % Wilson intervals. Variant names read
  horizontally; a name longer than `LABEL_CHARS` is shortened in the middle (the summary has it
  whole), so no name can squeeze the axes away; so is a campaign name in the titles, which
  would be cut off at both edges.
- `ku_sweep.png`: the NOD variants against their `Ku` (x, logarithmic: the sweeps roughly
  double Ku), two panels sharing x: the rate of human-collision and of unsuccessful episodes
  (top), the median time to goal of the successful episodes (bottom; how many there were under
  each Ku), and one S-NOD reference (the campaign's first S-NOD variant: in the shipped
  campaigns the default, `snod`; not one per ablation) as a dashed line with its 95 % interval
  as a band, in the colour of each metric: the paper's trade-off, a large Ku decides fast but
  locks in (it collides with a human who turns into the chosen side), a small Ku stays flexible
  but is slow.

`figures(groups, title)` draws them (name -> `matplotlib.figure.Figure`); `summary.write_summary`
saves them together with the summary. Figures are drawn on `Figure` objects, never through
pyplot, so no global backend is set and nothing stays open. Error bars never go negative: an
interval that misses its own value (it should not) is drawn as reaching the value.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from snod_mujoco.core.errors import InputError
from snod_mujoco.paper.plotting import figure
from snod_mujoco.scenario.controller_tables import LEGACY_FIELDS

SUCCESS, COLLISION, FAILURE, TIME = "#2a9d8f", "#d1495b", "#8d6a9f", "#3d5a80"
SUCCESS_COLLISIONS, KU_SWEEP = "success_collisions.png", "ku_sweep.png"
FIGURES = (SUCCESS_COLLISIONS, KU_SWEEP)  # every file name `figures` may return
DPI = 130
LABEL_CHARS = 36  # longest variant label drawn whole [characters]
_BAR = 0.38  # height of one bar, one variant taking 1 [axis units]


def unavailable() -> str | None:
    """Why no figure can be drawn (matplotlib is not installed), or None."""
    try:
        figure()
    except InputError as err:
        return err.what
    return None


def _errors(stats: Sequence[dict[str, float]], key: str) -> tuple[list, list[list[float]]]:
    """Values and asymmetric error bars of rate (`key="rate"`) or median stats: 0 where a bound
    or the value is not finite, and never negative (matplotlib refuses negative bars)."""
    values = [s[key] for s in stats]
    low, high = [], []
    for v, s in zip(values, stats, strict=True):
        low.append(max(0.0, v - s["lo"]) if math.isfinite(v - s["lo"]) else 0.0)
        high.append(max(0.0, s["hi"] - v) if math.isfinite(s["hi"] - v) else 0.0)
    return values, [low, high]


def _short(text: str) -> str:
    """`text`, or its start and end around an ellipsis when longer than `LABEL_CHARS`."""
    if len(text) <= LABEL_CHARS:
        return text
    head = (LABEL_CHARS - 1) // 2
    return f"{text[:head]}…{text[len(text) - (LABEL_CHARS - 1 - head) :]}"


def _label(group: dict[str, Any], families: set[str]) -> str:
    name = f"{group['family']}/{group['variant']}" if len(families) > 1 else group["variant"]
    return _short(name)


def _episodes(groups: Sequence[dict[str, Any]]) -> str:
    ns = sorted({g["n"] for g in groups})
    count = f"{ns[0]}" if len(ns) == 1 else f"{ns[0]}-{ns[-1]}"
    return f"{count} episodes per variant"


def success_collisions(groups: Sequence[dict[str, Any]], title: str) -> Any:
    """Horizontal bars: success and human-collision rate per variant, Wilson error bars."""
    families = {g["family"] for g in groups}
    labels = [_label(g, families) for g in groups]
    longest = max((len(s) for s in labels), default=0)
    # Height: a row per variant; width: the plot plus the labels (about 0.075 in a character).
    fig = figure(figsize=(5.5 + 0.075 * longest, 1.8 + 0.36 * len(groups)))
    ax = fig.add_subplot()
    y = range(len(groups))
    for offset, key, colour, name in (
        (-_BAR / 2, "success", SUCCESS, "success"),
        (_BAR / 2, "collision_human", COLLISION, "human collision (>= 1)"),
    ):
        values, err = _errors([g[key] for g in groups], "rate")
        ax.barh(
            [i + offset for i in y],
            [100 * v if math.isfinite(v) else 0.0 for v in values],
            _BAR,
            color=colour,
            label=name,
            xerr=[[100 * e for e in side] for side in err],
            capsize=2.5,
            error_kw={"elinewidth": 1},
        )
    ax.set_yticks(list(y), labels)
    ax.set_ylim(len(groups) - 0.5, -0.5)  # the campaign's first variant on top
    ax.set_xlabel("episodes [%]")
    ax.set_xlim(0, 102)  # room for the error bar of a 100 % bar
    ax.grid(axis="x", alpha=0.3)
    ax.set_axisbelow(True)
    fig.suptitle(
        f"{title}: success and human collisions\n({_episodes(groups)}, 95% Wilson)", wrap=True
    )
    # Outside the axes, under the x label: it covers no bar at any rate.
    fig.legend(loc="outside lower center", ncols=2, frameon=False)
    return fig


def _failure(rate: dict[str, float]) -> dict[str, float]:
    """The complement of a success rate (1 - p, interval mirrored)."""
    return {**rate, "rate": 1 - rate["rate"], "lo": 1 - rate["hi"], "hi": 1 - rate["lo"]}


def _reference(ax: Any, stats: dict[str, float], key: str, colour: str, scale: float) -> None:
    """S-NOD's value as a dashed line across the axes, its interval as a band behind it."""
    value = scale * stats[key]
    if not math.isfinite(value):
        return
    ax.axhline(value, color=colour, ls="--", lw=1.2, zorder=1)
    lo, hi = scale * stats["lo"], scale * stats["hi"]
    if math.isfinite(lo) and math.isfinite(hi):
        ax.axhspan(lo, hi, color=colour, alpha=0.13, lw=0, zorder=0)


def nod_ku(params: dict[str, Any]) -> float | None:
    """NOD's Ku in a row's `controller_params` (every component's parameters, NOD's own under
    `controllers.nod`); rows made before the components owned their parameters hold the old
    flat bag, with Ku under its legacy name (`scenario.controller_tables.LEGACY_FIELDS`)."""
    own = params.get("controllers", {}).get("nod")
    if own is not None:
        return own.get("Ku")
    old = next((k for k, target in LEGACY_FIELDS.items() if target == ("nod", "Ku")), None)
    return params.get(old) if old else None


def ku_sweep(groups: Sequence[dict[str, Any]], title: str) -> Any | None:
    """NOD's Ku sweep against S-NOD (see the module docstring); None without NOD variants."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    swept = [(nod_ku(g["controller_params"]), g) for g in groups if g["controller"] == "nod"]
    nod = [g for ku, g in sorted(swept, key=lambda p: p[0] or 0.0) if ku is not None]
    if not nod:
        return None
    snod = next((g for g in groups if g["controller"] == "snod"), None)
    fig = figure(figsize=(6.4, 6.0))
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[1.25, 1])
    ku = [nod_ku(g["controller_params"]) for g in nod]
    handles = []
    for stats, colour, marker, name in (
        ([g["collision_human"] for g in nod], COLLISION, "o", "human collision (>= 1)"),
        ([_failure(g["success"]) for g in nod], FAILURE, "v", "not successful"),
    ):
        rates, err = _errors(stats, "rate")
        handles.append(
            top.errorbar(
                ku,
                [100 * r for r in rates],
                color=colour,
                marker=marker,
                yerr=[[100 * e for e in s] for s in err],
                capsize=3,
                label=f"NOD: {name}",
            )
        )
    times, err = _errors([g["time_to_goal"] for g in nod], "median")
    handles.append(
        bottom.errorbar(
            ku, times, yerr=err, color=TIME, marker="s", capsize=3, label="NOD: median time to goal"
        )
    )
    if snod is not None:
        _reference(top, snod["collision_human"], "rate", COLLISION, 100)
        _reference(top, _failure(snod["success"]), "rate", FAILURE, 100)
        _reference(bottom, snod["time_to_goal"], "median", TIME, 1)
        handles.append(
            (Patch(color="0.5", alpha=0.25, lw=0), Line2D([], [], color="0.35", ls="--", lw=1.2))
        )
    if all(k > 0 for k in ku):
        bottom.set_xscale("log")
    # Each Ku's tick says how many successful episodes its median is of: below the axis, so it
    # overlaps no point, no bar and no neighbour (the Ku are spread on the log axis).
    bottom.set_xticks(
        ku, [f"{k:g}\nn={g['time_to_goal']['n']}" for k, g in zip(ku, nod, strict=True)]
    )
    bottom.minorticks_off()
    bottom.set_xlabel("NOD Ku  (n: successful episodes, the bottom panel's median)")
    top.set_ylabel("episodes [%]")
    top.set_ylim(-3, 103)
    bottom.set_ylabel("median time to goal [s]\n(successful episodes)")
    if not any(math.isfinite(t) for t in times):
        bottom.text(
            0.5,
            0.5,
            "no successful NOD episode",
            transform=bottom.transAxes,
            ha="center",
            va="center",
            color=TIME,
        )
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        ax.margins(x=0.08)
    reference = f"S-NOD ({_short(snod['variant'])})" if snod is not None else "no S-NOD variant"
    fig.suptitle(
        f"{title}: NOD Ku sweep vs {reference}\n(95% Wilson / bootstrap intervals)", wrap=True
    )
    labels = [h.get_label() for h in handles[:3]]
    if snod is not None:
        labels.append(f"{reference}: dashed line, 95% band, in the metric's colour")
    cols = 2 if max(map(len, labels)) <= 64 else 1  # long names: one entry a line
    fig.legend(handles, labels, loc="outside lower center", ncols=cols, frameon=False, fontsize=8)
    return fig


def figures(groups: Sequence[dict[str, Any]], title: str) -> dict[str, Any]:
    """The campaign's figures, file name (of `FIGURES`) -> `Figure`: `success_collisions.png`
    always, `ku_sweep.png` when there are NOD variants. InputError (field "figures") without
    matplotlib."""
    title = _short(title)  # a long file stem would run off both edges of the figure
    drawn = {SUCCESS_COLLISIONS: success_collisions(groups, title)}
    sweep = ku_sweep(groups, title)
    if sweep is not None:
        drawn[KU_SWEEP] = sweep
    return drawn
