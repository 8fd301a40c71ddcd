"""Spatial algebra on CasADi symbols, what :mod:`biped.dynamics` is written in.

Rotations, motion and force transforms, their cross products, and a symmetric positive
definite solve, in Featherstone's notation with pinocchio's conventions.
"""

from __future__ import annotations

from typing import Any

import casadi as cs
import numpy as np

__all__ = [
    "act_force",
    "act_inv",
    "as_casadi",
    "cross_force",
    "cross_motion",
    "cross_motion_matrix",
    "motion_transform_inv",
    "quaternion_rotation",
    "rodrigues",
    "skew",
    "spd_solve",
]

Sym = Any  # casadi.SX, casadi.MX or casadi.DM: CasADi's types are not annotated.


def skew(a: Sym) -> Sym:
    """The cross-product matrix [a]× of a 3-vector."""
    return cs.vertcat(
        cs.horzcat(0, -a[2], a[1]),
        cs.horzcat(a[2], 0, -a[0]),
        cs.horzcat(-a[1], a[0], 0),
    )


def rodrigues(axis: np.ndarray, cos_t: Sym, sin_t: Sym) -> Sym:
    """Rotation by an angle about a unit axis: I + sin K + (1 - cos) K² with K = [axis]×."""
    k = skew(cs.DM(axis))
    return cs.DM.eye(3) + sin_t * k + (1 - cos_t) * (k @ k)


def quaternion_rotation(quaternion: Sym) -> Sym:
    """Rotation matrix of a unit quaternion stored (x, y, z, w), as Eigen writes it."""
    x, y, z, w = quaternion[0], quaternion[1], quaternion[2], quaternion[3]
    return cs.vertcat(
        cs.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        cs.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        cs.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def act_inv(rotation: Sym, translation: Sym, linear: Sym, angular: Sym) -> tuple[Sym, Sym]:
    """Motion in the parent frame to the child frame: M⁻¹ · m."""
    return (
        rotation.T @ (linear - cs.cross(translation, angular)),
        rotation.T @ angular,
    )


def act_force(rotation: Sym, translation: Sym, force: Sym, torque: Sym) -> tuple[Sym, Sym]:
    """Force in the child frame to the parent frame: M · f."""
    f = rotation @ force
    return f, rotation @ torque + cs.cross(translation, f)


def cross_motion(v: Sym, w: Sym, v2: Sym, w2: Sym) -> tuple[Sym, Sym]:
    """Spatial motion cross product (v, w) × (v2, w2)."""
    return cs.cross(w, v2) + cs.cross(v, w2), cs.cross(w, w2)


def cross_force(v: Sym, w: Sym, force: Sym, torque: Sym) -> tuple[Sym, Sym]:
    """Spatial motion-force cross product (v, w) ×* (f, n)."""
    return cs.cross(w, force), cs.cross(w, torque) + cs.cross(v, force)


def motion_transform_inv(rotation: Sym, translation: Sym) -> Sym:
    """6 × 6 matrix of M⁻¹ acting on motions: [[Rᵀ, -Rᵀ [p]×], [0, Rᵀ]].

    Its transpose maps forces from the child frame to the parent frame.
    """
    rt = rotation.T
    return cs.vertcat(cs.horzcat(rt, -rt @ skew(translation)), cs.horzcat(cs.DM.zeros(3, 3), rt))


def cross_motion_matrix(motion: Sym) -> Sym:
    """6 × 6 matrix of ``motion ×`` on motions: [[[w]×, [v]×], [0, [w]×]].

    Minus its transpose is ``motion ×*`` on forces.
    """
    wx, vx = skew(motion[3:6]), skew(motion[0:3])
    return cs.vertcat(cs.horzcat(wx, vx), cs.horzcat(cs.DM.zeros(3, 3), wx))


def spd_solve(matrix: Sym, rhs: Sym) -> Sym:
    """Solve ``matrix x = rhs`` for a small symmetric positive definite matrix by Cholesky."""
    n = matrix.shape[0]
    if n == 1:
        return rhs / matrix[0, 0]
    lower: list[list[Sym]] = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            total = matrix[i, j] - sum((lower[i][k] * lower[j][k] for k in range(j)), 0)
            lower[i][j] = cs.sqrt(total) if i == j else total / lower[j][j]
    columns = []
    for c in range(rhs.shape[1]):
        y: list[Sym] = []
        for i in range(n):
            y.append((rhs[i, c] - sum((lower[i][k] * y[k] for k in range(i)), 0)) / lower[i][i])
        x: list[Sym] = [None] * n
        for i in range(n - 1, -1, -1):
            x[i] = (y[i] - sum((lower[k][i] * x[k] for k in range(i + 1, n)), 0)) / lower[i][i]
        columns.append(cs.vertcat(*x))
    return cs.horzcat(*columns)


def as_casadi(x: Sym) -> Sym:
    """A CasADi value as it is, anything else as a ``casadi.DM`` of floats."""
    if isinstance(x, cs.SX | cs.MX | cs.DM):
        return x
    return cs.DM(np.asarray(x, dtype=float))
