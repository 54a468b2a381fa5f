"""Periodic orbits of single-agent S-NOD (paper eq. (4)): the yellow curves of Fig. 4.

- `limit_cycle`: a stable spiking limit cycle (Fig. 4 (c), (d)). It integrates from an
  initial state past the transient and measures the period on the Poincare section
  side * z = level crossed upward (the rising edge of a decision spike), until two successive
  returns agree; then it samples one period.
- `homoclinic_orbit`: at u0 = u0* = d / a and b = 0 (Fig. 4 (b)) the neutral state (us, z) =
  (0, 0) is a saddle-node with eigenvalues 0 (eigenvector along z) and -1/tau_us (along us).
  Computed: the orbit from (Kus eps^4, side * eps) -- on the centre manifold to leading order,
  where dz/dt ~ c3 z^3 > 0 drives it away along z -- through one spike until it re-enters the
  disc of radius eps around the saddle-node, arriving along z = 0 (its stable direction) with
  z ~ 1e-15. From there the flow needs ~1 / (2 c3 z^2) > 1e28 s to leave again: to numerical
  precision the orbit closes at the saddle-node, a loop of infinite period (the paper's
  saddle-node homoclinic cycle). For u0 = u0* + delta the limit cycles of (c) have periods
  ~17..20 / delta s, diverging as delta -> 0, and approach this loop to within ~delta
  (tests/test_analysis.py).

The integrator is scipy's DOP853 (adaptive, rtol 1e-10 by default) on `snod_rhs`; the absolute
tolerance on z is tiny because on the cycles of (b), (c) z comes within 1e-11 .. 1e-16 of zero,
and the time spent there sets the period. Times in [s], z and us dimensionless.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from snod_mujoco.model.paper import FIG4, Fig4Params
from snod_mujoco.model.params import SnodParams
from snod_mujoco.model.rhs import snod_rhs

__all__ = ["Cycle", "HomoclinicOrbit", "Orbit", "fig4_cycles", "homoclinic_orbit", "limit_cycle"]

_ATOL = (1e-30, 1e-14)  # (z, us): z must be resolved far below 1e-16 (see the docstring)


@dataclass(frozen=True)
class Cycle:
    """One period of a stable limit cycle of eq. (4).

    t: (n,) sample times [s], 0 .. period; z, us: (n,) the state there, starting on the section
    (z[0] = side * level, rising) and, one period later, back on it. period [s]: the last
    return time; returns: the times between successive section crossings [s] (the first from
    the initial state: the transient), the last two equal within tol; closure: |(z, us)(period)
    - (z, us)(0)| after integrating the sampled period once more from its start (0 for an
    exact cycle; the integration error otherwise); side: +1 spikes up, -1 down.
    """

    t: np.ndarray
    z: np.ndarray
    us: np.ndarray
    period: float
    returns: tuple[float, ...]
    closure: float
    side: int


@dataclass(frozen=True)
class HomoclinicOrbit:
    """The saddle-node homoclinic loop of eq. (4) at u0 = u0*, b = 0 (module docstring),
    sampled at the solver's steps: t (n,) [s], z, us (n,), from (Kus eps^4, side * eps) until
    back within distance eps of (0, 0). excursion_time [s]: the time taken (~1400 s for eps =
    0.01, almost all of it leaving the saddle-node; it grows like 1 / eps^2 as eps -> 0: the
    loop's period is infinite); u0: the basal attention it was computed at."""

    t: np.ndarray
    z: np.ndarray
    us: np.ndarray
    eps: float
    excursion_time: float
    u0: float
    side: int


def _field(params: SnodParams, u0: float, a: float, b: float) -> Callable:
    def f(_t: float, x: np.ndarray) -> list[float]:
        dz, dus = snod_rhs(x[0], x[1], params, A=a, u=u0, b=b)
        return [dz.item(), dus.item()]

    return f


def _until(f: Callable, x: np.ndarray, g: Callable, direction: int, t_max: float, rtol: float):
    """Integrate from x until g(x) crosses zero in `direction` (terminal); the solve_ivp result
    (status 1 on the event). Raises RuntimeError if it never happens within t_max [s]."""

    def event(_t: float, y: np.ndarray) -> float:
        return g(y)

    event.terminal, event.direction = True, direction  # type: ignore[attr-defined]
    sol = solve_ivp(f, (0.0, t_max), x, method="DOP853", rtol=rtol, atol=_ATOL, events=event)
    if sol.status != 1:
        raise RuntimeError(f"no crossing within {t_max:g} s (ended at z={sol.y[0, -1]:.3g})")
    return sol


def limit_cycle(
    params: SnodParams,
    *,
    u0: float,
    a: float,
    b: float = 0.0,
    side: int = 1,
    level: float = 0.5,
    z0: float | None = None,
    us0: float = 0.01,
    n: int = 2001,
    rtol: float = 1e-10,
    tol: float = 1e-7,
    max_periods: int = 30,
    t_max: float = 1e4,
) -> Cycle:
    """The stable limit cycle of eq. (4) (single agent, amplification a, input b) that the
    state (z0, us0) converges to, with its spikes on `side` (+1 up, -1 down).

    Section: side * z = level crossed upward. Returns are integrated one by one until two
    successive return times agree within tol * period [s] and the us of the crossings within
    tol; then one period is sampled at n equally spaced times. z0 defaults to side * 0.01 (Fig.
    4's initial state). Raises RuntimeError when no spike on `side` comes within t_max [s]
    (a stable equilibrium; at u0 = u0* the homoclinic loop, whose period is infinite), or
    when the returns have not settled after max_periods.
    """
    f = _field(params, u0, a, b)
    x = np.array([side * 0.01 if z0 is None else z0, us0], dtype=float)
    returns: list[float] = []
    us_hits: list[float] = []
    for _ in range(max_periods + 1):
        elapsed = 0.0
        if side * x[0] >= level:  # on or above the section: wait for the spike to end
            down = _until(f, x, lambda y: side * y[0] - level, -1, t_max, rtol)
            x, elapsed = down.y[:, -1], down.t[-1]
        up = _until(f, x, lambda y: side * y[0] - level, 1, t_max, rtol)
        x = up.y[:, -1].copy()
        x[0] = side * level  # exactly on the section (the event is located to ~1e-12)
        returns.append(float(elapsed + up.t[-1]))
        us_hits.append(float(x[1]))
        if (
            len(returns) >= 3
            and abs(returns[-1] - returns[-2]) <= tol * returns[-1]
            and abs(us_hits[-1] - us_hits[-2]) <= tol
        ):
            break
    else:
        raise RuntimeError(f"limit_cycle: returns did not settle in {max_periods} periods")
    period = returns[-1]
    t = np.linspace(0.0, period, n)
    sol = solve_ivp(f, (0.0, period), x, method="DOP853", rtol=rtol, atol=_ATOL, t_eval=t)
    closure = float(np.hypot(*(sol.y[:, -1] - x)))
    return Cycle(t, sol.y[0], sol.y[1], period, tuple(returns), closure, side)


def homoclinic_orbit(
    params: SnodParams,
    *,
    a: float,
    u0: float | None = None,
    side: int = 1,
    eps: float = 0.01,
    rtol: float = 1e-10,
    t_max: float = 1e7,
) -> HomoclinicOrbit:
    """The saddle-node homoclinic loop of eq. (4) with b = 0 at u0 (default u0* = d / a),
    leaving (0, 0) along side * z (see the module docstring); eps: start offset and return
    radius (dimensionless). Raises RuntimeError if it does not spike and return by t_max [s].
    """
    u0 = params.d / a if u0 is None else u0
    f = _field(params, u0, a, 0.0)
    x = np.array([side * eps, params.Kus * eps**4])
    out = _until(f, x, lambda y: side * y[0] - 0.5, 1, t_max, rtol)  # the spike
    back = _until(f, out.y[:, -1], lambda y: math.hypot(*y) - eps, -1, t_max, rtol)
    t = np.r_[out.t, out.t[-1] + back.t[1:]]
    y = np.c_[out.y, back.y[:, 1:]]
    return HomoclinicOrbit(t, y[0], y[1], eps, float(t[-1]), u0, side)


Orbit = Cycle | HomoclinicOrbit


@functools.cache
def fig4_cycles(p: Fig4Params = FIG4) -> dict[int, tuple[Orbit, ...]]:
    """The yellow curves of Fig. 4 by panel index k (0..3 for (a)..(d)): for (u0, b) = (u0*, 0)
    the two homoclinic loops (up, down); for u0 > u0* the limit cycles, both sides for b = 0
    (symmetric pair), the side of b otherwise (the unique one); none for u0 < u0*. About 1 s,
    computed once per parameter set (cached: treat the result as read-only)."""
    u_star = p.d / p.a
    out: dict[int, tuple[Orbit, ...]] = {}
    for k, (u0, b) in enumerate(p.panels):
        if b == 0.0 and math.isclose(u0, u_star):
            out[k] = tuple(homoclinic_orbit(p.snod, a=p.a, u0=u0, side=s) for s in (1, -1))
        elif u0 > u_star:
            sides = (1, -1) if b == 0.0 else (1 if b > 0 else -1,)
            out[k] = tuple(limit_cycle(p.snod, u0=u0, a=p.a, b=b, side=s, us0=p.us0) for s in sides)
    return out
