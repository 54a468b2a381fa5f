"""Analysis of NOD and S-NOD: Lemma 1, Prop. 1, Prop. 2, bifurcation branches, phase planes.

Everything here is for the single agent with amplification a (paper eqs. (2) and (4)) and uses
one observation: for z != 0 the NOD equilibrium condition

    -d z + tanh((u0 + Ku z^2) a z + b) = 0   <=>   u0 = (artanh(d z) - b) / (a z) - Ku z^2

gives the equilibrium set as a graph u0 = U(z) over z in (-1/d, 1/d), so the branches of the
bifurcation diagram need no root finding and the saddle-node points are the zeros of U'(z).
The S-NOD z-nullcline is the same curve with u0 replaced by u0 - us. Time constants in [s].

The model constants come as a `SnodParams` (float fields only); the amplification a, the
basal attention u0 and the input b stay explicit: they are the variables of the analysis.
The NOD functions (branches, folds, U) use only params.d and params.Ku -- for an S-NOD set
they describe its fast z-subsystem at us = 0. The thresholds u0* = d/a and d^3/(3a) take
(d, a) alone, and `pq_coefficients` takes Ku as its variable (an array for plotting).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from snod_mujoco.model.params import SnodParams

__all__ = [
    "Branch",
    "Equilibrium",
    "SaddleNode",
    "bifurcation_branches",
    "classify_pitchfork",
    "classify_point",
    "critical_Ku",
    "critical_attention",
    "lemma1_coefficients",
    "nod_equilibrium_u0",
    "pq_coefficients",
    "saddle_nodes",
    "snod_equilibria",
    "snod_jacobian",
    "us_nullcline",
    "z_nullcline",
]

# Half-width of the z grid as a fraction of 1/d: artanh(d z) diverges at |z| = 1/d.
_Z_EDGE = 1.0 - 1e-9


# --------------------------------------------------------------------------- Lemma 1, Prop. 1
def critical_attention(d: float, a: float) -> float:
    """u0* = d / a, the pitchfork point of NOD (Lemma 1)."""
    return d / a


def critical_Ku(d: float, a: float) -> float:
    """d^3 / (3 a): the Ku at which the pitchfork turns from super- to subcritical (Prop. 1)."""
    return d**3 / (3.0 * a)


def lemma1_coefficients(u0: float, params: SnodParams, *, a: float) -> tuple[float, float, float]:
    """Taylor coefficients (c1, c3, c5) [1/s] of dz/dt = c1 z + c3 z^3 + c5 z^5 + O(z^7), b = 0.

    NOD (Lemma 1): uses params.d, params.Ku, params.tau_z.
    """
    d, Ku, tau_z = params.d, params.Ku, params.tau_z
    c1 = (a * u0 - d) / tau_z
    c3 = a * (Ku - a**2 * u0**3 / 3.0) / tau_z
    c5 = a**3 * u0**2 * (2.0 * a**2 * u0**3 / 15.0 - Ku) / tau_z
    return c1, c3, c5


def pq_coefficients(Ku: float | np.ndarray, *, d: float, a: float) -> tuple:
    """Prop. 1's p = Ku - d^3/(3a) and q = 2 d^3/(15 a) - Ku (cubic, quintic factors at u0*)."""
    return Ku - d**3 / (3.0 * a), 2.0 * d**3 / (15.0 * a) - Ku


def classify_pitchfork(params: SnodParams, *, a: float, rel_tol: float = 1e-12) -> str:
    """Prop. 1: 'supercritical' (Ku < d^3/(3a)), 'quintic' (equal within rel_tol), 'subcritical'."""
    kc = critical_Ku(params.d, a)
    if math.isclose(params.Ku, kc, rel_tol=rel_tol):
        return "quintic"
    return "supercritical" if params.Ku < kc else "subcritical"


# --------------------------------------------------------------------------- NOD branches
def _z_samples(d: float, n: int) -> np.ndarray:
    """n points in (0, 1/d), uniform in w = artanh(d z) up to w = 12: dense near |z| = 1/d,
    where U(z) climbs steeply, and still 3e-3/d apart near z = 0."""
    return np.tanh(np.linspace(12.0 / n, 12.0, n)) / d


def nod_equilibrium_u0(
    z: np.ndarray, params: SnodParams, *, a: float, b: float = 0.0
) -> np.ndarray:
    """U(z): the u0 at which z (0 < |z| < 1/d) is a NOD equilibrium."""
    z = np.asarray(z, dtype=float)
    return (np.arctanh(params.d * z) - b) / (a * z) - params.Ku * z**2


def _nod_slope(z: np.ndarray, u0: np.ndarray, p: SnodParams, *, a: float, b: float):
    """d(rhs)/dz * tau_z at an equilibrium (z, u0): negative means stable."""
    w = (u0 + p.Ku * z**2) * a * z + b
    return -p.d + a * (u0 + 3.0 * p.Ku * z**2) / np.cosh(w) ** 2


@dataclass(frozen=True)
class Branch:
    """A piece of equilibrium curve of one stability: arrays u0, z of equal length."""

    u0: np.ndarray
    z: np.ndarray
    stable: bool


@dataclass(frozen=True)
class SaddleNode:
    """A fold of the NOD equilibrium curve: (u0_dag, z_dag)."""

    u0: float
    z: float


def _split(u0: np.ndarray, z: np.ndarray, stable: np.ndarray) -> list[Branch]:
    """Cut a sampled curve into runs of equal stability."""
    out = []
    edges = np.flatnonzero(np.diff(stable.astype(int))) + 1
    for lo, hi in zip(np.r_[0, edges], np.r_[edges, len(z)], strict=True):
        if hi - lo >= 2:
            out.append(Branch(u0[lo:hi], z[lo:hi], bool(stable[lo])))
    return out


def bifurcation_branches(
    u0_range: tuple[float, float],
    params: SnodParams,
    *,
    a: float,
    b: float = 0.0,
    n: int = 4001,
) -> list[Branch]:
    """NOD equilibria over u0 in u0_range with their stability (the bifurcation diagram).

    Samples U(z) on n points per sign of z, keeps the part with u0 in range, and for b = 0
    adds the neutral branch z = 0 (stable for u0 < d/a). Points outside the range are cut,
    so a branch may come back as several pieces.
    """
    lo, hi = u0_range
    d = params.d
    branches: list[Branch] = []
    for sign in (1.0, -1.0):
        zs = sign * _z_samples(d, n)
        us = nod_equilibrium_u0(zs, params, a=a, b=b)
        stable = _nod_slope(zs, us, params, a=a, b=b) < 0.0
        inside = (us >= lo) & (us <= hi)
        # Split at range exits too: mark the out-of-range samples as their own runs.
        edges = np.flatnonzero(np.diff(inside.astype(int))) + 1
        for s, e in zip(np.r_[0, edges], np.r_[edges, n], strict=True):
            if inside[s]:
                branches += _split(us[s:e], zs[s:e], stable[s:e])
    if b == 0.0:
        u_star = critical_attention(d, a)
        for s, e, st in ((lo, min(hi, u_star), True), (max(lo, u_star), hi, False)):
            if e > s:
                branches.append(Branch(np.array([s, e]), np.zeros(2), st))
    return branches


def saddle_nodes(
    params: SnodParams, *, a: float, b: float = 0.0, n: int = 20001
) -> list[SaddleNode]:
    """Folds of the NOD equilibrium curve (zeros of U'(z)), sorted by z.

    For b = 0 and a subcritical pitchfork (Ku > d^3/(3a)) these are the pair (u0_dag, +-z_dag)
    of Prop. 2. U' is computed analytically and its sign changes refined with brentq.
    """
    d, Ku = params.d, params.Ku

    def dU(z: float) -> float:
        return (d * z / (1.0 - (d * z) ** 2) - (math.atanh(d * z) - b)) / (a * z * z) - (
            2.0 * Ku * z
        )

    out = []
    zmax = _Z_EDGE / d
    for sign in (1.0, -1.0):
        # Start off z = 0, where U' is a 0/0 difference quotient that loses digits.
        zs = sign * np.linspace(1e-3 / d, zmax, n)
        g = np.array([dU(x) for x in zs])
        for k in np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1])):
            zk = brentq(dU, zs[k], zs[k + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)
            u0k = float(nod_equilibrium_u0(np.array(zk), params, a=a, b=b))
            out.append(SaddleNode(u0k, zk))
    return sorted(out, key=lambda s: s.z)


# --------------------------------------------------------------------------- S-NOD phase plane
def us_nullcline(z: np.ndarray, params: SnodParams) -> np.ndarray:
    """us on the us-nullcline: us = Kus z^4."""
    return params.Kus * np.asarray(z, dtype=float) ** 4


def z_nullcline(
    u0: float, params: SnodParams, *, a: float, b: float = 0.0, n: int = 4001
) -> list[Branch]:
    """The z-nullcline of S-NOD (eq. (4)) in the (us, z) plane, split by z-stability.

    Each Branch carries us in its `u0` field (us = u0 - U(z)) and a flag for the sign of
    d(dz/dt)/dz. For b = 0 the line z = 0 is part of it (stable for us > u0 - d/a); it is
    returned over us in [u0 - d/a - 10, u0 - d/a + 10] for plotting.
    """
    out = []
    for sign in (1.0, -1.0):
        zs = sign * _z_samples(params.d, n)
        ueff = nod_equilibrium_u0(zs, params, a=a, b=b)
        stable = _nod_slope(zs, ueff, params, a=a, b=b) < 0.0
        out += _split(u0 - ueff, zs, stable)
    if b == 0.0:
        us_star = u0 - critical_attention(params.d, a)
        out.append(Branch(np.array([us_star, us_star + 10.0]), np.zeros(2), True))
        out.append(Branch(np.array([us_star - 10.0, us_star]), np.zeros(2), False))
    return out


def snod_jacobian(
    us: float, z: float, params: SnodParams, *, u0: float, a: float, b: float = 0.0
) -> np.ndarray:
    """Jacobian [1/s] of S-NOD (eq. (4)) in the state order (us, z)."""
    d, Ku, Kus, tau_z, tau_us = params.d, params.Ku, params.Kus, params.tau_z, params.tau_us
    g = u0 - us + Ku * z * z
    sech2 = 1.0 / math.cosh(g * a * z + b) ** 2
    dzdz = (-d + sech2 * a * (u0 - us + 3.0 * Ku * z * z)) / tau_z
    dzdus = -sech2 * a * z / tau_z
    return np.array([[-1.0 / tau_us, 4.0 * Kus * z**3 / tau_us], [dzdus, dzdz]])


def classify_point(J: np.ndarray, rel_tol: float = 1e-9) -> str:
    """Type of a planar equilibrium from its Jacobian J (2, 2).

    'saddle' (det < 0), 'saddle-node' (det = 0 within rel_tol * |J|^2), otherwise
    '{stable|unstable} {node|focus}' (node when the eigenvalues are real).
    """
    tr = float(np.trace(J))
    det = float(np.linalg.det(J))
    scale = float(np.sum(J * J))
    if abs(det) <= rel_tol * scale:
        return "saddle-node"
    if det < 0.0:
        return "saddle"
    kind = "node" if tr * tr - 4.0 * det >= 0.0 else "focus"
    return f"{'stable' if tr < 0.0 else 'unstable'} {kind}"


@dataclass(frozen=True)
class Equilibrium:
    """An S-NOD equilibrium (us, z), its type (see `classify_point`) and Jacobian."""

    us: float
    z: float
    kind: str
    jacobian: np.ndarray


def snod_equilibria(
    params: SnodParams, *, u0: float, a: float, b: float = 0.0, n: int = 20001
) -> list[Equilibrium]:
    """Equilibria of single-agent S-NOD (eq. (4)): intersections of the two nullclines.

    With us = Kus z^4 on the us-nullcline, z != 0 is an equilibrium when
    F(z) = u0 - Kus z^4 - U(z) = 0; sign changes of F on a grid are refined with brentq.
    For b = 0 the neutral point (0, 0) is added. Sorted by z.
    """

    Kus = params.Kus

    def F(z: float) -> float:
        return u0 - Kus * z**4 - float(nod_equilibrium_u0(np.array(z), params, a=a, b=b))

    zs_found: list[float] = [0.0] if b == 0.0 else []
    zmax = _Z_EDGE / params.d
    for sign in (1.0, -1.0):
        zs = sign * np.linspace(1e-6 / params.d, zmax, n)
        g = np.array([F(x) for x in zs])
        for k in np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1])):
            zs_found.append(brentq(F, zs[k], zs[k + 1], xtol=1e-15))
    out = []
    for z in sorted(zs_found):
        us = Kus * z**4
        J = snod_jacobian(us, z, params, u0=u0, a=a, b=b)
        out.append(Equilibrium(us, z, classify_point(J), J))
    return out
