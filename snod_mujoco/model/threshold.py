"""The input threshold b*(u0) of single-agent S-NOD (eq. (4)): the onset of periodic spiking.

    tau_z  dz/dt  = -d z + tanh((u0 - us + Ku z^2) a z + b)
    tau_us dus/dt = -us + Kus z^4,            eps = tau_z / tau_us

(`rhs.snod_rhs` with one agent, A = [[a]].) Every equilibrium has us = Kus z^4, and its z gives
the input that holds it, b(z) = artanh(d z) - a z (u0 + Ku z^2 - Kus z^4): the branch of
equilibria is a graph over z in (-1/d, 1/d), odd in z. With w = z^2 and tanh(.) = d z at an
equilibrium, the Jacobian's trace and determinant do not depend on b:

    tau_z trace J        = a (1 - d^2 w)(u0 + 3 Ku w - Kus w^2) - d - eps
    tau_z tau_us det J   = d - a (1 - d^2 w)(u0 + 3 Ku w - 5 Kus w^2) = (1 - d^2 w) b'(z)

both cubics in w. An equilibrium is stable where trace J < 0 and det J > 0, so the stable
pieces of the branch are z-intervals between the cubics' roots, and b rises along each of
them (det J > 0 <=> b'(z) > 0): each holds a stable rest state for b in an open interval
(b(z_lo), b(z_hi)) (and its mirror image for -z). Raising b from 0, the agent rests while some
stable equilibrium exists; b* is the first b >= 0 outside the union of those intervals, and
the end that sets it names the onset: a trace root with det J > 0 is a Hopf bifurcation, a
determinant root a saddle-node (for the CDC-2025 set a saddle-node on an invariant circle,
SNIC: the map's spikes start there with a vanishing frequency). Kinds (`ONSET_KINDS`):

    "hopf"          trace J = 0, det J > 0 at b*
    "saddle-node"   det J = 0 at b* (the equilibrium disappears)
    "unstable-rest" no stable equilibrium at b = 0 (u0 above the pitchfork for the CDC set): b* = 0
    "never"         a stable equilibrium for every b >= 0: b* = inf

This follows the equilibria only: a subcritical Hopf's unstable cycle (spikes coexisting with
a stable rest just below b*) is not detected; started at rest, the agent spikes above b*.
The CDC-2025 paper (Belaustegui, Franci, Leonard) takes the first root of either cubic from
z = 0; for u0 < d/a that is the same point whenever no second stable piece overlaps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snod_mujoco.model.params import ArrayLike, SnodParams

__all__ = ["ONSET_KINDS", "Onset", "branch_input", "onset_threshold", "stability_polynomials"]

ONSET_KINDS = ("hopf", "saddle-node", "unstable-rest", "never")
_HOPF, _SN, _UNSTABLE, _NEVER = range(4)


@dataclass(frozen=True)
class Onset:
    """The spiking onset for each u0 (arrays of the broadcast shape of u0 and the parameters).

    b_star: the threshold input b* (dimensionless; 0 for "unstable-rest", inf for "never").
    z_star: the opinion of the equilibrium that is lost at b* (nan unless hopf / saddle-node).
    code: index into `ONSET_KINDS` (int8); `kind` gives the names.
    """

    u0: np.ndarray
    b_star: np.ndarray
    z_star: np.ndarray
    code: np.ndarray

    @property
    def kind(self) -> np.ndarray:
        """The onset kinds as strings ("hopf", "saddle-node", "unstable-rest", "never")."""
        return np.asarray(ONSET_KINDS, dtype=object)[self.code]


def branch_input(z: ArrayLike, u0: ArrayLike, params: SnodParams, a: ArrayLike = 1.0) -> np.ndarray:
    """b(z) = artanh(d z) - a z (u0 + Ku z^2 - Kus z^4): the input at which (z, us = Kus z^4)
    is an equilibrium (|d z| < 1; +-inf at |d z| = 1)."""
    return _branch_input(np.asarray(z, dtype=float), u0, a, params.d, params.Ku, params.Kus)


def _branch_input(
    z: np.ndarray, u0: ArrayLike, a: ArrayLike, d: ArrayLike, Ku: ArrayLike, Kus: ArrayLike
) -> np.ndarray:
    w = z * z
    with np.errstate(divide="ignore"):
        return np.arctanh(d * z) - a * z * (u0 + Ku * w - Kus * w * w)


def stability_polynomials(
    u0: ArrayLike, params: SnodParams, a: ArrayLike = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (..., 4), highest power first, of the cubics in w = z^2 whose roots bound
    the stable pieces of the branch: tau_z trace J (as above) and tau_z tau_us det J."""
    d, Ku, Kus = params.d, params.Ku, params.Kus
    eps = params.tau_z / params.tau_us
    u0, a, d, Ku, Kus, eps = np.broadcast_arrays(
        *(np.asarray(x, float) for x in (u0, a, d, Ku, Kus, eps))
    )
    dd = d * d

    # a (1 - dd w)(u0 + c1 w - c2 w^2) = a [c2 dd w^3 - (c2 + c1 dd) w^2 + (c1 - u0 dd) w + u0]
    def product(c1: np.ndarray, c2: np.ndarray) -> list[np.ndarray]:
        return [a * c2 * dd, -a * (c2 + c1 * dd), a * (c1 - u0 * dd), a * u0]

    tr = product(3.0 * Ku, Kus)
    tr[3] = tr[3] - d - eps
    det = [-c for c in product(3.0 * Ku, 5.0 * Kus)]
    det[3] = det[3] + d
    return np.stack(tr, axis=-1), np.stack(det, axis=-1)


def _cubic_roots(coef: np.ndarray) -> np.ndarray:
    """Real roots (n, 3) of cubics (n, 4) (highest first), nan where complex or absent;
    batched companion-matrix eigenvalues (lower degrees when leading coefficients vanish)."""
    n = coef.shape[0]
    out = np.full((n, 3), np.nan)
    lead = np.abs(coef) > 1e-300
    for deg in (3, 2, 1):
        rows = np.flatnonzero(lead[:, 3 - deg] & ~lead[:, : 3 - deg].any(axis=1))
        if rows.size == 0:
            continue
        c = coef[rows, 3 - deg :] / coef[rows, 3 - deg, None]
        comp = np.zeros((rows.size, deg, deg))
        comp[:, 0, :] = -c[:, 1:]
        comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
        lam = np.linalg.eigvals(comp)
        real = np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam.real))
        out[rows, :deg] = np.where(real, lam.real, np.nan)
    return out


def onset_threshold(u0: ArrayLike, params: SnodParams, a: ArrayLike = 1.0) -> Onset:
    """The threshold b*(u0) >= 0 above which single-agent S-NOD spikes, and its kind.

    u0: basal attention (any shape); params: `SnodParams` (d, Ku, Kus, tau_z, tau_us; eps =
    tau_z / tau_us; fields may be arrays broadcasting with u0); a: the self-reinforcement.
    Returns an `Onset` of the broadcast shape. Pure numpy (batched companion matrices).
    """
    tr, det = stability_polynomials(u0, params, a)
    shape = tr.shape[:-1]
    tr, det = tr.reshape(-1, 4), det.reshape(-1, 4)
    n = tr.shape[0]
    u0, a, d, Ku, Kus = (
        np.broadcast_to(np.asarray(x, float), shape).reshape(-1, 1)
        for x in (u0, a, params.d, params.Ku, params.Kus)
    )
    w_end = 1.0 / (d * d)  # |z| < 1/d
    # Boundaries in w: 0, the cubics' real roots in (0, w_end), w_end; each tagged by its kind.
    roots = np.concatenate([_cubic_roots(tr), _cubic_roots(det)], axis=1)  # (n, 6)
    roots = np.where((roots > 0.0) & (roots < w_end), roots, np.inf)
    w = np.concatenate([np.zeros((n, 1)), roots, w_end], axis=1)  # (n, 8)
    tags = np.repeat([[-1, *[_HOPF] * 3, *[_SN] * 3, _NEVER]], n, axis=0)
    order = np.argsort(w, axis=1, kind="stable")
    w, tags = np.take_along_axis(w, order, 1), np.take_along_axis(tags, order, 1)
    w = np.minimum(w, w_end)  # unused slots: empty pieces at the end
    # Stability of each piece (w[k], w[k+1]) from the cubics' signs at its midpoint.
    powers = (0.5 * (w[:, :-1] + w[:, 1:]))[..., None] ** np.arange(3, -1, -1)
    stable = ((powers * tr[:, None]).sum(-1) < 0.0) & ((powers * det[:, None]).sum(-1) > 0.0)
    stable &= w[:, 1:] > w[:, :-1]
    # Each stable piece holds a rest state for b in (b(z_lo), b(z_hi)); its mirror (z < 0)
    # for b in (-b(z_hi), -b(z_lo)). A piece from z = 0 joins its mirror: (-b(z_hi), b(z_hi)).
    z = np.sqrt(w)
    bz = _branch_input(z, u0, a, d, Ku, Kus)
    bz[:, -1] = np.inf
    lo, hi = bz[:, :-1], bz[:, 1:]
    joined = np.where(np.arange(lo.shape[1]) == 0, -hi, lo)  # piece 0 with its mirror
    nan = np.nan
    r_lo = np.concatenate([np.where(stable, joined, nan), np.where(stable, -hi, nan)], axis=1)
    r_hi = np.concatenate([np.where(stable, hi, nan), np.where(stable, -lo, nan)], axis=1)
    r_tag = np.concatenate([tags[:, 1:], tags[:, :-1]], axis=1)
    r_z = np.concatenate([z[:, 1:], -z[:, :-1]], axis=1)
    # March b up from 0 through overlapping open intervals: b* is where none carries on.
    cur = np.zeros(n)
    code = np.full(n, _UNSTABLE, dtype=np.int8)
    z_star = np.full(n, np.nan)
    for _ in range(r_lo.shape[1]):
        with np.errstate(invalid="ignore"):
            covers = (r_lo < cur[:, None]) & (r_hi > cur[:, None])
        rows = np.flatnonzero(covers.any(axis=1))
        if rows.size == 0:
            break
        k = np.argmax(np.where(covers[rows], r_hi[rows], -np.inf), axis=1)
        cur[rows], code[rows], z_star[rows] = r_hi[rows, k], r_tag[rows, k], r_z[rows, k]
    never = np.isinf(cur)
    code[never] = _NEVER
    z_star[never | (code == _UNSTABLE)] = np.nan
    u0_out = np.broadcast_to(u0.reshape(shape), shape).copy()
    return Onset(u0_out, cur.reshape(shape), z_star.reshape(shape), code.reshape(shape))
