"""The analytic spiking threshold b*(u0) (model/threshold.py) against integrated trajectories.

CDC-2025 parameter set (maps.CDC2025: d = a = 1, Ku = 3, Kus = 22, eps = 1/20): the onset is a
Hopf bifurcation for u0 below about 0.8716 and a saddle-node (SNIC) above it, up to the pitchfork
u0 = d / a = 1, beyond which there is no stable rest state at b = 0.
"""

from __future__ import annotations

import numpy as np
import pytest

from snod_mujoco.maps import CDC2025, MapSpec, frequency_map, integrate_points
from snod_mujoco.model import FIG4, SnodParams, detect_spikes, simulate, snod_rhs
from snod_mujoco.model.threshold import ONSET_KINDS, onset_threshold, stability_polynomials

HOPF_U0 = (0.72, 0.8, 0.86)
SNIC_U0 = (0.88, 0.9, 0.93)


def _jacobian(z: float, us: float, u0: float, b: float, p: SnodParams) -> np.ndarray:
    """Central-difference Jacobian of the project's own right-hand side, order (z, us)."""
    h = 1e-6

    def f(z: float, us: float) -> np.ndarray:
        return np.concatenate([np.ravel(v) for v in snod_rhs(z, us, p, A=1.0, u=u0, b=b)])

    cols = [(f(z + dz, us + dus) - f(z - dz, us - dus)) / (2 * h)
            for dz, dus in ((h, 0.0), (0.0, h))]  # fmt: skip
    return np.array(cols).T


def test_the_onset_kinds_switch_from_hopf_to_saddle_node_to_no_rest() -> None:
    u0 = np.array([*HOPF_U0, *SNIC_U0, 0.99, 1.02, 1.1])
    onset = onset_threshold(u0, CDC2025)
    assert list(onset.kind) == ["hopf"] * 3 + ["saddle-node"] * 4 + ["unstable-rest"] * 2
    assert np.all(np.diff(onset.b_star) <= 0)  # b* falls as the basal attention rises
    assert onset.b_star[-1] == 0.0 and np.isnan(onset.z_star[-1])
    assert onset_threshold(0.8, CDC2025).b_star.shape == ()
    # NOD (Kus = 0): the rest state never destabilises for b >= 0 below the pitchfork.
    nod = onset_threshold(0.8, SnodParams(Ku=3.0, Kus=0.0, tau_us=20.0))
    assert nod.kind == "never" and np.isinf(nod.b_star)
    assert set(ONSET_KINDS) == {"hopf", "saddle-node", "unstable-rest", "never"}


@pytest.mark.parametrize("u0", HOPF_U0 + SNIC_U0)
def test_b_star_is_an_equilibrium_where_trace_or_determinant_vanishes(u0: float) -> None:
    o = onset_threshold(u0, CDC2025)
    z = float(o.z_star)
    us = CDC2025.Kus * z**4
    rest = snod_rhs(z, us, CDC2025, A=1.0, u=u0, b=float(o.b_star))
    assert np.allclose(np.concatenate([np.ravel(v) for v in rest]), 0.0, atol=1e-12)
    J = _jacobian(z, us, u0, float(o.b_star), CDC2025)
    trace, det = np.trace(J), np.linalg.det(J)
    if o.kind == "hopf":
        assert abs(trace) < 1e-7 and det > 1e-4  # a pair of imaginary eigenvalues
    else:
        assert abs(det) < 1e-7 and trace < 0.0  # one zero eigenvalue
    # The same conditions, as the two cubics in w = z^2 of the module
    tr_poly, det_poly = stability_polynomials(u0, CDC2025)
    root = np.polyval(tr_poly if o.kind == "hopf" else det_poly, z * z)
    assert abs(root) < 1e-12


def test_arrays_of_parameters_broadcast_against_u0() -> None:
    params = SnodParams(Ku=np.array([[3.0], [3.0]]), Kus=22.0, tau_us=20.0)
    grid = onset_threshold(np.array([0.8, 0.9]), params)
    assert grid.b_star.shape == (2, 2)
    one = onset_threshold(np.array([0.8, 0.9]), CDC2025)
    assert np.array_equal(grid.b_star[1], one.b_star) and np.array_equal(grid.code[0], one.code)


def test_no_spikes_below_b_star_and_periodic_spikes_above_it() -> None:
    """0.8 b* rests, 1.2 b* spikes periodically, on both sides of the Hopf / SNIC switch.

    Near a SNIC the period diverges (about 150-210 s at 1.2 b* here), hence the long run.
    """
    u0 = np.array(HOPF_U0 + SNIC_U0)
    b_star = onset_threshold(u0, CDC2025).b_star
    spec = MapSpec(t_end=1200.0, dt=0.2, t_transient=200.0)
    below = integrate_points(u0, 0.8 * b_star, spec)
    above = integrate_points(u0, 1.2 * b_star, spec)
    assert np.all(below.spikes == 0) and np.all(below.frequency == 0.0)
    assert np.all(above.spikes >= 4)
    period = (above.t_last - above.t_first) / (above.spikes - 1)
    assert np.all((period > 20.0) & (period < 250.0))
    assert np.allclose(above.frequency, 1.0 / period)


def test_the_threshold_holds_for_another_parameter_set() -> None:
    """The phase-plane set of the paper's Fig. 4 (a = 2, Ku = 2, Kus = 6, eps = 1/10)."""
    u0 = np.array([0.1, 0.3, 0.4, 0.45])
    onset = onset_threshold(u0, FIG4.snod, FIG4.a)
    assert list(onset.kind) == ["hopf", "hopf", "saddle-node", "saddle-node"]
    spec = MapSpec(params=FIG4.snod, a=FIG4.a, t_end=600.0, dt=0.1, t_transient=200.0,
                   z0=FIG4.z0, us0=FIG4.us0)  # fmt: skip
    assert np.all(integrate_points(u0, 0.8 * onset.b_star, spec).spikes == 0)
    assert np.all(integrate_points(u0, 1.2 * onset.b_star, spec).spikes >= 4)


def test_the_map_kernel_counts_what_simulate_and_detect_spikes_count() -> None:
    """The kernel's on-the-fly counting is the project's detector on a recorded run."""
    u0, b = np.array([0.75, 0.9, 1.05]), np.array([0.06, 0.02, 0.01])
    spec = MapSpec(t_end=300.0, dt=0.2, t_transient=100.0)
    r = integrate_points(u0, b, spec)
    traj = simulate(300.0, 0.2, CDC2025, z0=spec.z0, us0=spec.us0, A=1.0, u=u0[:, None],
                    b=b[:, None])  # fmt: skip
    for i in range(3):
        s = detect_spikes(traj.t, traj.z[i, :, 0], spec.z_on, spec.z_off)
        late = [t for t in s.times if t > spec.transient]
        assert r.spikes[i] == len(late) >= 2 and s.down == 0
        assert abs(r.t_first[i] - late[0]) <= spec.dt and abs(r.t_last[i] - late[-1]) <= spec.dt


def test_the_numeric_onset_of_a_small_map_is_within_one_cell_of_b_star() -> None:
    """40 x 40 over u0 in [0.72, 0.98] (Hopf and SNIC), b in [0, 0.045]: in every column the
    first b with periodic spikes is within one cell (1.2e-3) of b*.

    t_end = 1500 s: just above a SNIC the period grows like (b - b*)^(-1/2), so a short run
    would miss grid points barely above b*. The Hopf is subcritical: a spiking cycle coexists
    with the rest state in a thin strip below b* (under 1 % of b* here), which a start away
    from rest, (z, us) = (0.01, 0), can reach.
    """
    spec = MapSpec(u0_range=(0.72, 0.98), b_range=(0.0, 0.045), n_u0=40, n_b=40,
                   t_end=1500.0, dt=0.25, t_transient=300.0)  # fmt: skip
    fmap = frequency_map(spec, workers=1, progress=False)
    b_star, onset = fmap.onset.b_star, fmap.numeric_onset()
    cell = fmap.b[1] - fmap.b[0]
    kinds = set(fmap.onset.kind)
    assert kinds == {"hopf", "saddle-node"}
    assert np.all(np.abs(onset - b_star) <= cell)
    # ... and every grid point above b* spikes, none below the bistable strip.
    b = fmap.b[None, :]
    assert np.all(fmap.spikes[b > b_star[:, None]] >= 2)
    assert np.all(fmap.spikes[b < 0.99 * b_star[:, None]] == 0)
