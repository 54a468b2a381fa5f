"""Tests of snod_mujoco.model: the model, the integrators, spike detection, the paper's
Fig. 3, 4 and 5 behaviours (docs/design.md)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from snod_mujoco.model import (
    FIG3,
    FIG4,
    FIG5,
    SMALL_N,
    PiecewiseConstant,
    SnodParams,
    SpikeDetector,
    detect_spikes,
    fig3_trajectories,
    fig5_adjacency,
    rk4_step,
    simulate,
    snod_rhs,
    spike_events,
)


# --------------------------------------------------------------------------- the model
def test_rhs_matches_paper_equations_single_agent():
    """eq. (4) written out by hand, and NOD eq. (2) as Kus = 0, us = 0."""
    z, us, u0, a, Ku, Kus, b = 0.3, 0.2, 0.7, 2.0, 2.0, 6.0, 0.1
    dz, dus = snod_rhs(np.array([z]), np.array([us]), SnodParams(Ku=Ku, Kus=Kus), A=a, u=u0, b=b)
    assert dz[0] == pytest.approx(-z + np.tanh((u0 - us + Ku * z**2) * a * z + b), rel=1e-15)
    assert dus[0] == pytest.approx((Kus * z**4 - us) / 10.0, rel=1e-15)
    nod = SnodParams(Ku=Ku, Kus=0.0, tau_z=2.0)
    dz, dus = snod_rhs(np.array([z]), np.array([0.0]), nod, A=a, u=u0)
    assert dz[0] == pytest.approx((-z + np.tanh((u0 + Ku * z**2) * a * z)) / 2.0, rel=1e-15)
    assert dus[0] == 0.0


def test_rhs_multi_agent_coupling_and_h():
    """eq. (5): agent i sees sum_k a_ik z_k (+ h_i) inside the gain product."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    z, us, h, b = rng.normal(size=3), rng.uniform(size=3), rng.normal(size=3), rng.normal(size=3)
    dz, _ = snod_rhs(z, us, SnodParams(Ku=2.3, Kus=16.0), A=A, u=0.9, b=b, h=h)
    for i in range(3):
        s = sum(A[i, k] * z[k] for k in range(3)) + h[i]
        want = -z[i] + np.tanh((0.9 - us[i] + 2.3 * z[i] ** 2) * s + b[i])
        assert dz[i] == pytest.approx(want, rel=1e-13)


# --------------------------------------------------------------------------- integrators
def _reference(f, t_end, x0, t_eval):
    return solve_ivp(f, [0, t_end], x0, t_eval=t_eval, method="DOP853", rtol=1e-11, atol=1e-13)


def test_rk4_matches_solve_ivp_and_is_fourth_order():
    """Fig. 4(d) over 100 s (two spikes): RK4 vs a converged DOP853."""
    p = FIG4
    kw = dict(A=p.a, u=0.7, b=0.1)

    def f(t, x):
        dz, dus = snod_rhs(x[:1], x[1:], p.snod, **kw)
        return np.r_[dz, dus]

    errs = []
    for dt in (0.01, 0.02):
        tr = simulate(100.0, dt, p.snod, z0=p.z0, us0=p.us0, **kw)
        ref = _reference(f, 100.0, [p.z0, p.us0], tr.t)
        errs.append(np.abs(ref.y[0] - tr.z[0, :, 0]).max())
    # RK4 global error ~ C dt^4; measured 7e-8 at dt = 0.01, 1e-6 leaves room for platforms.
    assert errs[0] < 1e-6
    # Halving dt must divide the error by ~2^4 = 16 (10..22 allows the O(dt^5) remainder).
    assert 10.0 < errs[1] / errs[0] < 22.0


def test_rk4_multi_agent_piecewise_input_matches_solve_ivp():
    """Fig. 5 network with a switching b_1: the switch lies on the step grid, so holding the
    input over each step is exact, and the reference is integrated segment by segment."""
    q, A = FIG5, fig5_adjacency(-1.0)
    b_seg = [(0.0, q.t_on, 0.0), (q.t_on, q.t_off, q.b1), (q.t_off, q.t_end, 0.0)]
    b = PiecewiseConstant([s[0] for s in b_seg], [[s[2], 0.0, 0.0] for s in b_seg])
    kw = dict(A=A, u=q.u0)
    tr = simulate(q.t_end, 0.01, q.snod, z0=np.zeros(3), **kw, b=b)
    x = np.zeros(6)
    for t0, t1, b1 in b_seg:

        def f(t, x, b1=b1):
            dz, dus = snod_rhs(x[:3], x[3:], q.snod, **kw, b=np.array([b1, 0.0, 0.0]))
            return np.r_[dz, dus]

        x = solve_ivp(f, [t0, t1], x, method="DOP853", rtol=1e-11, atol=1e-13).y[:, -1]
    # Spikes of every agent over 60 s; measured 1e-14 at the end, well inside 1e-7.
    np.testing.assert_allclose(tr.z[0, -1], x[:3], atol=1e-7)
    np.testing.assert_allclose(tr.us[0, -1], x[3:], atol=1e-7)


def test_rk4_step_equals_simulate_step():
    z, us = np.array([[0.1, -0.2]]), np.array([[0.0, 0.3]])
    A = np.array([[1.0, 0.1], [-0.1, 1.0]])
    p = SnodParams(Ku=2.3, Kus=16.0, tau_us=20.0)
    z1, us1 = rk4_step(z, us, 0.05, p, A=A, u=0.9, b=0.1)
    tr = simulate(0.05, 0.05, p, z0=z, us0=us, A=A, u=0.9, b=0.1)
    assert np.array_equal(tr.z[:, -1], z1) and np.array_equal(tr.us[:, -1], us1)


def test_simulate_is_repeated_rk4_step_bit_for_bit():
    """Every RK4 step of `simulate` is `rk4_step` (the same code, not a copy): a batched,
    parameter-grid run with time-varying u, b, h, stepped by hand, gives the same bits."""
    rng = np.random.default_rng(12)
    B, N, dt, steps = 3, 3, 0.02, 25
    A = np.stack([fig5_adjacency(s) for s in (1.0, -1.0, 1.0)])
    p = SnodParams(
        Ku=rng.uniform(1.0, 3.0, (B, 1)), Kus=16.0, d=rng.uniform(0.5, 1.5, (B, N)),
        tau_z=rng.uniform(0.5, 2.0, (B, 1)), tau_us=20.0,
    )  # fmt: skip
    z0, us0 = rng.normal(0.0, 0.3, (B, N)), rng.uniform(0.0, 0.5, (B, N))
    u = lambda t: 0.9 + 0.1 * np.sin(t)  # noqa: E731
    b = PiecewiseConstant([0.0, 0.2], [[0.1, 0.0, -0.1], [-0.2, 0.0, 0.1]])
    h = np.array([0.05, 0.0, -0.05])
    tr = simulate(steps * dt, dt, p, z0=z0, us0=us0, A=A, u=u, b=b, h=h)
    z, us = z0, us0
    for k in range(steps):
        t = k * dt
        z, us = rk4_step(z, us, dt, p, A=A, u=u(t), b=b(t), h=h)
        assert np.array_equal(tr.z[:, k + 1], z) and np.array_equal(tr.us[:, k + 1], us), k


def test_euler_maruyama_ou_stationary_variance():
    """With u = Ku = Kus = 0 the z equation is Ornstein-Uhlenbeck,
    tau_z dz = -d z dt + sigma dW, stationary variance sigma^2 / (2 d tau_z)."""
    d, tau_z, sigma, dt, n = 2.0, 0.5, 0.3, 0.005, 400
    p = SnodParams(Ku=0.0, Kus=0.0, d=d, tau_z=tau_z)
    tr = simulate(
        30.0, dt, p, z0=np.zeros((n, 1)), A=1.0, u=0.0, sigma=sigma, seed=11, record_every=20
    )
    theta = d / tau_z  # relaxation rate [1/s]; correlation time 0.25 s
    samples = tr.z[:, tr.t >= 5.0, 0]  # 20 relaxation times in: stationary
    var = samples.var()
    exact = sigma**2 / (2.0 * d * tau_z)
    # EM's own stationary variance is exact / (1 - theta dt / 2) (1% above; compared to that).
    # Sampling: 400 paths x 25 s / (2 x 0.25 s) ~ 2e4 independent samples, so the relative
    # standard error of the variance is sqrt(2 / 2e4) = 1%; 5% is a 5-sigma band.
    assert var == pytest.approx(exact / (1.0 - theta * dt / 2.0), rel=0.05)
    assert abs(samples.mean()) < 5 * np.sqrt(exact / 2e4)


def test_batched_equals_one_by_one_noiseless_and_noisy():
    rng = np.random.default_rng(0)
    u = rng.uniform(0.6, 1.0, size=(4, 1))
    b = rng.uniform(-0.1, 0.1, size=(4, 3))
    A = np.stack([fig5_adjacency(s) for s in (1, -1, 1, -1)])
    for sigma in (0.0, 0.05):
        seeds = [5, 6, 7, 8]
        p = SnodParams(Ku=2.3, Kus=16.0, tau_us=20.0)
        batch = simulate(20.0, 0.01, p, z0=0.01, A=A, u=u, b=b, seed=seeds, sigma=sigma)
        for i in range(4):
            one = simulate(
                20.0, 0.01, p, z0=0.01, A=A[i], u=u[i], b=b[i], seed=seeds[i], sigma=sigma
            )
            assert np.array_equal(batch.z[i], one.z[0]), (sigma, i)
            assert np.array_equal(batch.us[i], one.us[0]), (sigma, i)


def test_same_seed_same_noise_and_int_seed_spawns_independent_streams():
    p = SnodParams(Ku=2.0, Kus=6.0)
    kw = dict(z0=np.zeros((3, 1)), A=2.0, u=0.5, sigma=0.05)
    a = simulate(10.0, 0.01, p, seed=42, **kw)
    b = simulate(10.0, 0.01, p, seed=42, **kw)
    c = simulate(10.0, 0.01, p, seed=43, **kw)
    assert np.array_equal(a.z, b.z)
    assert not np.array_equal(a.z, c.z)
    assert not np.array_equal(a.z[0], a.z[1])  # batch elements get different noise
    child = np.random.SeedSequence(42).spawn(3)[1]
    one = simulate(10.0, 0.01, p, seed=child, **{**kw, "z0": 0.0})
    assert np.array_equal(one.z[0], a.z[1])


def test_time_inputs_callable_array_and_constant_agree():
    """b as a constant, as a PiecewiseConstant array over time and as a callable."""
    p = SnodParams(Ku=2.0, Kus=6.0)
    kw = dict(z0=0.01, us0=0.01, A=2.0, u=0.7)
    step = simulate(40.0, 0.02, p, b=PiecewiseConstant([0.0, 20.0], [0.1, -0.1]), **kw)
    call = simulate(40.0, 0.02, p, b=lambda t: 0.1 if t < 20.0 else -0.1, **kw)
    const = simulate(20.0, 0.02, p, b=0.1, **kw)
    assert np.array_equal(step.z, call.z)
    assert np.array_equal(step.z[:, : const.z.shape[1]], const.z)
    assert not np.allclose(step.z[:, -1], simulate(40.0, 0.02, p, b=0.1, **kw).z[:, -1])


def test_simulate_rejects_bad_shapes():
    p = SnodParams(Ku=1.0, Kus=1.0)
    with pytest.raises(ValueError, match="multiple of dt"):
        simulate(1.0, 0.3, p, z0=0.0, u=1.0)
    with pytest.raises(ValueError, match="needs a seed"):
        simulate(1.0, 0.1, p, z0=0.0, u=1.0, sigma=0.1)
    with pytest.raises(ValueError, match="broadcast"):
        simulate(1.0, 0.1, p, z0=np.zeros(2), A=np.eye(3), u=1.0)
    with pytest.raises(ValueError, match="broadcast"):
        simulate(1.0, 0.1, SnodParams(Ku=np.ones((2, 1)), Kus=1.0), z0=np.zeros((3, 1)), u=1.0)


def test_snod_params_fields_and_checks():
    """Numbers become floats (the plain-float RK4 path), sequences float arrays; `shape` is
    the fields' broadcast shape; tau_z, tau_us must be positive and fields broadcast."""
    p = SnodParams(Ku=2, Kus=np.float64(6.0))
    assert (p.Ku, p.Kus, p.d, p.tau_z, p.tau_us) == (2.0, 6.0, 1.0, 1.0, 10.0)
    assert all(type(v) is float for v in (p.Ku, p.Kus, p.d)) and p.shape == ()
    assert p == SnodParams(Ku=2.0, Kus=6.0)
    g = SnodParams(Ku=[[1.0], [2.0]], Kus=0.0, d=np.ones(3))
    assert isinstance(g.Ku, np.ndarray) and g.Ku.dtype == float and g.shape == (2, 3)
    with pytest.raises(ValueError, match="tau_z"):
        SnodParams(Ku=1.0, Kus=1.0, tau_z=0.0)
    with pytest.raises(ValueError, match="tau_us"):
        SnodParams(Ku=1.0, Kus=1.0, tau_us=np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="broadcast"):
        SnodParams(Ku=np.ones(2), Kus=np.ones(3))
    with pytest.raises(TypeError):
        SnodParams(2.0, 6.0)  # type: ignore[misc]  # keyword-only


# --------------------------------------------------------------------------- spike detection
def test_spike_detector_hysteresis():
    z = np.array([0.0, 0.6, 0.2, 0.6, 0.4, 0.7, 0.1, -0.6, -0.3, -0.55, 0.0, 0.51])
    det = SpikeDetector(1)
    ev = [int(det.update(z[k : k + 1])[0]) for k in range(len(z))]
    # Up at 1; re-armed at 2 (0.2 < 0.25) so up at 3; 0.4 does not re-arm, so 5 is no spike;
    # down at 7; -0.3 does not re-arm, so 9 is none; re-armed at 10, up at 11.
    assert ev == [0, 1, 0, 1, 0, 0, 0, -1, 0, 0, 0, 1]
    s = detect_spikes(np.arange(len(z)) * 0.5, z)
    assert (s.up, s.down, s.times, s.directions) == (3, 1, (0.5, 1.5, 3.5, 5.5), (1, 1, -1, 1))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1.2, 1.2, allow_nan=False), min_size=1, max_size=80),
    st.floats(0.3, 0.9),
    st.floats(0.0, 0.95),
)
def test_detect_spikes_equals_streaming_detector(values, z_on, frac):
    """The run-compressed batch detector and the streaming one give the same events."""
    z = np.array(values)
    z_off = frac * z_on
    ev = spike_events(z[:, None], z_on, z_off)[:, 0]
    s = detect_spikes(np.arange(len(z), dtype=float), z, z_on, z_off)
    assert s.up == int((ev == 1).sum()) and s.down == int((ev == -1).sum())
    assert s.times == tuple(float(k) for k in np.flatnonzero(ev))
    assert s.directions == tuple(int(e) for e in ev[ev != 0])


# --------------------------------------------------------------------------- paper behaviours
def test_fig4_spiking_regimes():
    """Fig. 4 (docs/design.md): u0 = 0.1 no spikes; u0 = 0.5 rare spikes either way;
    u0 = 0.7 repetitive spikes either way; u0 = 0.7, b = 0.1 only up, more often."""
    p, seeds = FIG4, 4
    u0 = np.repeat([pp[0] for pp in p.panels], seeds)[:, None]
    b = np.repeat([pp[1] for pp in p.panels], seeds)[:, None]
    tr = simulate(
        600.0, 0.01, p.snod, z0=p.z0, us0=p.us0, A=p.a, u=u0, b=b, sigma=p.sigma, seed=2024,
        record_every=5,
    )  # fmt: skip
    c = tr.spike_counts()[:, 0, :].reshape(4, seeds, 2).sum(axis=1)  # (panel, up/down)
    low, mid, high, biased = c
    assert low.sum() == 0
    assert np.abs(tr.z[:seeds]).max() < 0.25  # never even leaves the re-arm band
    assert mid.min() >= 1 and high.min() >= 1  # both directions occur
    assert mid.sum() < high.sum()  # "rare" at the saddle-node, repetitive above it
    assert biased[1] == 0 and biased[0] > high.sum()  # upward only, and more often
    # Repetitive: every seed spikes at u0 = 0.7 at least every 100 s on average.
    per_seed = tr.spike_counts()[:, 0, :].sum(axis=1).reshape(4, seeds)
    assert per_seed[2].min() >= 6


def test_fig3_nod_stuck_or_slow_snod_fast_and_tracks():
    """Fig. 3: b > 0 for t < 100 then b < 0. Large-Ku NOD is fast but stays at z > 0; small-Ku
    NOD is slower but tracks; S-NOD is as fast as the first and tracks like the second."""
    p = FIG3
    tr = fig3_trajectories(p)
    large, small, snod = tr.spikes()
    first = [s[0].times[0] for s in (large, small, snod)]
    assert first[0] < 0.6 * first[1]  # large Ku decides much faster than small Ku
    assert first[2] < 1.1 * first[0]  # S-NOD as fast as large-Ku NOD
    z_end = tr.z[:, -1, 0]
    assert z_end[0] > 0.5 and large[0].down == 0  # stuck on the old option
    assert z_end[1] < -0.5 and small[0].down == 1  # tracks the new sign
    # S-NOD: every spike goes the way b points at the time, and it has switched within
    # 40 s of the input switch.
    ups = [t for t, s in zip(snod[0].times, snod[0].directions, strict=True) if s > 0]
    downs = [t for t, s in zip(snod[0].times, snod[0].directions, strict=True) if s < 0]
    assert ups and downs and max(ups) < p.t_switch < min(downs) < p.t_switch + 40.0
    # ...and sooner than the small-Ku NOD, which has to creep past the fold.
    assert min(downs) < small[0].times[1]


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("topology", ["all", "star"])
def test_fig5_agreement_and_disagreement(sign, topology):
    """Fig. 5: b_1 > 0 on [10, 40] makes agent 1 spike up; with a_ik = +0.1 agents 2 and 3
    spike the same way, with a_ik = -0.1 the opposite way; nobody spikes before t = 10."""
    q = FIG5
    b = PiecewiseConstant([0.0, q.t_on, q.t_off], [[0.0] * 3, [q.b1, 0, 0], [0.0] * 3])
    A = fig5_adjacency(sign, topology)
    tr = simulate(q.t_end, 0.01, q.snod, z0=np.array(q.z0), A=A, u=q.u0, b=b)
    s1, s2, s3 = tr.spikes()[0]
    assert s1.up >= 1 and s1.down == 0 and q.t_on < s1.times[0] < q.t_off
    for s in (s2, s3):
        assert s.total >= 1
        assert set(s.directions) == {int(sign)}
        assert s.times[0] > s1.times[0]  # triggered by agent 1, not endogenous


def _random_network(rng, n):
    """A random network of n agents: (z, us, SnodParams, inputs as arrays)."""
    z, us = rng.normal(size=n), rng.uniform(0, 2, size=n)
    p = SnodParams(Ku=2.3, Kus=6.0, d=1.0, tau_z=0.15, tau_us=1.5)
    ins = dict(A=rng.normal(size=(n, n)), u=rng.uniform(0, 2, n), b=0.1 * rng.normal(size=n),
               h=0.3 * rng.normal(size=n))  # fmt: skip
    return z, us, p, ins


@pytest.mark.parametrize("n", range(1, 11))
def test_rk4_step_lists_agree_with_arrays(n) -> None:
    """Lists in, lists out: plain floats for N <= SMALL_N, numpy beyond (the same step as
    arrays, bit for bit); the plain-float path agrees with numpy's to rounding."""
    rng = np.random.default_rng(7 + n)
    for _ in range(50 if n <= 5 else 10):
        z, us, p, ins = _random_network(rng, n)
        z1, s1 = rk4_step(z, us, 0.05, p, **ins)
        z2, s2 = rk4_step(z.tolist(), us.tolist(), 0.05, p,
                          **{k: v.tolist() for k, v in ins.items()})  # fmt: skip
        assert type(z2) is list and type(s2) is list and len(z2) == len(s2) == n
        assert all(type(x) is float for x in z2 + s2)
        # a few ulps of |z| <= ~3: math.tanh and np.tanh may differ in the last bit
        np.testing.assert_allclose(z2, z1, rtol=0, atol=1e-13)
        np.testing.assert_allclose(s2, s1, rtol=0, atol=1e-13)
        if n > SMALL_N:  # the numpy path itself
            assert z2 == z1.tolist() and s2 == s1.tolist()


def test_rk4_step_lists_scalar_inputs_and_array_params() -> None:
    """On lists, scalar u, b, h mean one value for every agent; params with array fields
    (and A as an array) take the numpy path, still returning lists."""
    rng = np.random.default_rng(3)
    z, us, p, ins = _random_network(rng, 3)
    A = ins["A"].tolist()
    want = rk4_step(z, us, 0.05, p, A=ins["A"], u=0.9, b=0.0, h=0.0)
    got = rk4_step(z.tolist(), us.tolist(), 0.05, p, A=A, u=0.9)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)
    grid = SnodParams(Ku=np.full(3, 2.3), Kus=6.0, d=1.0, tau_z=0.15, tau_us=1.5)
    got = rk4_step(z.tolist(), us.tolist(), 0.05, grid, A=ins["A"], u=0.9)
    assert type(got[0]) is list
    assert got[0] == want[0].tolist() and got[1] == want[1].tolist()


def test_model_imports_neither_mujoco_nor_rerun() -> None:
    import subprocess
    import sys

    code = "import sys, snod_mujoco.model\nassert not {'mujoco', 'rerun'} & set(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_spike_detector_list_path_equals_array_path():
    """The controller feeds lists (plain floats); both forms must fire on the same samples."""
    rng = np.random.default_rng(3)
    z = np.cumsum(rng.normal(scale=0.2, size=(400, 3)), axis=0).clip(-1.5, 1.5)
    z[50, 1] = np.nan  # a NaN changes nothing in either form
    arrays, lists = SpikeDetector(3), SpikeDetector(3)
    fired = 0
    for row in z:
        a = arrays.update(row)
        b = lists.update(row.tolist())
        assert isinstance(b, list) and a.tolist() == b
        fired += int(np.abs(a).sum())
    assert fired > 10  # the series crosses the thresholds often, or this checks nothing
