"""Tests of snod_mujoco.model.analysis against the paper's Lemma 1, Prop. 1, Prop. 2 and
Fig. 4, each checked numerically through the model's own right-hand side (model.snod_rhs);
of model.cycles (Fig. 4's limit cycles and homoclinic loops) against independent integration;
and of the Fig. 5 experiment's claims (loop-free network, (anti-)synchronized spiking)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from snod_mujoco.model import FIG3, FIG4, FIG5, SnodParams, simulate, snod_rhs
from snod_mujoco.model.analysis import (
    bifurcation_branches,
    classify_pitchfork,
    critical_attention,
    critical_Ku,
    lemma1_coefficients,
    pq_coefficients,
    saddle_nodes,
    snod_equilibria,
    snod_jacobian,
    z_nullcline,
)
from snod_mujoco.model.cycles import fig4_cycles, limit_cycle
from snod_mujoco.model.paper import fig5_adjacency, fig5_trajectories

DA = [(1.0, 2.0), (1.0, 1.0), (0.5, 1.5), (2.0, 0.7)]  # (d, a) pairs


def P(d, Ku, tau_z=1.0):
    """NOD parameters (Kus = 0)."""
    return SnodParams(d=d, Ku=Ku, Kus=0.0, tau_z=tau_z)


def nod(z, u0, *, a, d, Ku, b=0.0, tau_z=1.0):
    """NOD eq. (2) through snod_rhs (Kus = 0, us = 0)."""
    z = np.asarray(z, dtype=float)
    return snod_rhs(z, np.zeros_like(z), P(d, Ku, tau_z), A=a, u=u0, b=b)[0]


def odd_taylor_fit(f, r=0.05, degree=13, m=80):
    """Odd Taylor coefficients c1, c3, ... of f at 0 by least squares on Chebyshev nodes of
    [-r, r] in the scaled variable x = z / r (well conditioned). Truncation ~ c15 r^15."""
    x = np.cos(np.pi * (np.arange(m) + 0.5) / m)
    powers = np.arange(1, degree + 1, 2)
    c, *_ = np.linalg.lstsq(x[:, None] ** powers, f(r * x), rcond=None)
    return c / r**powers


# --------------------------------------------------------------------------- Lemma 1
@pytest.mark.parametrize("d, a", DA)
@pytest.mark.parametrize(
    "u0_rel, Ku_rel, tau_z", [(0.5, 0.4, 1.0), (1.0, 3.0, 0.3), (1.3, 1.0, 2.0)]
)
def test_lemma1_taylor_coefficients_match_numerical_derivatives(d, a, u0_rel, Ku_rel, tau_z):
    u0, Ku = u0_rel * d / a, Ku_rel * critical_Ku(d, a)
    want = lemma1_coefficients(u0, P(d, Ku, tau_z), a=a)
    got = odd_taylor_fit(lambda z: nod(z, u0, a=a, d=d, Ku=Ku, tau_z=tau_z))[:3]
    scale = max(abs(c) for c in want)
    # The fit's error is rounding (1e-16 / r^5 ~ 3e-10 relative on c5) plus truncation.
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7 * scale)


@pytest.mark.parametrize("d, a", DA)
def test_neutral_state_stable_exactly_below_u0_star(d, a):
    u_star = critical_attention(d, a)
    assert u_star == d / a
    for rel in (0.9, 0.999, 1.001, 1.1):
        u0 = rel * u_star
        h = 1e-6
        slope = (nod(h, u0, a=a, d=d, Ku=1.0) - nod(-h, u0, a=a, d=d, Ku=1.0)) / (2 * h)
        assert (slope < 0) == (u0 < u_star)
        assert np.sign(lemma1_coefficients(u0, P(d, 1.0), a=a)[0]) == np.sign(slope)
    # And in time: a 1e-4 perturbation decays below u0*, grows above it (rate |c1| = 0.1 d).
    tr = simulate(60.0, 0.05, P(d, 0.0), z0=1e-4, A=a, u=np.array([[0.9], [1.1]]) * u_star)
    assert abs(tr.z[0, -1, 0]) < 1e-5 and abs(tr.z[1, -1, 0]) > 1e-3


# --------------------------------------------------------------------------- Prop. 1
def n_equilibria(u0, *, a, d, Ku, n=200001):
    """Zeros of the NOD rhs on (-1/d, 1/d), counted by sign changes on a fine grid (an odd
    grid includes z = 0 exactly, counted as a zero)."""
    z = np.linspace(-1.0 / d, 1.0 / d, n)[1:-1]
    f = nod(z, u0, a=a, d=d, Ku=Ku)
    return int(np.sum(f == 0.0) + np.sum(np.sign(f[1:]) * np.sign(f[:-1]) < 0))


@pytest.mark.parametrize("d, a", DA)
@pytest.mark.parametrize("Ku_rel", [0.5, 0.95, 1.05, 2.0])
def test_prop1_saddle_nodes_below_u0_star_iff_Ku_above_threshold(d, a, Ku_rel):
    kc = critical_Ku(d, a)
    Ku = Ku_rel * kc
    u_star = critical_attention(d, a)
    folds = saddle_nodes(P(d, Ku), a=a)
    below = [s for s in folds if s.u0 < u_star]
    kind = classify_pitchfork(P(d, Ku), a=a)
    p, _ = pq_coefficients(Ku, d=d, a=a)
    if Ku_rel > 1:
        assert kind == "subcritical" and p > 0
        assert len(below) == 2 and below[0].z == pytest.approx(-below[1].z, rel=1e-9)
        # Independent check: between u0_dag and u0* NOD has five equilibria (0, two
        # unstable, two stable), below u0_dag only one.
        u_dag = below[0].u0
        assert n_equilibria(0.5 * (u_dag + u_star), a=a, d=d, Ku=Ku) == 5
        assert n_equilibria(u_dag - 0.02 * abs(u_star - u_dag), a=a, d=d, Ku=Ku) == 1
    else:
        assert kind == "supercritical" and p < 0
        assert below == []
        assert n_equilibria(0.99 * u_star, a=a, d=d, Ku=Ku) == 1
    # Above u0*: always three (0 unstable and a bistable pair).
    assert n_equilibria(1.01 * u_star, a=a, d=d, Ku=Ku) == 3


@pytest.mark.parametrize("d, a", DA)
def test_prop1_quintic_at_threshold(d, a):
    kc = critical_Ku(d, a)
    assert classify_pitchfork(P(d, kc), a=a) == "quintic"
    p, q = pq_coefficients(kc, d=d, a=a)
    assert p == pytest.approx(0.0, abs=1e-15) and q < 0
    c1, c3, c5 = lemma1_coefficients(d / a, P(d, kc), a=a)
    assert c1 == pytest.approx(0.0, abs=1e-15) and c3 == pytest.approx(0.0, abs=1e-14)
    assert c5 < 0  # the quintic term stabilises: a degenerate supercritical pitchfork


# --------------------------------------------------------------------------- Prop. 2
@pytest.mark.parametrize("d, a", DA)
@pytest.mark.parametrize("Ku_rel", [1.5, 3.0, 10.0])
def test_prop2_fold_moves_left_with_slope_minus_z_dag_squared(d, a, Ku_rel):
    Ku, h = Ku_rel * critical_Ku(d, a), 1e-5
    fold = saddle_nodes(P(d, Ku), a=a)[-1]  # the z_dag > 0 one
    up = saddle_nodes(P(d, Ku + h), a=a)[-1].u0
    down = saddle_nodes(P(d, Ku - h), a=a)[-1].u0
    slope = (up - down) / (2 * h)
    assert slope < 0
    # Central difference: O(h^2) truncation plus brentq's 1e-15 / h rounding ~ 1e-10.
    assert slope == pytest.approx(-(fold.z**2), rel=1e-6)
    # The fold is a double root: rhs and its z-derivative vanish there.
    f = nod(np.array([fold.z - 1e-6, fold.z, fold.z + 1e-6]), fold.u0, a=a, d=d, Ku=Ku)
    assert abs(f[1]) < 1e-12 and abs(f[2] - f[0]) / 2e-6 < 1e-6


# --------------------------------------------------------------------------- branches
@pytest.mark.parametrize("Ku", [0.1, 1.0 / 3.0, FIG3.Ku_small, FIG3.Ku_large])
def test_bifurcation_branches_are_equilibria_with_right_stability(Ku):
    a, d = 1.0, 1.0
    branches = bifurcation_branches((0.0, 1.5), P(d, Ku), a=a)
    for br in branches:
        assert np.all((br.u0 >= 0.0) & (br.u0 <= 1.5))
        idx = np.linspace(0, len(br.z) - 1, 7).astype(int)
        for u0, z in zip(br.u0[idx], br.z[idx], strict=True):
            assert abs(nod(z, u0, a=a, d=d, Ku=Ku)) < 1e-12
            h = 1e-7
            slope = (nod(z + h, u0, a=a, d=d, Ku=Ku) - nod(z - h, u0, a=a, d=d, Ku=Ku)) / (2 * h)
            if abs(slope) > 1e-5:  # skip the fold point itself
                assert (slope < 0) == br.stable
    # Fig. 3's premise: at u0 = 0.9 large Ku is bistable, small Ku monostable.
    has_pos = any(
        br.stable and br.u0.min() <= FIG3.u0 <= br.u0.max() and br.z.min() > 0.3 for br in branches
    )
    assert has_pos == (Ku == FIG3.Ku_large)


# --------------------------------------------------------------------------- S-NOD plane
@pytest.mark.parametrize(
    "u0, b, kinds",
    [
        (0.1, 0.0, ["stable node"]),
        (0.5, 0.0, ["unstable node", "saddle-node", "unstable node"]),
        (0.7, 0.0, ["unstable node", "saddle", "unstable node"]),
        (0.7, 0.1, ["unstable node", "saddle", "unstable node"]),
    ],
)
def test_fig4_equilibria_and_types(u0, b, kinds):
    """Fig. 4 caption: (a) one stable equilibrium; (b) neutral saddle-node and two unstable;
    (c) three unstable; (d) unfolded, still no stable equilibrium (hence the limit cycle)."""
    p = FIG4
    eqs = snod_equilibria(p.snod, u0=u0, a=p.a, b=b)
    assert [e.kind for e in eqs] == kinds
    for e in eqs:
        x = (np.array([e.z]), np.array([e.us]))
        rhs = dict(A=p.a, u=u0, b=b)
        dz, dus = snod_rhs(*x, p.snod, **rhs)
        assert abs(dz[0]) < 1e-12 and abs(dus[0]) < 1e-12
        # Jacobian (us, z order) against central differences of snod_rhs.
        h, J = 1e-6, np.empty((2, 2))
        for j, (ez, eu) in enumerate(((0.0, h), (h, 0.0))):
            fp = snod_rhs(x[0] + ez, x[1] + eu, p.snod, **rhs)
            fm = snod_rhs(x[0] - ez, x[1] - eu, p.snod, **rhs)
            J[0, j], J[1, j] = (fp[1][0] - fm[1][0]) / (2 * h), (fp[0][0] - fm[0][0]) / (2 * h)
        np.testing.assert_allclose(e.jacobian, J, atol=1e-8)
        assert np.array_equal(e.jacobian, snod_jacobian(e.us, e.z, p.snod, u0=u0, a=p.a, b=b))


def test_z_nullcline_points_have_zero_z_rate():
    p = FIG4
    for br in z_nullcline(0.7, p.snod, a=p.a, b=0.1):
        dz, _ = snod_rhs(br.z, br.u0, p.snod, A=p.a, u=0.7, b=0.1)
        assert np.abs(dz).max() < 1e-12


# --------------------------------------------------------------------------- Fig. 4 cycles
U_STAR = FIG4.d / FIG4.a


def _rk4_return(cycle, u0, b, dt=0.01):
    """The project's fixed-step RK4 (`simulate`, an independent integrator) from the cycle's
    start for 1.2 periods: (time, us) of its next upward crossing of the section, by linear
    interpolation between steps (error O(dt^2 z'') ~ 1e-6 s)."""
    p = FIG4
    n = int(np.ceil(1.2 * cycle.period / dt))
    tr = simulate(n * dt, dt, p.snod, z0=cycle.z[0], us0=cycle.us[0], A=p.a, u=u0, b=b)
    z, us, t = cycle.side * tr.z[0, :, 0], tr.us[0, :, 0], tr.t
    i = np.flatnonzero((z[:-1] < 0.5) & (z[1:] >= 0.5) & (t[:-1] > 0.5 * cycle.period))[0]
    f = (0.5 - z[i]) / (z[i + 1] - z[i])
    return t[i] + f * dt, us[i] + f * (us[i + 1] - us[i])


def test_fig4_limit_cycles_exist_with_their_periods_and_close():
    """(c): two limit cycles, mirror images (z -> -z), period 101.04 s; (d): one, 24.42 s,
    shorter (the paper: informative inputs spike faster). Each starts on its section, its
    returns have settled, and integrated once more it comes back to its start."""
    cycles = fig4_cycles()
    assert sorted(cycles) == [1, 2, 3]  # (a) has none
    up, down = cycles[2]
    (d,) = cycles[3]
    assert (up.side, down.side, d.side) == (1, -1, 1)
    assert up.period == pytest.approx(101.04, abs=0.01)
    assert d.period == pytest.approx(24.42, abs=0.01)
    np.testing.assert_allclose(down.z, -up.z, atol=1e-9)
    np.testing.assert_allclose(down.us, up.us, atol=1e-9)
    for c in (up, down, d):
        assert c.side * c.z[0] == 0.5 and c.side * (c.z[1] - c.z[0]) > 0  # rising edge
        assert abs(c.returns[-1] - c.returns[-2]) < 1e-7 * c.period
        assert c.closure < 1e-8  # measured 5e-11 (c), 2e-11 (d)
        assert (c.side * c.z).max() > 0.97  # a full spike: |z| up to ~0.98
        assert np.all(c.side * c.z > 0)  # (c): z never crosses 0 (z = 0 is invariant at b = 0)


@pytest.mark.parametrize("k, side", [(2, 1), (3, 1)])
def test_fig4_cycle_periods_agree_with_finer_and_independent_integration(k, side):
    """The period against DOP853 at rtol 1e-12 (finer: measured 5e-11 relative) and against
    the project's RK4 at dt = 0.01 s (measured 2e-8 (c), 1.2e-7 (d) relative; us at the
    return 5e-7 from the start). Tolerances: 1e-8 and 1e-5, far inside the 1% asked for."""
    p = FIG4
    u0, b = p.panels[k]
    c = next(c for c in fig4_cycles()[k] if c.side == side)
    fine = limit_cycle(p.snod, u0=u0, a=p.a, b=b, side=side, rtol=1e-12)
    assert fine.period == pytest.approx(c.period, rel=1e-8)
    t_back, us_back = _rk4_return(c, u0, b)
    assert t_back == pytest.approx(c.period, rel=1e-5)
    assert us_back == pytest.approx(c.us[0], abs=1e-5)  # closed in the other integrator too


def test_fig4_cycles_attract_and_are_the_only_ones_drawn():
    """Stable: from a far start (z, us) = (0.3, 1.0) the same cycle. (d) unique: no downward
    spike ever comes (b > 0). (a) and u0 = u0*: no cycle (a stable state; an infinite period)."""
    p = FIG4
    (d,) = fig4_cycles()[3]
    far = limit_cycle(p.snod, u0=0.7, a=p.a, b=0.1, z0=0.3, us0=1.0)
    assert far.period == pytest.approx(d.period, rel=1e-9)
    assert far.us[0] == pytest.approx(d.us[0], abs=1e-9)
    with pytest.raises(RuntimeError, match="no crossing within 100 s"):
        limit_cycle(p.snod, u0=0.7, a=p.a, b=0.1, side=-1, t_max=100.0)
    for u0, z0 in ((0.1, 0.01), (U_STAR, 0.1)):  # at u0*: one spike, then z ~ 1e-16 for good
        with pytest.raises(RuntimeError, match="no crossing"):
            limit_cycle(p.snod, u0=u0, a=p.a, z0=z0)


def _densified(us, z, step=0.002):
    """Points along the polyline (us, z) no more than `step` apart."""
    pts, out = np.c_[us, z], [np.c_[us[:1], z[:1]]]
    for a, s in zip(pts[:-1], np.diff(pts, axis=0), strict=True):
        m = max(1, int(np.ceil(np.hypot(*s) / step)))
        out.append(a + s * (np.arange(1, m + 1) / m)[:, None])
    return np.vstack(out)


def test_fig4b_homoclinic_loop_leaves_along_z_and_returns_along_us():
    """At u0 = u0*, b = 0 the neutral state is a saddle-node with eigenvalues 0 (along z) and
    -1/tau_us (along us). The loop of (b) leaves it along z (us stays < 3e-4 while |z| < 0.1),
    spikes, and comes back within eps along z = 0 (z there ~1e-15); mirror loop for side -1."""
    p = FIG4
    (sn,) = [e for e in snod_equilibria(p.snod, u0=U_STAR, a=p.a) if e.z == 0.0]
    assert sn.kind == "saddle-node"
    np.testing.assert_allclose(sn.jacobian, [[-1.0 / p.tau_us, 0.0], [0.0, 0.0]], atol=1e-15)
    up, down = fig4_cycles()[1]
    assert (up.side, down.side, up.u0) == (1, -1, U_STAR)
    np.testing.assert_allclose(down.z, -up.z, atol=1e-9)
    peak = int(np.argmax(up.z))
    assert up.z[peak] > 0.97 and up.us.max() > 1.5
    leaving = np.abs(up.z[:peak]) < 0.1
    assert leaving.sum() >= 5 and up.us[:peak][leaving].max() < 3e-4
    assert np.hypot(up.us[-1], up.z[-1]) == pytest.approx(up.eps, rel=1e-6)
    assert 0 < up.z[-1] < 1e-12  # back along z = 0, the stable direction
    assert up.excursion_time > 1000.0  # most of it leaving the non-hyperbolic point


def test_limit_cycles_approach_the_homoclinic_loop_as_u0_decreases_to_u0_star():
    """For u0 = u0* + delta the (c)-type cycle has a period ~ 17 / delta s (measured delta * T
    = 20.2, 18.4, 17.5 for delta = 0.2, 0.1, 0.05: it diverges), and its farthest point from
    the loop of (b) is ~delta away (measured 1.01 .. 1.04 delta)."""
    p = FIG4
    loop = fig4_cycles()[1][0]
    ref = np.vstack([_densified(loop.us, loop.z), [[0.0, 0.0]]])  # closed at the saddle
    periods, gaps = [], []
    for delta in (0.2, 0.1, 0.05):
        c = limit_cycle(p.snod, u0=U_STAR + delta, a=p.a, n=801)
        periods.append(c.period)
        pts = np.c_[c.us, c.z]
        gap = np.sqrt(((pts[:, None, :] - ref[None, ::2, :]) ** 2).sum(-1)).min(axis=1).max()
        gaps.append(gap)
        assert 15.0 < delta * c.period < 21.0
        assert gap < 1.2 * delta
    assert periods[0] < periods[1] < periods[2] and gaps[0] > gaps[1] > gaps[2]


# --------------------------------------------------------------------------- Fig. 5
@pytest.fixture(scope="module")
def fig5_spikes():
    """Spikes (SpikeDetector, z_on = 0.5) of Fig. 5's runs: [agreement, disagreement] x agent."""
    return fig5_trajectories().spikes()


def _near(t, times, lo, hi):
    """Some s in times with lo <= t - s <= hi [s]."""
    return any(lo <= t - s <= hi for s in times)


def test_fig5_network_is_loop_free():
    """a_21 = a_31 = a_32 = +-0.1, nothing else off the diagonal: the off-diagonal part is
    nilpotent (no directed cycle), and agent 1 hears nobody."""
    for sign in (1.0, -1.0):
        A = fig5_adjacency(sign)
        off = A - np.diag(np.diag(A))
        np.testing.assert_array_equal(np.diag(A), [FIG5.a_self] * 3)
        np.testing.assert_array_equal(off[np.tril_indices(3, -1)], [sign * FIG5.a_other] * 3)
        assert not np.linalg.matrix_power(off, 3).any() and not off[0].any()


def test_fig5_agent1_spikes_repeatedly_over_its_input_window(fig5_spikes):
    for run in fig5_spikes:  # agent 1 hears nobody: the same in both networks
        s1 = run[0]
        assert s1.up >= 4 and s1.down == 0
        assert all(FIG5.t_on < t < FIG5.t_off for t in s1.times)
        assert np.all(np.diff(s1.times) > 3.0)  # distinct spikes, not a stuck opinion


def test_fig5_agreement_agents_2_and_3_spike_in_sync_with_agent_1(fig5_spikes):
    """a_ik = +0.1: agents 2 and 3 spike up only, together (within 1.5 s; measured <= 0.9 s),
    each spike shortly after one of agent 1's (within 2.5 s)."""
    s1, s2, s3 = fig5_spikes[0]
    assert s2.total == s3.total >= 2 and s2.down == s3.down == 0
    for a, b in zip(s2.times, s3.times, strict=True):
        assert abs(a - b) <= 1.5
    for t in (*s2.times, *s3.times):
        assert _near(t, s1.times, 0.0, 2.5)  # shortly after a spike of agent 1


def test_fig5_disagreement_agents_2_and_3_spike_in_anti_sync(fig5_spikes):
    """a_ik = -0.1: agents 2 and 3 spike down only (against agent 1; agent 3 takes agent 2's
    side, as the paper's Fig. 6 discussion says), never together, taking turns: 2, 3, 2, ..."""
    s1, s2, s3 = fig5_spikes[1]
    assert s2.up == s3.up == 0 and s2.down >= 2 and s3.down >= 2
    assert not any(_near(t, s2.times, -3.0, 3.0) for t in s3.times)
    order = [who for _, who in sorted([(t, 2) for t in s2.times] + [(t, 3) for t in s3.times])]
    assert all(a != b for a, b in itertools.pairwise(order)) and order[0] == 2
    for t in (*s2.times, *s3.times):  # in the excursion of one of agent 1's spikes
        assert _near(t, s1.times, -0.5, 2.5)
