"""The paper's figures as PNG files: `snod figures --out DIR` (`write_figures`).

Figs. 2-5 (the analysis) are here, computed from `snod_mujoco.model`; parameters are the named
sets FIG3, FIG4, FIG5 (see their docstrings for what the paper gives and what we chose) and
FIG2_D, FIG2_A, FIG2_KU below. Figs. 1 and 6 (robots among humans) come from MuJoCo runs, in
`paper.encounter_figures`, imported only by `write_figures`, so that importing this module
loads neither MuJoCo nor matplotlib. matplotlib is an optional extra, imported inside the
functions (Agg backend); the rest of the package works without it.

Each figure function returns an `AnalysisFigure`: the PNG's path and what each panel drew, read
back from matplotlib (artists by gid, limits, title, legend and where it sits) for the tests.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from snod_mujoco.model import FIG3, FIG4, FIG5, SnodParams, simulate, snod_rhs
from snod_mujoco.model import analysis as an
from snod_mujoco.model.paper import fig3_input, fig3_trajectories, fig5_adjacency, fig5_trajectories
from snod_mujoco.paper.plotting import pyplot

__all__ = ["AnalysisFigure", "Panel", "fig2", "fig3", "fig4", "fig5", "write_figures"]

# Fig. 2 uses d = a = 1 (the paper does not say): u0* = 1, d^3 / (3a) = 1/3.
FIG2_D, FIG2_A = 1.0, 1.0
FIG2_KU = (0.1, 1.0 / 3.0, 0.6, 1.2)
_KIND_COLOUR = {"supercritical": "tab:blue", "quintic": "tab:gray", "subcritical": "tab:green"}
_GREENS = ("#7fc97f", "#1b7837")  # the two subcritical Ku of Fig. 2, light then dark
_EQ_STYLE = {  # marker, face colour: filled stable, open unstable, half-filled saddle-node
    **dict.fromkeys(("stable node", "stable focus"), ("o", "k")), "saddle": ("X", "k"),
    **dict.fromkeys(("unstable node", "unstable focus"), ("o", "w")), "saddle-node": ("o", "0.6"),
}  # fmt: skip
CYCLE_COLOUR = "#ffd700"  # Fig. 4's cycles: yellow, as in the paper's caption
_AGENT_COLOURS = ("tab:red", "tab:green", "tab:purple")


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


def _panel(ax: Any, renderer: Any) -> Panel:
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


def _finish(plt: Any, fig: Any, path: pathlib.Path, axes: dict[str, Any], dpi: int,
            **results: Any) -> AnalysisFigure:  # fmt: skip
    """Save, read every named axes back, close."""
    fig.savefig(path, dpi=dpi)
    renderer = fig.canvas.get_renderer()
    panels = {name: _panel(ax, renderer) for name, ax in axes.items()}
    plt.close(fig)
    return AnalysisFigure(pathlib.Path(path), panels, results)


def _branches(
    ax: Any, branches: list[an.Branch], colour: str, label: str | None, gid: str, lw: float = 2
) -> None:
    # One legend entry per curve family, on a stable (solid) piece when there is one.
    first = next((br for br in branches if br.stable), branches[0] if branches else None)
    for j, br in enumerate(branches):
        ax.plot(
            br.u0, br.z, color=colour, ls="-" if br.stable else ":", lw=lw,
            label=label if br is first else None,
            gid=f"{gid}/{j}/{'stable' if br.stable else 'unstable'}",
        )  # fmt: skip


def _ku_colours(d: float, a: float) -> list[tuple[float, str, str]]:
    """(Ku, pitchfork kind, colour) for each Ku of Fig. 2: blue / gray / greens (paper)."""
    greens, out = iter(_GREENS), []
    for Ku in FIG2_KU:
        kind = an.classify_pitchfork(SnodParams(d=d, Ku=Ku, Kus=0.0), a=a)
        out.append((Ku, kind, next(greens) if kind == "subcritical" else _KIND_COLOUR[kind]))
    return out


# --------------------------------------------------------------------------- Fig. 2
def fig2(path: pathlib.Path) -> AnalysisFigure:
    """Paper Fig. 2: NOD bifurcation diagrams for several Ku (a), Prop. 1's p, q vs Ku (b),
    with a dashed vertical at each Ku of (a). Panels "a" (gids "branch/<k>/<j>/<stability>",
    "fold/<k>" for Ku number k, "neutral/...") and "b" ("p", "q", "Ku/<k>")."""
    plt = pyplot()
    d, a = FIG2_D, FIG2_A
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [1.2, 1]})
    for k, (Ku, kind, colour) in enumerate(_ku_colours(d, a)):
        nod = SnodParams(d=d, Ku=Ku, Kus=0.0)
        brs = [br for br in an.bifurcation_branches((0.0, 2.0), nod, a=a) if br.z.any()]
        _branches(ax, brs, colour, f"$K_u$ = {Ku:.3g} ({kind})", f"branch/{k}")
        folds = [(s.u0, s.z) for s in an.saddle_nodes(nod, a=a) if 0 <= s.u0 <= 2]
        if folds:
            ax.plot(*np.array(folds).T, "o", color=colour, ms=5, gid=f"fold/{k}")
    u_star = an.critical_attention(d, a)
    ax.plot([0, u_star], [0, 0], "k-", lw=2, label="$z = 0$ stable / unstable",
            gid="neutral/stable")  # fmt: skip
    ax.plot([u_star, 2], [0, 0], "k:", lw=2, gid="neutral/unstable")
    ax.plot(u_star, 0, "ko", ms=6)
    ax.annotate("$(u_0^*, 0)$", (u_star, 0), (u_star + 0.05, -0.15))
    ax.set(xlabel="basal attention $u_0$", ylabel="equilibrium opinion $z$", xlim=(0, 2))
    ax.set_title(f"(a) NOD bifurcation diagrams, d = {d:g}, a = {a:g} (solid stable, dotted "
                 "unstable)", fontsize=9)  # fmt: skip
    ax.legend(fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 0.1))

    Ku = np.linspace(0.0, 1.4, 200)
    p, q = an.pq_coefficients(Ku, d=d, a=a)
    bx.plot(Ku, p, "k-", label="$p = K_u - d^3/(3a)$ (cubic)", gid="p")
    bx.plot(Ku, q, "k--", label="$q = 2d^3/(15a) - K_u$ (quintic)", gid="q")
    bx.axhline(0, color="k", lw=0.8)
    for k, (Ku_k, kind, colour) in enumerate(_ku_colours(d, a)):
        bx.axvline(Ku_k, ls="--", color=colour, label=f"$K_u$ = {Ku_k:.3g} of (a) ({kind})",
                   gid=f"Ku/{k}")  # fmt: skip
    bx.set(xlabel="$K_u$", ylabel="coefficient at $u_0 = u_0^*$", xlim=(0, 1.4))
    bx.set_title("(b) Prop. 1: sign of p sets the pitchfork type", fontsize=9)
    bx.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    return _finish(plt, fig, path, {"a": ax, "b": bx}, 130)


# --------------------------------------------------------------------------- Fig. 3
def fig3(path: pathlib.Path) -> AnalysisFigure:
    """Paper Fig. 3: NOD with large and small Ku against S-NOD under a switching input (A,
    with the input below it: "A_input"), and the NOD bifurcation diagrams for the two Ku with
    the input's sign unfolding them (B: "B1" for Ku1, "B2" for Ku2; gids "branch/<+|->/..",
    "state/switch", "state/end"). results: "trajectory" (`fig3_trajectories`)."""
    plt = pyplot()
    p = FIG3
    b = fig3_input(p)
    tr = fig3_trajectories(p, record_every=10)
    fig = plt.figure(figsize=(13, 6.5))
    outer = fig.add_gridspec(1, 2, width_ratios=[1.45, 1], wspace=0.18)
    left = outer[0].subgridspec(2, 1, height_ratios=[3, 1], hspace=0.08)
    right = outer[1].subgridspec(2, 1, hspace=0.45)
    ax = fig.add_subplot(left[0])
    runs = [("nod_large", f"NOD, $K_{{u1}}$ = {p.Ku_large:g}", "navy"),
            ("nod_small", f"NOD, $K_{{u2}}$ = {p.Ku_small:g}", "deepskyblue"),
            ("snod", f"S-NOD, $K_u$ = {p.Ku_large:g}, $K_{{u_s}}$ = {p.Kus:g}",
             "deeppink")]  # fmt: skip
    for i, (key, name, colour) in enumerate(runs):
        ax.plot(tr.t, tr.z[i, :, 0], color=colour, lw=1.8, label=name, gid=f"z/{key}")
    ax.axvline(p.t_switch, color="k", ls="--", lw=0.8)
    ax.set(ylabel="opinion $z$", xlim=(0, p.t_end), ylim=(-1.1, 1.1))
    ax.tick_params(labelbottom=False)
    ratio = p.tau_us / p.tau_z
    ax.set_title(f"(A) NOD and S-NOD, $(z, u_0)|_{{t=0}}$ = ({p.z0:g}, {p.u0:g}), d = {p.d:g}, "
                 f"a = {p.a:g}, $\\tau_{{u_s}}/\\tau_z$ = {ratio:g}", fontsize=9)  # fmt: skip
    ax.legend(fontsize=8, loc="lower left")
    bx = fig.add_subplot(left[1], sharex=ax)
    bx.step(tr.t, [float(b(t)) for t in tr.t], where="post", color="k", gid="b")
    bx.set(xlabel="time t [s]", ylabel="input b", ylim=(-1.6 * p.b_amp, 1.6 * p.b_amp))
    axes = {"A": ax, "A_input": bx}
    for j, (nod, colour) in enumerate([(p.nod_large, "navy"), (p.nod_small, "deepskyblue")]):
        cx = fig.add_subplot(right[j])
        for bb, c, lw, sign in ((p.b_amp, colour, 4.0, "+"), (-p.b_amp, "darkorange", 2.0, "-")):
            brs = an.bifurcation_branches((0.0, 1.6), nod, a=p.a, b=bb)
            when = f"t {'<' if bb > 0 else '>='} {p.t_switch:g} s"
            # wide under narrow: both visible where they overlap
            _branches(cx, brs, c, f"b = {bb:+g} ({when})", f"branch/{sign}", lw=lw)
        row = tr.z[j, :, 0]
        before, after = row[tr.t < p.t_switch], row[tr.t >= p.t_switch]
        cx.plot([p.u0] * 2, [before[0], before[-1]], "k-", lw=3, alpha=0.35, gid="path")
        cx.plot(p.u0, before[-1], "k^", ms=9, mfc="w", label=f"state at t = {p.t_switch:g} s",
                gid="state/switch")  # fmt: skip
        cx.plot(p.u0, after[-1], "ks", ms=5, label=f"state at t = {p.t_end:g} s", gid="state/end")
        cx.set(xlabel="$u_0$", ylabel="equilibrium z", xlim=(0, 1.6), ylim=(-1.1, 1.15))
        head = "(B) NOD bifurcation diagrams, " if j == 0 else ""  # one (B) for both
        cx.set_title(f"{head}$K_{{u{j + 1}}}$ = {nod.Ku:g}: stable solid, unstable dotted",
                     fontsize=9)  # fmt: skip
        cx.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
        axes[f"B{j + 1}"] = cx
    fig.subplots_adjust(left=0.06, right=0.83, top=0.94, bottom=0.09)
    return _finish(plt, fig, path, axes, 130, trajectory=tr)


# --------------------------------------------------------------------------- Fig. 4
def _limits(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[float, float]:
    """us axis [min, max] holding every (z, us) curve with a margin, at least (-0.3, 2.0)."""
    hi = max([2.0, *(float(us.max()) for _, us in curves)])
    lo = min([-0.3, *(float(us.min()) for _, us in curves)])
    return lo, float(np.ceil(1.06 * hi * 10.0) / 10.0)


def _phase_plane(ax: Any, u0: float, b: float, traj: tuple, cycles: list[tuple]) -> None:
    """One Fig. 4 phase plane; traj and each cycle are (z, us) arrays."""
    p = FIG4
    us_lim, z_lim = _limits([traj, *cycles]), (-1.1, 1.1)
    us_g, z_g = np.meshgrid(np.linspace(*us_lim, 19), np.linspace(*z_lim, 19))
    dz, dus = snod_rhs(z_g, us_g, p.snod, A=p.a, u=u0, b=b)
    # Arrow directions only (dz/dt is ~10x dus/dt): normalised in axis units.
    sx, sy = dus / np.ptp(us_lim), dz / np.ptp(z_lim)
    norm = np.hypot(sx, sy) + 1e-12
    ax.quiver(us_g, z_g, sx / norm, sy / norm, color="0.75", angles="xy", scale=30, width=0.004)
    label = "deterministic: homoclinic loops (b), limit cycles (c), (d)"
    for j, (z, us) in enumerate(cycles):
        ax.plot(us, z, color=CYCLE_COLOUR, lw=5, solid_capstyle="round", zorder=2,
                label=label if j == 0 else None, gid=f"cycle/{j}")  # fmt: skip
    ax.plot(traj[1], traj[0], color="0.25", lw=0.6, alpha=0.7, label="noisy trajectory",
            gid="trajectory", zorder=3)  # fmt: skip
    zs = np.linspace(*z_lim, 400)
    ax.plot(an.us_nullcline(zs, p.snod), zs, color="tab:blue", lw=2, label="$u_s$-nullcline",
            gid="us_nullcline", zorder=4)  # fmt: skip
    for j, br in enumerate(an.z_nullcline(u0, p.snod, a=p.a, b=b)):
        ax.plot(br.u0, br.z, color="deeppink", lw=2, ls="-" if br.stable else ":", zorder=4,
                label="z-nullcline" if j == 0 else None, gid=f"z_nullcline/{j}")  # fmt: skip
    seen = set()
    for j, e in enumerate(an.snod_equilibria(p.snod, u0=u0, a=p.a, b=b)):
        marker, face = _EQ_STYLE[e.kind]
        ax.plot(e.us, e.z, marker, mfc=face, mec="k", ms=9, zorder=5, gid=f"eq/{j}",
                label=None if e.kind in seen else e.kind)  # fmt: skip
        seen.add(e.kind)
    ax.set(xlim=us_lim, ylim=z_lim, xlabel="slow regulator $u_s$", ylabel="opinion $z$")


def fig4(path: pathlib.Path, t_end: float = 300.0) -> AnalysisFigure:
    """Paper Fig. 4: the four S-NOD phase portraits (panels "a".."d": gids "cycle/<j>" the
    yellow cycles, "trajectory", "us_nullcline", "z_nullcline/<j>", "eq/<j>") under a noisy
    trajectory each ("a_t".."d_t": "z", "us"). The yellow curves are deterministic:
    `cycles.fig4_cycles` -- (b) the two saddle-node homoclinic loops, (c) the two limit
    cycles, (d) the one limit cycle. results: "trajectory", "cycles" (panel index -> orbits),
    "spike_counts" ((4, 1, 2): up, down per panel)."""
    from snod_mujoco.model.cycles import fig4_cycles  # scipy.integrate: only when drawing

    plt = pyplot()
    p = FIG4
    u0, b = np.array(p.panels, dtype=float).T[:, :, None]  # (4, 1) each: one row per panel
    tr = simulate(t_end, 0.01, p.snod, z0=p.z0, us0=p.us0, A=p.a, u=u0, b=b, sigma=p.sigma,
                  seed=5, record_every=10)  # fmt: skip
    cycles = fig4_cycles(p)
    counts = tr.spike_counts()
    fig, axes = plt.subplots(2, 4, figsize=(18, 8), gridspec_kw={"height_ratios": [1, 2]})
    named: dict[str, Any] = {}
    for k, (u0_k, b_k) in enumerate(p.panels):
        top, bot = axes[0, k], axes[1, k]
        top.plot(tr.t, tr.z[k, :, 0], color="deeppink", lw=0.8, label="z", gid="z")
        top.plot(tr.t, tr.us[k, :, 0], color="tab:blue", lw=0.8, label="$u_s$", gid="us")
        up, down = counts[k, 0]
        top.set_title(f"({'abcd'[k]}) $u_0$ = {u0_k:g}, b = {b_k:g}: {up} up, {down} down "
                      "spikes", fontsize=10)  # fmt: skip
        top.set(xlabel="time t [s]", xlim=(0, t_end), ylim=(-1.1, 1.1 * max(1.0, tr.us[k].max())))
        top.legend(fontsize=8, loc="upper left", ncol=2)
        curves = [(c.z, c.us) for c in cycles.get(k, ())]
        _phase_plane(bot, u0_k, b_k, (tr.z[k, :, 0], tr.us[k, :, 0]), curves)
        period = getattr(cycles.get(k, (None,))[0], "period", None)
        none = "saddle-node homoclinic loops (infinite period)" if k in cycles else "no cycle"
        bot.set_title(none if period is None else f"limit cycle period {period:.1f} s", fontsize=9)
        named[f"{'abcd'[k]}_t"], named["abcd"[k]] = top, bot
    handles: dict[str, Any] = {}
    for ax in axes[1]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=len(handles))
    fig.suptitle(
        f"S-NOD phase portraits: d = {p.d:g}, a = {p.a:g} ($u_0^*$ = {p.d / p.a:g}), "
        f"$K_u$ = {p.Ku:g}, $K_{{u_s}}$ = {p.Kus:g}, $\\tau_{{u_s}}/\\tau_z$ = "
        f"{p.tau_us / p.tau_z:g}, noise $\\sigma$ = {p.sigma:g}; "
        "nullcline solid = stable in z, dotted = unstable; yellow: deterministic cycles",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _finish(plt, fig, path, named, 110, trajectory=tr, cycles=cycles, spike_counts=counts)


# --------------------------------------------------------------------------- Fig. 5
def _network(ax: Any, A: np.ndarray) -> None:
    """The three-agent graph: agent k -> agent i for every a_ik != 0 (i != k), weight beside
    the arrow; gids "node/<i>", "edge/<i><-<k>" (agents numbered from 1)."""
    pos = np.array([[0.0, 0.5], [1.0, 1.0], [1.0, 0.0]])
    for i in range(3):
        for k in range(3):
            if i != k and A[i, k] != 0.0:
                ax.annotate("", pos[i], pos[k], gid=f"edge/{i + 1}<-{k + 1}",
                            arrowprops={"arrowstyle": "-|>", "lw": 1.5, "shrinkA": 11,
                                        "shrinkB": 11, "color": "k"})  # fmt: skip
                mid = 0.5 * (pos[i] + pos[k])
                out = mid - pos.mean(axis=0)  # label outside the triangle, off the arrow
                ax.text(*(mid + 0.17 * out / np.hypot(*out)), f"{A[i, k]:+g}", fontsize=7,
                        ha="center", va="center")  # fmt: skip
    for i, (x, y) in enumerate(pos):
        ax.scatter([x], [y], s=260, color=_AGENT_COLOURS[i], zorder=3, gid=f"node/{i + 1}")
        ax.text(x, y, str(i + 1), color="w", ha="center", va="center", fontsize=9, zorder=4)
    ax.set(xlim=(-0.3, 1.5), ylim=(-0.35, 1.35), xticks=[], yticks=[], aspect="equal")
    ax.grid(False)


def fig5(path: pathlib.Path) -> AnalysisFigure:
    """Paper Fig. 5: three agents on the loop-free network (inset, "net_a" / "net_b"),
    agreement a_ik = +0.1 ("a") against disagreement a_ik = -0.1 ("b"); input b_1 to agent 1
    on [t_on, t_off]. Gids "z/<i>" (opinions), "spikes/<i>" (spike onsets, t and z there).
    results: "trajectory" (`fig5_trajectories`), "spikes" (per network, per agent)."""
    plt = pyplot()
    q = FIG5
    tr = fig5_trajectories(q, record_every=2)
    spikes = tr.spikes()
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6), sharey=True)
    named: dict[str, Any] = {}
    for k, (ax, sign) in enumerate(zip(axes, (1.0, -1.0), strict=True)):
        ax.axvspan(q.t_on, q.t_off, color="gold", alpha=0.25, label=f"$b_1$ = {q.b1:g}")
        for i in range(3):
            ax.plot(tr.t, tr.z[k, :, i], color=_AGENT_COLOURS[i], lw=1.6, label=f"agent {i + 1}",
                    gid=f"z/{i + 1}")  # fmt: skip
            at = np.searchsorted(tr.t, spikes[k][i].times)
            ax.plot(tr.t[at], tr.z[k, at, i], "o", ls="none", ms=6,
                    mec="k", color=_AGENT_COLOURS[i], gid=f"spikes/{i + 1}")  # fmt: skip
        n = ", ".join(f"{s.up}↑ {s.down}↓" for s in spikes[k])
        ax.set(xlabel="time t [s]", xlim=(0, q.t_end), ylim=(-1.15, 1.15))
        ax.set_title(f"({'ab'[k]}) $a_{{ik}}$ = {sign * q.a_other:+g}; spikes (agents 1, 2, 3): "
                     f"{n}", fontsize=9)  # fmt: skip
        ax.legend(fontsize=8, loc="lower left", ncol=2)
        inset = ax.inset_axes((0.80, 0.03, 0.19, 0.34))
        _network(inset, fig5_adjacency(sign, "loop_free", q))
        named["ab"[k]], named[f"net_{'ab'[k]}"] = ax, inset
    axes[0].set_ylabel("opinion $z_i$")
    fig.suptitle(
        f"Three-agent S-NOD on a loop-free network: $a_{{ii}}$ = {q.a_self:g}, d = {q.d:g}, "
        f"$K_u$ = {q.Ku:g}, $K_{{u_s}}$ = {q.Kus:g}, $u_0$ = {q.u0:g}, $\\tau_z$ = {q.tau_z:g} s, "
        f"$\\tau_{{u_s}}/\\tau_z$ = {q.tau_us / q.tau_z:g}; input $b_1$ to agent 1 only",
        fontsize=10,
    )
    fig.tight_layout()
    return _finish(plt, fig, path, named, 130, trajectory=tr, spikes=spikes)


def write_figures(out_dir: str | pathlib.Path, progress: Any = None) -> list[pathlib.Path]:
    """Figs. 1-6 as fig1_*.png ... fig6_*.png, then the CDC-2025 map (100 x 100 points) as
    freqmap_cdc2025.png, in out_dir (created); the paths. Calls `progress(done, total)`."""
    pyplot()  # fail early, with the InputError, before creating anything
    from snod_mujoco.io.outputs import write_files  # each file atomic; the folder checked first
    from snod_mujoco.paper import encounter_figures as enc  # MuJoCo, only when drawing
    from snod_mujoco.paper.map_figure import cdc2025_figure  # the map's own figure

    jobs = [(enc.fig1, "fig1_robot_vs_human"), (fig2, "fig2_bifurcation"),
            (fig3, "fig3_nod_vs_snod"), (fig4, "fig4_phase_portraits"), (fig5, "fig5_three_agents"),
            (enc.fig6, "fig6_robot_teams"), (cdc2025_figure, "freqmap_cdc2025")]  # fmt: skip
    return write_files(out_dir, [(draw, f"{name}.png") for draw, name in jobs], progress)
