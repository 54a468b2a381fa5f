"""The paper's robot figures, Fig. 1 (robot vs human) and Fig. 6 (robot teams), from MuJoCo runs.

Each figure runs shipped scenarios through the real closed loop (`sim.Episode`): robot paths and
opinions come from its `HistoryObserver` (the `RunResult`), human centres from MuJoCo's geom
positions at the same period ends (as the metrics take them), collisions from MuJoCo contacts.

- Fig. 1: `sharp_turn` under "nod" and "snod": (a) paths on the floor, (b) z(t).
- Fig. 6: `team_agree` and `team_disagree` under "snod": paths, (a) and (b), and the robots'
  z(t) in each run, (c) and (d).

Circles every `every` seconds, filled by time (one colour scale per figure), mark the same
instants on the floor and on the z plots; bars on the z plots are spike onsets, X collisions.
Every function returns an `EncounterFigure`: the runs and what each panel drew, read back from
its matplotlib artists, so tests check the picture against the runs it came from. matplotlib
is the optional extra `figures` (`paper.plotting`); this module imports MuJoCo (through `sim`).
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from snod_mujoco.paper.encounters import EncounterRun, closest_approach, encounter_run
from snod_mujoco.paper.plotting import pyplot

__all__ = ["EncounterFigure", "fig1", "fig6"]

_FIG1_COLOUR = {"nod": "tab:blue", "snod": "deeppink"}  # the paper's: NOD blue, S-NOD pink
_TEAM_COLOURS = ("tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown")
_HUMAN_STYLES = ("-", "--", ":", "-.")
_TEAM_SIGN = {"team_agree": " (agree, $a_{ik} > 0$)", "team_disagree": " (disagree, $a_{ik} < 0$)"}
_CMAP = "viridis"  # time circles: face colour = time, the same scale on every panel
_CIRCLE = {"cmap": _CMAP, "s": 42, "linewidths": 1.4}  # scatter style of the time circles
_CROSS = {"marker": "X", "color": "red", "mec": "k", "ms": 12, "zorder": 7, "ls": "none"}
_BAR = {"marker": "$|$", "color": "k", "ms": 12, "zorder": 6, "ls": "none"}  # spike onsets


@dataclass(frozen=True)
class EncounterFigure:
    """A written figure and what it drew.

    Attributes:
        path: the PNG.
        runs: the runs drawn; run k's artists carry "/k/" in their gid.
        circle_times: the times of the time circles [s], over all runs.
        panels: panel name -> artist gid -> the artist's data coordinates (n, 2), read back from
            matplotlib: lines "path/k/robot<i>", "path/k/human<j>", "z/k/robot<i>",
            "closest/k/robot<i>" (Fig. 1: the closest approach); markers "circles/k/...",
            "goal/k/robot<i>", "spikes/k/robot<i>", "collisions/k/robot<i>" (only if any).
    """

    path: pathlib.Path
    runs: tuple[EncounterRun, ...]
    circle_times: np.ndarray
    panels: dict[str, dict[str, np.ndarray]]


def _circle_index(run: EncounterRun, every: float) -> np.ndarray:
    """Periods ending at a multiple of `every` [s], up to one circle after the last robot
    reached its goal (the whole run if one never does)."""
    arrived = [r["time_to_goal"] for r in run.metrics["robots"]]
    t_stop = run.t[-1] if None in arrived else max(arrived) + every
    q = run.t / every
    return np.flatnonzero(np.isclose(q, np.round(q), rtol=0.0, atol=1e-9) & (run.t <= t_stop))


class _Drawn(NamedTuple):
    """One run on one panel: its index k in the figure's runs, robot colours and legend
    labels, and the periods that get a time circle."""

    k: int
    run: EncounterRun
    colours: Sequence[str]
    labels: Sequence[str]
    circles: np.ndarray


def _start_marker(path: np.ndarray) -> tuple[int, int, float]:
    """A triangle marker at a path's start, pointing where the path first goes."""
    moved = np.flatnonzero(np.hypot(*(path - path[0]).T) > 0.05)
    dx, dy = path[moved[0]] - path[0] if len(moved) else (1.0, 0.0)
    return (3, 0, math.degrees(math.atan2(dy, dx)) - 90.0)


def _time_labels(ax: Any, xy: np.ndarray, times: np.ndarray, colour: str, dy: float) -> None:
    """The time [s] beside each circle of one path, skipping circles where it stood still."""
    shown: list[np.ndarray] = []
    for p, t in zip(xy, times, strict=True):
        if all(np.hypot(*(p - q)) > 0.4 for q in shown):
            shown.append(p)
            ax.annotate(
                f"{t:g}", p, xytext=(4, dy), textcoords="offset points", fontsize=7, color=colour
            )


def _floor(ax: Any, items: Sequence[_Drawn], norm: Any, labels: bool, adjustable: str) -> None:
    """Paths (robots in their colours, humans black), starts, goals, time circles (with their
    times if `labels`), collisions; equal aspect, kept by changing `adjustable` ("box" or
    "datalim")."""
    drawn: list[np.ndarray] = []
    circle = {**_CIRCLE, "norm": norm}
    for k, run, colours, names, idx in items:
        for j in range(run.humans.shape[1]):
            hp = run.human_path(j)
            if any(np.array_equal(hp, h) for h in drawn):
                continue  # scripted humans: the same walk in every run, drawn once
            drawn.append(hp)
            name = f"human {j + 1}" if len(drawn) <= run.humans.shape[1] else None
            style = {"color": "k", "lw": 1.5, "ls": _HUMAN_STYLES[j % 4]}
            ax.plot(*hp.T, **style, gid=f"path/{k}/human{j}", label=name)
            ax.plot(*hp[0], color="k", marker=_start_marker(hp), ms=9, ls="none")
            c = {"c": run.t[idx], "edgecolors": "k", "zorder": 4, **circle}
            ax.scatter(*hp[idx + 1].T, **c, gid=f"circles/{k}/human{j}")
            if labels:
                _time_labels(ax, hp[idx + 1], run.t[idx], "k", 5)
        for i, (colour, name) in enumerate(zip(colours, names, strict=True)):
            p = run.path(i)
            ax.plot(*p.T, color=colour, lw=2.2, gid=f"path/{k}/robot{i}", label=name)
            ax.plot(*p[0], color=colour, marker=_start_marker(p), ms=10, mec="k", ls="none")
            c = {"c": run.t[idx], "edgecolors": colour, "zorder": 5, **circle}
            ax.scatter(*p[idx + 1].T, **c, gid=f"circles/{k}/robot{i}")
            if labels:
                _time_labels(ax, p[idx + 1], run.t[idx], colour, -11)
            goal = {"marker": "*", "color": colour, "mec": "k", "ms": 18, "zorder": 6}
            ax.plot(*run.goals[i], **goal, gid=f"goal/{k}/robot{i}")
            hits = [ev.position[:2] for ev in run.events if ev.robot == f"robot{i}"]
            if hits:
                ax.plot(*np.array(hits).T, **_CROSS, gid=f"collisions/{k}/robot{i}")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set(xlabel="x [m]", ylabel="y [m]")


def _opinions(ax: Any, item: _Drawn, norm: Any) -> None:
    """z(t) of every robot of one run, time circles, spike onsets (bars), collisions (X)."""
    k, run, colours, labels, idx = item
    for i, (colour, label) in enumerate(zip(colours, labels, strict=True)):
        ax.plot(run.t, run.z[:, i], color=colour, lw=1.8, gid=f"z/{k}/robot{i}", label=label)
        c = {"c": run.t[idx], "edgecolors": colour, "zorder": 5, "norm": norm, **_CIRCLE}
        ax.scatter(run.t[idx], run.z[idx, i], **c, gid=f"circles/{k}/robot{i}")
        # A spike's time is the end time of its period: the row of run.t that equals it.
        at = np.searchsorted(run.t, np.asarray(run.metrics["robots"][i]["spikes"]["times"]))
        ax.plot(run.t[at], run.z[at, i], **_BAR, gid=f"spikes/{k}/robot{i}")
        hits = [ev.time for ev in run.events if ev.robot == f"robot{i}"]
        if hits:  # at the end of the period in which the contact began
            at = np.minimum(np.searchsorted(run.t, hits), len(run.t) - 1)
            ax.plot(run.t[at], run.z[at, i], **_CROSS, gid=f"collisions/{k}/robot{i}")
    for sign in (1, -1):
        ax.axhline(sign * run.z_on, color="0.5", ls=":", lw=1)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel="time t [s]", ylabel="opinion z", xlim=(0, run.t[-1]), ylim=(-1.1, 1.1))


def _mark_closest(ax: Any, run: EncounterRun, k: int, colour: str) -> None:
    """A dashed segment between robot 0 and the human at their closest approach."""
    kk, j, _ = closest_approach(run, 0)
    seg = np.array([run.robots[kk, 0], run.humans[kk, j]])
    ax.plot(*seg.T, color=colour, ls="--", lw=1.4, gid=f"closest/{k}/robot0")


def _summary(run: EncounterRun) -> str:
    """'closest 0.94 m at 7.9 s (dashed), goal at 19.2 s, 0 collisions' for robot 0."""
    r = run.metrics["robots"][0]
    goal = "goal not reached" if r["time_to_goal"] is None else f"goal at {r['time_to_goal']:.1f} s"
    hits = sum(r["collisions"].values())
    kk, _, gap = closest_approach(run, 0)
    return f"closest {gap:.2f} m at {run.t[kk]:.1f} s (dashed), {goal}, {hits} collisions"


def _legend_extras(ax: Any, floor: bool, spikes: bool, collisions: bool) -> None:
    """Legend-only entries: start, goal, time circle (floor); spike onset; collision."""
    if floor:
        ax.plot([], [], "k^", ms=8, label="start (points where it goes)")
        ax.plot([], [], "*", color="0.6", mec="k", ms=14, label="goal")
        ax.plot([], [], "o", color="0.6", mec="k", label="time circle")
    if spikes:
        ax.plot([], [], **_BAR, label="spike onset")
    if collisions:
        ax.plot([], [], **_CROSS, label="collision")


class _Clock(NamedTuple):
    """The time circles of a figure: periods of each run, all their times [s], the period
    between circles [s] and the colour scale of time."""

    idx: list[np.ndarray]
    times: np.ndarray
    every: float
    norm: Any


def _clock(runs: Sequence[EncounterRun], every: float, plt: Any) -> _Clock:
    idx = [_circle_index(r, every) for r in runs]
    times = np.unique(np.concatenate([r.t[i] for r, i in zip(runs, idx, strict=True)]))
    return _Clock(idx, times, every, plt.Normalize(0.0, max(float(times.max(initial=0)), every)))


def _finish(
    plt: Any,
    fig: Any,
    path: pathlib.Path,
    runs: Sequence[EncounterRun],
    clock: _Clock,
    axes: dict[str, Any],
) -> EncounterFigure:
    """Colour bar, save, read the panels back."""
    mappable = plt.cm.ScalarMappable(norm=clock.norm, cmap=_CMAP)
    bar = fig.colorbar(mappable, ax=list(axes.values()), fraction=0.02, pad=0.01, aspect=40)
    bar.set_label(f"time of the circles t [s] (every {clock.every:g} s)")
    fig.savefig(path, dpi=130)
    plt.close(fig)
    panels = {
        name: {
            a.get_gid(): np.asarray(
                a.get_offsets() if hasattr(a, "get_offsets") else a.get_xydata(), float
            ).reshape(-1, 2)
            for a in (*ax.lines, *ax.collections)
            if a.get_gid()
        }
        for name, ax in axes.items()
    }
    return EncounterFigure(pathlib.Path(path), tuple(runs), clock.times, panels)


def fig1(
    path: str | pathlib.Path, runs: Sequence[EncounterRun] | None = None, every: float = 2.0
) -> EncounterFigure:
    """Paper Fig. 1: a robot under NOD and under S-NOD meets a human who turns sharply.

    (a) paths (NOD blue, S-NOD pink, the human black, the goal a star, each robot's closest
    approach dashed), time circles labelled with their time [s]; (b) z(t) of both robots with
    the same circles. runs: `encounter_run("sharp_turn", "nod")` and `(..., "snod")` unless
    given (any runs of one robot).
    """
    plt = pyplot()
    runs = tuple(runs or [encounter_run("sharp_turn", c) for c in ("nod", "snod")])
    clock = _clock(runs, every, plt)
    items = []
    for k, run in enumerate(runs):
        colour, label = _FIG1_COLOUR.get(run.controller, f"C{k}"), f"{run.label} robot"
        items.append(_Drawn(k, run, [colour], [f"{label}: {_summary(run)}"], clock.idx[k]))
    fig, (ax, bx) = plt.subplots(
        2, 1, figsize=(10, 9), height_ratios=[1.3, 1], layout="constrained"
    )
    _floor(ax, items, clock.norm, labels=True, adjustable="datalim")
    for item in items:
        _mark_closest(ax, item.run, item.k, item.colours[0])
        _opinions(bx, item._replace(labels=[f"{item.run.label} robot"]), clock.norm)
    hit = any(r.events for r in runs)
    _legend_extras(ax, floor=True, spikes=False, collisions=hit)
    _legend_extras(bx, floor=False, spikes=True, collisions=hit)
    ax.legend(fontsize=8, loc="best", framealpha=0.9)
    ax.set_title(f"(a) {runs[0].scenario}: paths on the floor", fontsize=10)
    bx.legend(fontsize=8, loc="best", framealpha=0.9)
    bx.set_title(
        f"(b) opinion z over time (dotted: spike threshold ±{runs[0].z_on:g}; bars: spike onsets)",
        fontsize=10,
    )
    return _finish(plt, fig, pathlib.Path(path), runs, clock, {"a": ax, "b": bx})


def fig6(
    path: str | pathlib.Path, runs: Sequence[EncounterRun] | None = None, every: float = 4.0
) -> EncounterFigure:
    """Paper Fig. 6: a team of S-NOD robots meets two oncoming humans.

    (a) run 0, `team_agree` (a_ik > 0), and (b) run 1, `team_disagree` (a_ik < 0): paths, one
    colour per robot, humans black (cropped to where the robots drive), goals as stars; z(t) of
    the robots beside each, (c) for run 0 and (d) for run 1 (panels "c", "d"). runs:
    `encounter_run("team_agree", "snod")` and `("team_disagree", "snod")` unless given.
    """
    plt = pyplot()
    runs = tuple(runs or [encounter_run(s, "snod") for s in ("team_agree", "team_disagree")])
    clock = _clock(runs, every, plt)
    # One floor region for all runs: where the robots drive and the humans start (the humans
    # walk on out of view); the floor column is as wide as that region's aspect asks.
    pts = np.vstack([np.vstack([r.human_start, r.goals, r.start, *r.robots]) for r in runs])
    lo, hi = pts.min(axis=0) - 1.0, pts.max(axis=0) + 1.0
    height = 6.6 / len(runs)  # [in] of one floor panel
    width = float(np.clip(height * (hi[0] - lo[0]) / (hi[1] - lo[1]) + 0.8, 4.5, 10.0))
    fig = plt.figure(figsize=(width + 7.5, 8), layout="constrained")
    gs = fig.add_gridspec(len(runs), 2, width_ratios=[width, 6.5])
    axes: dict[str, Any] = {}
    for k, run in enumerate(runs):
        n = run.z.shape[1]
        names = [f"robot {i + 1}" for i in range(n)]
        item = _Drawn(k, run, _TEAM_COLOURS[:n], names, clock.idx[k])
        ax = axes["ab"[k]] = fig.add_subplot(gs[k, 0])
        _floor(ax, [item], clock.norm, labels=False, adjustable="box")
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]))
        sign = _TEAM_SIGN.get(run.scenario, "")
        ax.set_title(f"({'ab'[k]}) {run.scenario}{sign}: {run.label} paths", fontsize=10)
        bx = axes["cd"[k]] = fig.add_subplot(gs[k, 1], sharex=axes.get("c"))
        _opinions(bx, item, clock.norm)
        bx.set_title(f"({'cd'[k]}) opinions z over time, {run.scenario}", fontsize=10)
    _legend_extras(axes["a"], floor=True, spikes=True, collisions=any(r.events for r in runs))
    handles, labels = axes["a"].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=9)
    return _finish(plt, fig, pathlib.Path(path), runs, clock, axes)
