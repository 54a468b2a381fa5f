"""Tests of snod_mujoco.model.analysis against the paper's Lemma 1, Prop. 1, Prop. 2 and
Fig. 4, each checked numerically through the model's own right-hand side (model.snod_rhs)."""

from __future__ import annotations

import numpy as np
import pytest

from snod_mujoco.model import FIG3, FIG4, SnodParams, simulate, snod_rhs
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
