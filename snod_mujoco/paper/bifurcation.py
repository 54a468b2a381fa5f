"""Paper Figs. 2 and 3: the pitchfork of one agent's opinion for four Ku (Fig. 2), and NOD
against S-NOD when the input switches (Fig. 3), computed from `snod_mujoco.model`.

Fig. 2 uses FIG2_D, FIG2_A, FIG2_KU below; Fig. 3 the named set FIG3 (its docstring says what the
paper gives and what we chose).
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np

from snod_mujoco.model import FIG3, SnodParams
from snod_mujoco.model import analysis as an
from snod_mujoco.model.paper import fig3_input, fig3_trajectories
from snod_mujoco.paper.panels import AnalysisFigure, finish
from snod_mujoco.paper.plotting import pyplot

# Fig. 2 uses d = a = 1 (the paper does not say): u0* = 1, d^3 / (3a) = 1/3.
FIG2_D, FIG2_A = 1.0, 1.0
FIG2_KU = (0.1, 1.0 / 3.0, 0.6, 1.2)
_KIND_COLOUR = {"supercritical": "tab:blue", "quintic": "tab:gray", "subcritical": "tab:green"}
_GREENS = ("#7fc97f", "#1b7837")  # the two subcritical Ku of Fig. 2, light then dark


def _branches(
    ax: Any, branches: list[an.Branch], colour: str, label: str | None, gid: str, lw: float = 2
) -> None:
    # One legend entry per curve family, on a stable (solid) piece when there is one.
    first = next((br for br in branches if br.stable), branches[0] if branches else None)
    for j, br in enumerate(branches):
        ax.plot(
            br.u0,
            br.z,
            color=colour,
            ls="-" if br.stable else ":",
            lw=lw,
            label=label if br is first else None,
            gid=f"{gid}/{j}/{'stable' if br.stable else 'unstable'}",
        )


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
    ax.plot(
        [0, u_star], [0, 0], "k-", lw=2, label="$z = 0$ stable / unstable", gid="neutral/stable"
    )
    ax.plot([u_star, 2], [0, 0], "k:", lw=2, gid="neutral/unstable")
    ax.plot(u_star, 0, "ko", ms=6)
    ax.annotate("$(u_0^*, 0)$", (u_star, 0), (u_star + 0.05, -0.15))
    ax.set(xlabel="basal attention $u_0$", ylabel="equilibrium opinion $z$", xlim=(0, 2))
    ax.set_title(
        f"(a) NOD bifurcation diagrams, d = {d:g}, a = {a:g} (solid stable, dotted unstable)",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 0.1))

    Ku = np.linspace(0.0, 1.4, 200)
    p, q = an.pq_coefficients(Ku, d=d, a=a)
    bx.plot(Ku, p, "k-", label="$p = K_u - d^3/(3a)$ (cubic)", gid="p")
    bx.plot(Ku, q, "k--", label="$q = 2d^3/(15a) - K_u$ (quintic)", gid="q")
    bx.axhline(0, color="k", lw=0.8)
    for k, (Ku_k, kind, colour) in enumerate(_ku_colours(d, a)):
        bx.axvline(
            Ku_k, ls="--", color=colour, label=f"$K_u$ = {Ku_k:.3g} of (a) ({kind})", gid=f"Ku/{k}"
        )
    bx.set(xlabel="$K_u$", ylabel="coefficient at $u_0 = u_0^*$", xlim=(0, 1.4))
    bx.set_title("(b) Prop. 1: sign of p sets the pitchfork type", fontsize=9)
    bx.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    return finish(plt, fig, path, {"a": ax, "b": bx}, 130)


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
    runs = [
        ("nod_large", f"NOD, $K_{{u1}}$ = {p.Ku_large:g}", "navy"),
        ("nod_small", f"NOD, $K_{{u2}}$ = {p.Ku_small:g}", "deepskyblue"),
        ("snod", f"S-NOD, $K_u$ = {p.Ku_large:g}, $K_{{u_s}}$ = {p.Kus:g}", "deeppink"),
    ]
    for i, (key, name, colour) in enumerate(runs):
        ax.plot(tr.t, tr.z[i, :, 0], color=colour, lw=1.8, label=name, gid=f"z/{key}")
    ax.axvline(p.t_switch, color="k", ls="--", lw=0.8)
    ax.set(ylabel="opinion $z$", xlim=(0, p.t_end), ylim=(-1.1, 1.1))
    ax.tick_params(labelbottom=False)
    ratio = p.tau_us / p.tau_z
    ax.set_title(
        f"(A) NOD and S-NOD, $(z, u_0)|_{{t=0}}$ = ({p.z0:g}, {p.u0:g}), d = {p.d:g}, "
        f"a = {p.a:g}, $\\tau_{{u_s}}/\\tau_z$ = {ratio:g}",
        fontsize=9,
    )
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
        cx.plot(
            p.u0,
            before[-1],
            "k^",
            ms=9,
            mfc="w",
            label=f"state at t = {p.t_switch:g} s",
            gid="state/switch",
        )
        cx.plot(p.u0, after[-1], "ks", ms=5, label=f"state at t = {p.t_end:g} s", gid="state/end")
        cx.set(xlabel="$u_0$", ylabel="equilibrium z", xlim=(0, 1.6), ylim=(-1.1, 1.15))
        head = "(B) NOD bifurcation diagrams, " if j == 0 else ""  # one (B) for both
        cx.set_title(
            f"{head}$K_{{u{j + 1}}}$ = {nod.Ku:g}: stable solid, unstable dotted", fontsize=9
        )
        cx.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
        axes[f"B{j + 1}"] = cx
    fig.subplots_adjust(left=0.06, right=0.83, top=0.94, bottom=0.09)
    return finish(plt, fig, path, axes, 130, trajectory=tr)
