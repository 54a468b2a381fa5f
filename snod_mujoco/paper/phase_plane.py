"""Paper Figs. 4 and 5: S-NOD's phase portraits with their cycles (Fig. 4, the set FIG4), and
three coupled agents on a network (Fig. 5, the set FIG5), computed from `snod_mujoco.model`.
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np

from snod_mujoco.model import FIG4, FIG5, simulate, snod_rhs
from snod_mujoco.model import analysis as an
from snod_mujoco.model.paper import fig5_adjacency, fig5_trajectories
from snod_mujoco.paper.panels import AnalysisFigure, finish
from snod_mujoco.paper.plotting import pyplot

_EQ_STYLE = {  # marker, face colour: filled stable, open unstable, half-filled saddle-node
    **dict.fromkeys(("stable node", "stable focus"), ("o", "k")),
    "saddle": ("X", "k"),
    **dict.fromkeys(("unstable node", "unstable focus"), ("o", "w")),
    "saddle-node": ("o", "0.6"),
}
CYCLE_COLOUR = "#ffd700"  # Fig. 4's cycles: yellow, as in the paper's caption
_AGENT_COLOURS = ("tab:red", "tab:green", "tab:purple")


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
        ax.plot(
            us,
            z,
            color=CYCLE_COLOUR,
            lw=5,
            solid_capstyle="round",
            zorder=2,
            label=label if j == 0 else None,
            gid=f"cycle/{j}",
        )
    ax.plot(
        traj[1],
        traj[0],
        color="0.25",
        lw=0.6,
        alpha=0.7,
        label="noisy trajectory",
        gid="trajectory",
        zorder=3,
    )
    zs = np.linspace(*z_lim, 400)
    ax.plot(
        an.us_nullcline(zs, p.snod),
        zs,
        color="tab:blue",
        lw=2,
        label="$u_s$-nullcline",
        gid="us_nullcline",
        zorder=4,
    )
    for j, br in enumerate(an.z_nullcline(u0, p.snod, a=p.a, b=b)):
        ax.plot(
            br.u0,
            br.z,
            color="deeppink",
            lw=2,
            ls="-" if br.stable else ":",
            zorder=4,
            label="z-nullcline" if j == 0 else None,
            gid=f"z_nullcline/{j}",
        )
    seen = set()
    for j, e in enumerate(an.snod_equilibria(p.snod, u0=u0, a=p.a, b=b)):
        marker, face = _EQ_STYLE[e.kind]
        ax.plot(
            e.us,
            e.z,
            marker,
            mfc=face,
            mec="k",
            ms=9,
            zorder=5,
            gid=f"eq/{j}",
            label=None if e.kind in seen else e.kind,
        )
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
    tr = simulate(
        t_end,
        0.01,
        p.snod,
        z0=p.z0,
        us0=p.us0,
        A=p.a,
        u=u0,
        b=b,
        sigma=p.sigma,
        seed=5,
        record_every=10,
    )
    cycles = fig4_cycles(p)
    counts = tr.spike_counts()
    fig, axes = plt.subplots(2, 4, figsize=(18, 8), gridspec_kw={"height_ratios": [1, 2]})
    named: dict[str, Any] = {}
    for k, (u0_k, b_k) in enumerate(p.panels):
        top, bot = axes[0, k], axes[1, k]
        top.plot(tr.t, tr.z[k, :, 0], color="deeppink", lw=0.8, label="z", gid="z")
        top.plot(tr.t, tr.us[k, :, 0], color="tab:blue", lw=0.8, label="$u_s$", gid="us")
        up, down = counts[k, 0]
        top.set_title(
            f"({'abcd'[k]}) $u_0$ = {u0_k:g}, b = {b_k:g}: {up} up, {down} down spikes", fontsize=10
        )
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
    return finish(plt, fig, path, named, 110, trajectory=tr, cycles=cycles, spike_counts=counts)


# --------------------------------------------------------------------------- Fig. 5
def _network(ax: Any, A: np.ndarray) -> None:
    """The three-agent graph: agent k -> agent i for every a_ik != 0 (i != k), weight beside
    the arrow; gids "node/<i>", "edge/<i><-<k>" (agents numbered from 1)."""
    pos = np.array([[0.0, 0.5], [1.0, 1.0], [1.0, 0.0]])
    for i in range(3):
        for k in range(3):
            if i != k and A[i, k] != 0.0:
                ax.annotate(
                    "",
                    pos[i],
                    pos[k],
                    gid=f"edge/{i + 1}<-{k + 1}",
                    arrowprops={
                        "arrowstyle": "-|>",
                        "lw": 1.5,
                        "shrinkA": 11,
                        "shrinkB": 11,
                        "color": "k",
                    },
                )
                mid = 0.5 * (pos[i] + pos[k])
                out = mid - pos.mean(axis=0)  # label outside the triangle, off the arrow
                ax.text(
                    *(mid + 0.17 * out / np.hypot(*out)),
                    f"{A[i, k]:+g}",
                    fontsize=7,
                    ha="center",
                    va="center",
                )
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
            ax.plot(
                tr.t,
                tr.z[k, :, i],
                color=_AGENT_COLOURS[i],
                lw=1.6,
                label=f"agent {i + 1}",
                gid=f"z/{i + 1}",
            )
            at = np.searchsorted(tr.t, spikes[k][i].times)
            ax.plot(
                tr.t[at],
                tr.z[k, at, i],
                "o",
                ls="none",
                ms=6,
                mec="k",
                color=_AGENT_COLOURS[i],
                gid=f"spikes/{i + 1}",
            )
        n = ", ".join(f"{s.up}↑ {s.down}↓" for s in spikes[k])
        ax.set(xlabel="time t [s]", xlim=(0, q.t_end), ylim=(-1.15, 1.15))
        ax.set_title(
            f"({'ab'[k]}) $a_{{ik}}$ = {sign * q.a_other:+g}; spikes (agents 1, 2, 3): {n}",
            fontsize=9,
        )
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
    return finish(plt, fig, path, named, 130, trajectory=tr, spikes=spikes)
