"""A campaign's figures (matplotlib, the optional extra `figures`), from its summary groups.

- `success_collisions.png`: success and human-collision rate of every variant, with 95 % Wilson
  intervals.
- `ku_sweep.png`: the NOD variants against their `nod_Ku` (x): human-collision rate (left axis)
  and median time to goal of the successful episodes (right axis), the S-NOD variants as
  horizontal reference lines: the paper's trade-off, a large Ku decides fast but locks in (it
  collides with a human who turns into the chosen side), a small Ku stays flexible but is slow.

Figures are drawn on `matplotlib.figure.Figure` objects, never through pyplot, so no global
backend is set and nothing stays open.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from snod_mujoco.errors import InputError, install_hint
from snod_mujoco.outputs import atomic_path

SUCCESS, COLLISION, FAILURE, TIME = "#2a9d8f", "#d1495b", "#8d6a9f", "#3d5a80"
REFERENCE_STYLES = ("--", ":", "-.", (0, (5, 1, 1, 1)))


def _figure(**kwargs: Any) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError as err:
        raise InputError(
            "matplotlib", "figures", f"install the 'figures' extra: {install_hint('figures')}"
        ) from err
    return Figure(layout="constrained", **kwargs)


def _errors(stats: Sequence[dict[str, float]], key: str) -> tuple[list, list[list[float]]]:
    """Values and asymmetric error bars (nan-safe) of rate (`key="rate"`) or median stats."""
    values = [s[key] for s in stats]
    low = [
        v - s["lo"] if math.isfinite(s["lo"]) else 0.0 for v, s in zip(values, stats, strict=True)
    ]
    high = [
        s["hi"] - v if math.isfinite(s["hi"]) else 0.0 for v, s in zip(values, stats, strict=True)
    ]
    return values, [low, high]


def _label(group: dict[str, Any], families: set[str]) -> str:
    return f"{group['family']}/{group['variant']}" if len(families) > 1 else group["variant"]


def success_collisions(groups: Sequence[dict[str, Any]], path: Path, title: str) -> Path:
    """Grouped bars: success and human-collision rate per variant, Wilson error bars."""
    families = {g["family"] for g in groups}
    fig = _figure(figsize=(max(5.0, 0.9 * len(groups) + 2), 3.8))
    ax = fig.add_subplot()
    x = range(len(groups))
    width = 0.38
    for offset, key, colour, name in (
        (-width / 2, "success", SUCCESS, "success"),
        (width / 2, "collision_human", COLLISION, "human collision (>= 1)"),
    ):
        stats = [g[key] for g in groups]
        values, err = _errors(stats, "rate")
        values = [100 * v if math.isfinite(v) else 0.0 for v in values]
        err = [[100 * e for e in side] for side in err]
        ax.bar(
            [i + offset for i in x],
            values,
            width,
            color=colour,
            label=name,
            yerr=err,
            capsize=3,
            error_kw={"elinewidth": 1},
        )
    ax.set_xticks(list(x), [_label(g, families) for g in groups], rotation=30, ha="right")
    ax.set_ylabel("episodes [%]")
    ax.set_ylim(0, 105)
    ax.grid(axis="y", alpha=0.3)
    n = max((g["n"] for g in groups), default=0)
    ax.set_title(f"{title}: success and human collisions ({n} episodes per variant, 95% Wilson)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.32), ncols=2, frameon=False)
    with atomic_path(path) as tmp:  # a whole file or none
        fig.savefig(tmp, dpi=130)
    return path


def _failure(rate: dict[str, float]) -> dict[str, float]:
    """The complement of a success rate (1 - p, interval mirrored)."""
    return {**rate, "rate": 1 - rate["rate"], "lo": 1 - rate["hi"], "hi": 1 - rate["lo"]}


def _distinct(groups: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Groups with distinct effective controller parameters (first of equals kept): e.g. a
    variant `snod_Kus6` that repeats the default S-NOD as a control adds no reference line."""
    seen, out = [], []
    for g in groups:
        if g["controller_params"] not in seen:
            seen.append(g["controller_params"])
            out.append(g)
    return out


def ku_sweep(groups: Sequence[dict[str, Any]], path: Path, title: str) -> Path | None:
    """NOD's Ku sweep against S-NOD (see the module docstring); None without NOD variants.

    Left axis: the rate of episodes with a human collision and of unsuccessful ones (a collision
    or the goal not reached: a locked opinion); right axis: the median time to goal of the
    successful episodes, each point labelled with how many there were."""
    nod = sorted(
        (g for g in groups if g["controller"] == "nod" and "nod_Ku" in g["controller_params"]),
        key=lambda g: g["controller_params"]["nod_Ku"],
    )
    if not nod:
        return None
    snod = _distinct([g for g in groups if g["controller"] == "snod"])
    fig = _figure(figsize=(6.8, 4.8))
    left = fig.add_subplot()
    right = left.twinx()
    ku = [g["controller_params"]["nod_Ku"] for g in nod]
    for stats, colour, marker, name in (
        ([g["collision_human"] for g in nod], COLLISION, "o", "human collision"),
        ([_failure(g["success"]) for g in nod], FAILURE, "v", "not successful"),
    ):
        rates, err = _errors(stats, "rate")
        left.errorbar(ku, [100 * r for r in rates], yerr=[[100 * e for e in s] for s in err],
                      color=colour, marker=marker, capsize=3, label=f"NOD: {name}")  # fmt: skip
    times, err = _errors([g["time_to_goal"] for g in nod], "median")
    right.errorbar(ku, times, yerr=err, color=TIME, marker="s", capsize=3,
                   label="NOD: median time to goal")  # fmt: skip
    for k, t, g in zip(ku, times, nod, strict=True):
        if math.isfinite(t):
            right.annotate(f"n={g['time_to_goal']['n']}", (k, t), textcoords="offset points",
                           xytext=(6, 4), fontsize=7, color=TIME)  # fmt: skip
    for g, style in zip(snod, itertools.cycle(REFERENCE_STYLES)):
        name = f"S-NOD ({g['variant']})" if len(snod) > 1 else "S-NOD"
        for ax, value, colour, what in (
            (left, 100 * g["collision_human"]["rate"], COLLISION, "human collision"),
            (left, 100 * (1 - g["success"]["rate"]), FAILURE, "not successful"),
            (right, g["time_to_goal"]["median"], TIME, "median time to goal"),
        ):
            if math.isfinite(value):
                ax.axhline(value, color=colour, ls=style, lw=1.1, label=f"{name}: {what}")
    left.set_xlabel("NOD Ku")
    left.set_ylabel("episodes [%]")
    right.set_ylabel("median time to goal, successful episodes [s]", color=TIME)
    left.set_ylim(-2, 102)
    left.grid(alpha=0.3)
    left.set_title(f"{title}: NOD Ku sweep vs S-NOD\n(95% Wilson / bootstrap intervals)")
    left.margins(x=0.1)
    handles = [h for ax in (left, right) for h in ax.get_legend_handles_labels()[0]]
    handles.sort(key=lambda h: not h.get_label().startswith("NOD"))  # NOD first, stable
    fig.legend(handles=handles, loc="outside lower center", ncols=2, frameon=False, fontsize=8)
    with atomic_path(path) as tmp:  # a whole file or none
        fig.savefig(tmp, dpi=130)
    return path


def write_plots(
    folder: str | os.PathLike, groups: Sequence[dict[str, Any]], title: str
) -> list[Path]:
    """Write the campaign's figures into `folder`; returns the paths written."""
    _figure()  # fail early, with the InputError, before writing anything
    folder = Path(folder)
    paths = [success_collisions(groups, folder / "success_collisions.png", title)]
    sweep = ku_sweep(groups, folder / "ku_sweep.png", title)
    return paths + ([sweep] if sweep else [])
