"""`SnodParams`: the constants of the S-NOD model (paper eqs. (1)-(5)), in one place.

    tau_z  dz_i/dt  = -d z_i + tanh((u_i - us_i + Ku z_i^2) (sum_k a_ik z_k + h_i) + b_i)
    tau_us dus_i/dt = -us_i + Kus z_i^4

NOD (eqs. (1)-(2)) is the special case Kus = 0 with us = 0. What is *not* here: the adjacency A
(or the single agent's amplification a), the attention u (the paper's basal u0), the input b
and the extra coupling term h -- those are the analysis variables and the inputs, passed
next to the parameters wherever they are used.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = ["ArrayLike", "SnodParams"]

ArrayLike = float | np.ndarray | Sequence[float]


def _value(x: ArrayLike) -> float | np.ndarray:
    """A number (or 0-d array) becomes a Python float, anything else a float array."""
    if isinstance(x, numbers.Real) or np.ndim(x) == 0:
        return float(x)  # type: ignore[arg-type]
    return np.asarray(x, dtype=float)


@dataclass(frozen=True, kw_only=True)
class SnodParams:
    """The S-NOD model constants; every field keyword-only.

    Each field is a float, or a float array that broadcasts against the state (B, N) (a
    parameter grid: e.g. Ku of shape (B, 1) gives each batch element its own Ku). Numbers are
    stored as Python floats and sequences as float arrays, so a scalar parameter set runs the
    plain-float RK4 path of `rk4_step`. Equality between sets with array fields is numpy's
    (ambiguous for multi-element arrays): compare those field by field.

    Ku: positive-feedback gain on z^2 in the attention (dimensionless).
    Kus: slow-regulator gain (dimensionless); Kus = 0 (with us = 0) is NOD.
    d: damping (default 1.0).
    tau_z: opinion time constant [s] (default 1.0).
    tau_us: slow-regulator time constant [s] (default 10.0, i.e. tau_us / tau_z = 10).
    """

    Ku: float | np.ndarray
    Kus: float | np.ndarray
    d: float | np.ndarray = 1.0
    tau_z: float | np.ndarray = 1.0
    tau_us: float | np.ndarray = 10.0
    # Broadcast shape of all fields: () when every field is a float.
    shape: tuple[int, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = [f.name for f in fields(self) if f.init]
        for name in names:
            object.__setattr__(self, name, _value(getattr(self, name)))
        try:
            shape = np.broadcast_shapes(*(np.shape(getattr(self, n)) for n in names))
        except ValueError as err:
            raise ValueError(f"SnodParams: fields do not broadcast together: {err}") from None
        for name in ("tau_z", "tau_us"):
            if not np.all(np.asarray(getattr(self, name)) > 0.0):
                raise ValueError(f"SnodParams: {name} must be > 0 [s], got {getattr(self, name)}")
        object.__setattr__(self, "shape", shape)
