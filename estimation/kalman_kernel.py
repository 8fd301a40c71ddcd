"""One leg's Kalman filter steps compiled: :class:`estimation.kalman.LegFilter` in floats.

The predict and the Joseph-form update of :mod:`estimation.kalman`, written out entry by entry
for the constant-velocity model F = [[I, Δt I], [0, I]], H = [I 0], R = σ² I, in place on the
filter's arrays: no 4 × 4 products through numpy's dispatch, no temporaries. The numpy form
stays in :class:`~estimation.kalman.LegFilter` as the reference (``compiled=False``); the
two agree to rounding (1e-15 relative; the tests hold them, and filterpy, to 1e-12).

Imported by :mod:`estimation.kalman` only; compiled on first use and cached on disk.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["inverse_ok", "mahalanobis2", "predict", "update"]


@numba.njit(cache=True, nogil=True)
def inverse_ok(a: float, b: float, c: float, d: float) -> bool:
    """Whether the 2 × 2 [[a, b], [c, d]] is clearly invertible (as ``_inverse2`` asks)."""
    determinant = a * d - b * c
    return determinant > 1e-12 * max(abs(a * d), abs(b * c), 1e-300)


@numba.njit(cache=True, nogil=True)
def predict(
    x: np.ndarray,
    P: np.ndarray,
    x_prior: np.ndarray,
    P_prior: np.ndarray,
    dt: float,
    ux: float,
    uy: float,
    q: float,
) -> None:
    """X ← F x + G u, P ← F P Fᵀ + Q (symmetrised); the prior copied out."""
    half_dt2 = 0.5 * dt * dt
    x[0] = x[0] + dt * x[2] + half_dt2 * ux
    x[1] = x[1] + dt * x[3] + half_dt2 * uy
    x[2] = x[2] + dt * ux
    x[3] = x[3] + dt * uy
    # A = F P: rows 0, 1 gain dt × rows 2, 3.
    A = np.empty((4, 4))
    for j in range(4):
        A[0, j] = P[0, j] + dt * P[2, j]
        A[1, j] = P[1, j] + dt * P[3, j]
        A[2, j] = P[2, j]
        A[3, j] = P[3, j]
    # F P Fᵀ = A Fᵀ: columns 0, 1 gain dt × columns 2, 3; then Q.
    q_pp, q_pv, q_vv = q * (dt**3 / 3.0), q * (dt**2 / 2.0), q * dt
    for i in range(4):
        P[i, 0] = A[i, 0] + dt * A[i, 2]
        P[i, 1] = A[i, 1] + dt * A[i, 3]
        P[i, 2] = A[i, 2]
        P[i, 3] = A[i, 3]
    for axis in range(2):
        P[axis, axis] += q_pp
        P[axis, axis + 2] += q_pv
        P[axis + 2, axis] += q_pv
        P[axis + 2, axis + 2] += q_vv
    _symmetrise(P)
    x_prior[:] = x
    P_prior[:, :] = P


@numba.njit(cache=True, nogil=True)
def mahalanobis2(x: np.ndarray, P: np.ndarray, zx: float, zy: float, r: float) -> float:
    """νᵀ S⁻¹ ν with ν = z - H x, S = H P Hᵀ + r I (``nan`` when S is not clearly invertible)."""
    a, b, c, d = P[0, 0] + r, P[0, 1], P[1, 0], P[1, 1] + r
    if not inverse_ok(a, b, c, d):
        return np.nan
    nx, ny = zx - x[0], zy - x[1]
    determinant = a * d - b * c
    return (nx * (d * nx - b * ny) + ny * (a * ny - c * nx)) / determinant


@numba.njit(cache=True, nogil=True)
def update(
    x: np.ndarray,
    P: np.ndarray,
    x_post: np.ndarray,
    P_post: np.ndarray,
    innovation: np.ndarray,
    S: np.ndarray,
    K: np.ndarray,
    zx: float,
    zy: float,
    r: float,
) -> float:
    """The Joseph-form update with a measured position; returns the NIS.

    Returns ``nan`` and changes nothing when S is not clearly invertible (the caller then
    takes numpy's path, which raises for a singular S).
    """
    a, b, c, d = P[0, 0] + r, P[0, 1], P[1, 0], P[1, 1] + r
    if not inverse_ok(a, b, c, d):
        return np.nan
    determinant = a * d - b * c
    i00, i01, i10, i11 = d / determinant, -b / determinant, -c / determinant, a / determinant
    nx, ny = zx - x[0], zy - x[1]
    # K = P Hᵀ S⁻¹ = P[:, :2] S⁻¹
    for i in range(4):
        K[i, 0] = P[i, 0] * i00 + P[i, 1] * i10
        K[i, 1] = P[i, 0] * i01 + P[i, 1] * i11
    for i in range(4):
        x[i] = x[i] + (K[i, 0] * nx + K[i, 1] * ny)
    # J = I - K H: J[:, :2] = I[:, :2] - K, J[:, 2:] = I[:, 2:].
    J = np.zeros((4, 4))
    for i in range(4):
        J[i, i] = 1.0
        J[i, 0] -= K[i, 0]
        J[i, 1] -= K[i, 1]
    JP = np.zeros((4, 4))
    for i in range(4):
        for j in range(4):
            total = 0.0
            for k in range(4):
                total += J[i, k] * P[k, j]
            JP[i, j] = total
    for i in range(4):
        for j in range(4):
            total = 0.0
            for k in range(4):
                total += JP[i, k] * J[j, k]
            P[i, j] = total + r * (K[i, 0] * K[j, 0] + K[i, 1] * K[j, 1])
    _symmetrise(P)
    innovation[0], innovation[1] = nx, ny
    S[0, 0], S[0, 1], S[1, 0], S[1, 1] = a, b, c, d
    x_post[:] = x
    P_post[:, :] = P
    return (nx * (d * nx - b * ny) + ny * (a * ny - c * nx)) / determinant


@numba.njit(cache=True, nogil=True)
def _symmetrise(P: np.ndarray) -> None:
    for i in range(4):
        for j in range(i + 1, 4):
            mean = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = mean
            P[j, i] = mean
