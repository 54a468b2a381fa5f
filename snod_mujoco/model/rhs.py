"""The S-NOD right-hand side (paper eq. (5); eq. (4) for one agent, eq. (2) for NOD) and the state
convention every integrator shares.

State convention
----------------
The opinions z and the slow regulators us are arrays of shape (..., N): the last axis is the
agent axis (N agents), leading axes are a batch (`simulate` uses (B, N)). The adjacency A is
(N, N), or (..., N, N) for one per batch element; a_ik weighs agent k's opinion in agent i's
coupling sum, a_ii is agent i's self-reinforcement, and a scalar a means one agent, A = [[a]].
u, b, h and the `SnodParams` fields broadcast against (..., N).

Only `as_adjacency`, `coupling` and `state_shape` below know where the agent axis is. A
future option axis (multi-option S-NOD, N_o options per agent) would be a trailing axis on
z, (..., N, N_o): those three functions change (the coupling then sums over axis -2), the
elementwise rest of `rhs_arrays` and the integrators do not.

Time is in seconds [s]; z and us are dimensionless; the rates are in [1/s].
"""

from __future__ import annotations

import numpy as np

from snod_mujoco.model.params import ArrayLike, SnodParams

__all__ = ["as_adjacency", "coupling", "rhs_arrays", "snod_rhs", "state_shape"]


def as_adjacency(A: ArrayLike) -> np.ndarray:
    """A as a float array (..., N, N); a scalar a becomes [[a]] (one agent)."""
    A = np.asarray(A, dtype=float)
    return A.reshape(1, 1) if A.ndim == 0 else A


def coupling(A: np.ndarray, z: np.ndarray, h: ArrayLike) -> np.ndarray:
    """sum_k a_ik z_k + h_i for A of shape (N, N) or (..., N, N) and z of shape (..., N).

    h is skipped when it is the Python scalar 0.0 (not merely equal to zero elsewhere).
    """
    # One agent: the sum has a single term, and a product gives the same bits, faster. Else an
    # elementwise product and a reduction over k: the same summation order for every batch
    # element, so batched and one-by-one runs stay bit-identical (matmul may not).
    s = A[..., 0] * z if A.shape[-1] == 1 else (A * z[..., np.newaxis, :]).sum(axis=-1)
    if np.isscalar(h) and h == 0.0:
        return s
    return s + h


def state_shape(A: np.ndarray, *shapes: tuple[int, ...], who: str = "simulate") -> tuple[int, int]:
    """The batched state shape (B, N) that A (N, N) or (B, N, N) and argument shapes imply.

    Every shape must broadcast against (B, N) by numpy rules; B = 1 when none has a batch axis.
    """
    n = A.shape[-1]
    if A.ndim < 2 or A.shape[-2] != n:
        raise ValueError(f"{who}: A must be (N, N) or (B, N, N), got {A.shape}")
    full = np.broadcast_shapes((n,), A.shape[:-1], *shapes)
    if len(full) > 2 or full[-1] != n:
        raise ValueError(f"{who}: arguments broadcast to {full}, expected (B, {n})")
    return (full[0] if len(full) == 2 else 1, n)


def rhs_arrays(
    z: np.ndarray,
    us: np.ndarray,
    A: np.ndarray,
    u: ArrayLike,
    b: ArrayLike,
    h: ArrayLike,
    p: SnodParams,
) -> tuple[np.ndarray, np.ndarray]:
    """`snod_rhs` on arrays already converted (A from `as_adjacency`): the integrators' core."""
    zz = z * z
    gain = u - us + p.Ku * zz
    dz = (np.tanh(gain * coupling(A, z, h) + b) - p.d * z) / p.tau_z
    dus = (p.Kus * (zz * zz) - us) / p.tau_us
    return dz, dus


def snod_rhs(
    z: ArrayLike,
    us: ArrayLike,
    params: SnodParams,
    *,
    A: ArrayLike,
    u: ArrayLike,
    b: ArrayLike = 0.0,
    h: ArrayLike = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Multi-agent S-NOD right-hand side (paper eq. (5)), batched.

    z, us: (..., N) opinions and slow regulators; params: the model constants; A: (N, N) or
    (..., N, N) adjacency (a scalar a: one agent); u: attention (the paper's u0; scalar or
    (..., N) -- the robot controller passes u0 + u_att); b, h: scalar or (..., N): input and
    an extra additive term inside the coupling sum (the robot's human-opinion proxy):

        tau_z dz/dt = -d z + tanh((u - us + Ku z^2) * (A @ z + h) + b)
        tau_us dus/dt = -us + Kus z^4

    Returns (dz/dt, dus/dt) [1/s], each of the broadcast state shape.
    """
    z = np.asarray(z, dtype=float)
    us = np.asarray(us, dtype=float)
    return rhs_arrays(z, us, as_adjacency(A), u, b, h, params)
