"""The paper's figures as PNG files: `snod figures --out DIR` (`write_figures`).

Figs. 2-5 (the analysis) are here, computed from `snod_mujoco.model`; parameters are the named
sets FIG3, FIG4, FIG5 (see their docstrings for what the paper gives and what we chose) and
FIG2_D, FIG2_A, FIG2_KU below. Figs. 1 and 6 (robots among humans) come from MuJoCo runs, in
`snod_mujoco.encounter_figures`, imported only by `write_figures`, so that importing this module
loads neither MuJoCo nor matplotlib. matplotlib is an optional extra, imported inside the
functions (Agg backend); the rest of the package works without it.
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np

from snod_mujoco.errors import InputError
from snod_mujoco.model import (
    FIG3,
    FIG4,
    FIG5,
    PiecewiseConstant,
    SnodParams,
    fig3_input,
    fig3_trajectories,
    fig5_adjacency,
    simulate,
    snod_rhs,
)
from snod_mujoco.model import analysis as an

__all__ = ["fig2", "fig3", "fig4", "fig5", "write_figures"]

# Fig. 2 uses d = a = 1 (the paper does not say): u0* = 1, d^3 / (3a) = 1/3.
FIG2_D, FIG2_A = 1.0, 1.0
FIG2_KU = (0.1, 1.0 / 3.0, 0.6, 1.2)
_KIND_COLOUR = {"supercritical": "tab:blue", "quintic": "tab:gray", "subcritical": "tab:green"}
_EQ_STYLE = {  # marker, face colour: filled stable, open unstable, half-filled saddle-node
    "stable node": ("o", "k"),
    "stable focus": ("o", "k"),
    "unstable node": ("o", "w"),
    "unstable focus": ("o", "w"),
    "saddle": ("X", "k"),
    "saddle-node": ("o", "0.6"),
}


def _plt() -> Any:
    try:
        import matplotlib
    except ImportError as err:
        raise InputError(
            "matplotlib", "figures", "install the 'figures' extra: pip install -e '.[figures]'"
        ) from err
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3})
    return plt


def _branches(ax: Any, branches: list[an.Branch], colour: str, label: str | None) -> None:
    # One legend entry per curve family, on a stable (solid) piece when there is one.
    first = next((br for br in branches if br.stable), branches[0] if branches else None)
    for br in branches:
        ax.plot(
            br.u0, br.z, color=colour, ls="-" if br.stable else ":", lw=2,
            label=label if br is first else None,
        )  # fmt: skip


# --------------------------------------------------------------------------- Fig. 2
def fig2(path: pathlib.Path) -> pathlib.Path:
    """Paper Fig. 2: NOD bifurcation diagrams for several Ku (a), Prop. 1's p, q vs Ku (b)."""
    plt = _plt()
    d, a = FIG2_D, FIG2_A
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [1.2, 1]})
    greens = iter(["#7fc97f", "#1b7837"])
    for Ku in FIG2_KU:
        nod = SnodParams(d=d, Ku=Ku, Kus=0.0)
        kind = an.classify_pitchfork(nod, a=a)
        colour = next(greens) if kind == "subcritical" else _KIND_COLOUR[kind]
        brs = [br for br in an.bifurcation_branches((0.0, 2.0), nod, a=a) if br.z.any()]
        _branches(ax, brs, colour, f"$K_u$ = {Ku:.3g} ({kind})")
        for s in an.saddle_nodes(nod, a=a):
            if 0 <= s.u0 <= 2:
                ax.plot(s.u0, s.z, "o", color=colour, ms=5)
    u_star = an.critical_attention(d, a)
    ax.plot([0, u_star], [0, 0], "k-", lw=2, label="$z = 0$ stable / unstable")
    ax.plot([u_star, 2], [0, 0], "k:", lw=2)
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
    bx.plot(Ku, p, "k-", label="$p = K_u - d^3/(3a)$ (cubic)")
    bx.plot(Ku, q, "k--", label="$q = 2d^3/(15a) - K_u$ (quintic)")
    bx.axhline(0, color="k", lw=0.8)
    greens = iter(["#7fc97f", "#1b7837"])
    for k in FIG2_KU:
        kind = an.classify_pitchfork(SnodParams(d=d, Ku=k, Kus=0.0), a=a)
        bx.axvline(k, ls="--", color=next(greens) if kind == "subcritical" else _KIND_COLOUR[kind])
    bx.set(xlabel="$K_u$", ylabel="coefficient at $u_0 = u_0^*$")
    bx.set_title("(b) Prop. 1: sign of p sets the pitchfork type", fontsize=9)
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- Fig. 3
def fig3(path: pathlib.Path) -> pathlib.Path:
    """Paper Fig. 3: NOD with large and small Ku against S-NOD under a switching input (A),
    and the NOD bifurcation diagrams for the two Ku with the input's sign unfolding them (B)."""
    plt = _plt()
    p = FIG3
    b = fig3_input(p)
    tr = fig3_trajectories(p, record_every=10)
    fig = plt.figure(figsize=(12, 6.5))
    gs = fig.add_gridspec(3, 2, height_ratios=[3, 1, 0.01], width_ratios=[1.5, 1])
    ax = fig.add_subplot(gs[0, 0])
    names = [
        (f"NOD, $K_{{u1}}$ = {p.Ku_large:g}", "navy"),
        (f"NOD, $K_{{u2}}$ = {p.Ku_small:g}", "deepskyblue"),
        (f"S-NOD, $K_u$ = {p.Ku_large:g}, $K_{{u_s}}$ = {p.Kus:g}", "deeppink"),
    ]
    for i, (name, colour) in enumerate(names):
        ax.plot(tr.t, tr.z[i, :, 0], color=colour, lw=1.8, label=name)
    ax.axvline(p.t_switch, color="k", ls="--", lw=0.8)
    ax.set(ylabel="opinion $z$", xlim=(0, p.t_end))
    ax.set_title(
        f"(A) $(z, u_0)|_{{t=0}}$ = ({p.z0:g}, {p.u0:g}), d = {p.d:g}, a = {p.a:g}, "
        f"$\\tau_{{u_s}}/\\tau_z$ = {p.tau_us / p.tau_z:g}",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="lower left")
    bx = fig.add_subplot(gs[1, 0], sharex=ax)
    bx.step(tr.t, [float(b(t)) for t in tr.t], where="post", color="k")
    bx.set(xlabel="time t [s]", ylabel="input b")
    for j, (nod, colour, row) in enumerate(
        [(p.nod_large, "navy", tr.z[0, :, 0]), (p.nod_small, "deepskyblue", tr.z[1, :, 0])]
    ):
        Ku_j = nod.Ku
        cx = fig.add_subplot(gs[j, 1] if j == 0 else gs[1:, 1])
        for bb, ls_colour, lw in ((p.b_amp, colour, 4.0), (-p.b_amp, "darkorange", 2.0)):
            brs = an.bifurcation_branches((0.0, 1.6), nod, a=p.a, b=bb)
            _branches(cx, brs, ls_colour, f"b = {bb:+g} (t {'<' if bb > 0 else '>='} 100 s)")
            for line in cx.lines[-len(brs) :]:
                line.set_linewidth(lw)  # wide under narrow: both visible where they overlap
        before, after = row[tr.t < p.t_switch], row[tr.t >= p.t_switch]
        cx.plot([p.u0] * 2, [before[0], before[-1]], "k-", lw=3, alpha=0.35)
        cx.plot(p.u0, before[-1], "k^", ms=9, mfc="w", label="state at t = 100 s")
        cx.plot(p.u0, after[-1], "ks", ms=5, label=f"state at t = {p.t_end:g} s")
        cx.set(xlabel="$u_0$", ylabel="equilibrium z", xlim=(0, 1.6), ylim=(-1.1, 1.15))
        cx.set_title(f"(B) NOD, $K_u$ = {Ku_j:g}: stable solid, unstable dotted", fontsize=9)
        cx.legend(fontsize=7, loc="center right", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- Fig. 4
def _phase_plane(ax: Any, u0: float, b: float, traj: tuple[np.ndarray, np.ndarray]) -> None:
    p = FIG4
    us_lim, z_lim = (-0.3, 2.0), (-1.1, 1.1)
    us_g, z_g = np.meshgrid(np.linspace(*us_lim, 19), np.linspace(*z_lim, 19))
    dz, dus = snod_rhs(z_g, us_g, p.snod, A=p.a, u=u0, b=b)
    # Arrow directions only (dz/dt is ~10x dus/dt): normalised in axis units.
    sx, sy = dus / np.ptp(us_lim), dz / np.ptp(z_lim)
    norm = np.hypot(sx, sy) + 1e-12
    ax.quiver(us_g, z_g, sx / norm, sy / norm, color="0.7", angles="xy", scale=30, width=0.004)
    ax.plot(traj[1], traj[0], color="goldenrod", lw=0.8, alpha=0.8, label="noisy trajectory")
    zs = np.linspace(*z_lim, 400)
    ax.plot(an.us_nullcline(zs, p.snod), zs, color="tab:blue", lw=2, label="$u_s$-nullcline")
    label = "z-nullcline"
    for br in an.z_nullcline(u0, p.snod, a=p.a, b=b):
        ax.plot(br.u0, br.z, color="deeppink", lw=2, ls="-" if br.stable else ":", label=label)
        label = None
    seen = set()
    for e in an.snod_equilibria(p.snod, u0=u0, a=p.a, b=b):
        marker, face = _EQ_STYLE[e.kind]
        ax.plot(
            e.us, e.z, marker, mfc=face, mec="k", ms=9, zorder=5,
            label=None if e.kind in seen else e.kind,
        )  # fmt: skip
        seen.add(e.kind)
    ax.set(xlim=us_lim, ylim=z_lim, xlabel="slow regulator $u_s$", ylabel="opinion $z$")


def fig4(path: pathlib.Path, t_end: float = 300.0) -> pathlib.Path:
    """Paper Fig. 4: the four S-NOD phase portraits, a noisy trajectory above each."""
    plt = _plt()
    p = FIG4
    u0 = np.array([[pp[0]] for pp in p.panels])
    b = np.array([[pp[1]] for pp in p.panels])
    tr = simulate(
        t_end, 0.01, p.snod, z0=p.z0, us0=p.us0, A=p.a, u=u0, b=b, sigma=p.sigma, seed=5,
        record_every=10,
    )  # fmt: skip
    counts = tr.spike_counts()
    fig, axes = plt.subplots(2, 4, figsize=(17, 8), gridspec_kw={"height_ratios": [1, 2]})
    for k, (u0_k, b_k) in enumerate(p.panels):
        top, bot = axes[0, k], axes[1, k]
        top.plot(tr.t, tr.z[k, :, 0], color="deeppink", lw=0.8, label="z")
        top.plot(tr.t, tr.us[k, :, 0], color="tab:blue", lw=0.8, label="$u_s$")
        up, down = counts[k, 0]
        top.set_title(
            f"({'abcd'[k]}) $u_0$ = {u0_k:g}, b = {b_k:g}: {up} up, {down} down spikes",
            fontsize=10,
        )
        top.set(xlabel="time t [s]", ylim=(-1.1, 1.1 * max(1.0, tr.us[k].max())))
        top.legend(fontsize=8, loc="upper left", ncol=2)
        _phase_plane(bot, u0_k, b_k, (tr.z[k, :, 0], tr.us[k, :, 0]))
    handles: dict[str, Any] = {}
    for ax in axes[1]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=len(handles))
    fig.suptitle(
        f"S-NOD phase portraits: d = {p.d:g}, a = {p.a:g} ($u_0^*$ = {p.d / p.a:g}), "
        f"$K_u$ = {p.Ku:g}, $K_{{u_s}}$ = {p.Kus:g}, $\\tau_{{u_s}}/\\tau_z$ = "
        f"{p.tau_us / p.tau_z:g}, noise $\\sigma$ = {p.sigma:g}; "
        "nullcline solid = stable in z, dotted = unstable",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- Fig. 5
def fig5(path: pathlib.Path) -> pathlib.Path:
    """Paper Fig. 5: three agents, agreement (a_ik = +0.1) against disagreement (a_ik = -0.1)."""
    plt = _plt()
    q = FIG5
    b = PiecewiseConstant([0.0, q.t_on, q.t_off], [[0.0] * 3, [q.b1, 0, 0], [0.0] * 3])
    A = np.stack([fig5_adjacency(1.0), fig5_adjacency(-1.0)])
    tr = simulate(q.t_end, 0.01, q.snod, z0=np.array(q.z0), A=A, u=q.u0, b=b, record_every=5)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    colours = ["tab:red", "tab:green", "tab:purple"]
    for k, (ax, title) in enumerate(
        zip(axes, ["(a) $a_{ik}$ = +0.1", "(b) $a_{ik}$ = -0.1"], strict=True)
    ):
        ax.axvspan(q.t_on, q.t_off, color="gold", alpha=0.25, label=f"$b_1$ = {q.b1:g}")
        for i in range(3):
            ax.plot(tr.t, tr.z[k, :, i], color=colours[i], lw=[1.8, 4.0, 1.8][i],
                    ls=["-", "-", "--"][i], label=f"agent {i + 1}")  # fmt: skip
        ax.set(xlabel="time t [s]", title=title, xlim=(0, q.t_end))
        ax.legend(fontsize=8, loc="lower right")
    axes[0].set_ylabel("opinion $z_i$")
    fig.suptitle(
        f"Three-agent S-NOD: $a_{{ii}}$ = {q.a_self:g}, d = {q.d:g}, $K_u$ = {q.Ku:g}, "
        f"$K_{{u_s}}$ = {q.Kus:g}, $u_0$ = {q.u0:g}, $\\tau_{{u_s}}/\\tau_z$ = "
        f"{q.tau_us / q.tau_z:g}; input to agent 1 only (agents 2, 3 coincide by symmetry)",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def write_figures(out_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """Write the paper's Figs. 1-6 as fig1_*.png ... fig6_*.png into out_dir (created if
    needed); returns their paths, in figure order. Figs. 1 and 6 run MuJoCo (about 2 s)."""
    _plt()  # fail early, with the InputError, before creating anything
    from snod_mujoco import encounter_figures as enc  # MuJoCo, only when drawing

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [
        enc.fig1(out / "fig1_robot_vs_human.png").path,
        fig2(out / "fig2_bifurcation.png"),
        fig3(out / "fig3_nod_vs_snod.png"),
        fig4(out / "fig4_phase_portraits.png"),
        fig5(out / "fig5_three_agents.png"),
        enc.fig6(out / "fig6_robot_teams.png").path,
    ]
