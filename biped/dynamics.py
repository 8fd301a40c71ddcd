"""Rigid-body dynamics of a pinocchio model, written out in CasADi.

The PyPI ``pin`` wheel has no ``pinocchio.casadi``, so trajectory optimisation (the swing OCP)
cannot call pinocchio inside CasADi graphs. :class:`CasadiDynamics` reads a pinocchio
:class:`pinocchio.Model` (its tree, joint placements, joint types and body inertias) and builds
the same algorithms on CasADi symbols, so that every expression is differentiable:

- inverse dynamics by the recursive Newton–Euler algorithm (Featherstone 2008, Table 5.1), in
  pinocchio's conventions: spatial motions ``[linear; angular]`` in each joint's local frame,
  ``liMi = jointPlacement * M_joint(q)`` taking child to parent coordinates,

      v_i = liMi^-1 · v_parent + S_i q̇_i
      a_i = liMi^-1 · a_parent + S_i q̈_i + v_i × (S_i q̇_i),      a_0 = -g
      f_i = I_i a_i + v_i ×* (I_i v_i),   τ_i = S_iᵀ f_i,   f_parent += liMi · f_i

- the joint-space mass matrix ``M(q) = ∂τ/∂q̈`` of the gravity-free RNEA (exact, because τ is
  linear in q̈), and the bias ``h(q, v) = RNEA(q, v, 0)`` (pinocchio's ``nonLinearEffects``),
- forward dynamics ``q̈ = M(q)^-1 (τ - h(q, v))``.

Joint types: revolute and prismatic, about a coordinate axis or any unit axis; unbounded
revolute (``nq = 2``, stored as cos, sin); and the free-flyer (``nq = 7``: position, then the
quaternion x y z w; velocity ``[linear; angular]`` in the body frame). Other types raise
:class:`biped.errors.UnsupportedJoint`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as cs
import numpy as np
import pinocchio as pin

from biped.errors import UnsupportedJoint
from biped.spatial import (
    act_force,
    act_inv,
    as_casadi,
    cross_force,
    cross_motion,
    cross_motion_matrix,
    motion_transform_inv,
    quaternion_rotation,
    rodrigues,
    skew,
    spd_solve,
)

__all__ = ["SUPPORTED_JOINTS", "CasadiDynamics"]

_AXES = {
    "X": np.array([1.0, 0.0, 0.0]),
    "Y": np.array([0.0, 1.0, 0.0]),
    "Z": np.array([0.0, 0.0, 1.0]),
}

SUPPORTED_JOINTS: tuple[str, ...] = (
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
    "JointModelPX",
    "JointModelPY",
    "JointModelPZ",
    "JointModelPrismaticUnaligned",
    "JointModelFreeFlyer",
)
"""Pinocchio joint types that :class:`CasadiDynamics` expresses."""

Sym = Any  # casadi.SX, casadi.MX or casadi.DM: CasADi's types are not annotated.


@dataclass(frozen=True)
class _Joint:
    """One joint of the tree, read from the pinocchio model."""

    name: str
    kind: str  # "revolute", "revolute_unbounded", "prismatic" or "free_flyer"
    axis: np.ndarray  # unit axis in the joint frame (unused for the free-flyer)
    parent: int
    idx_q: int
    idx_v: int
    nq: int
    nv: int
    placement_rotation: np.ndarray  # jointPlacement: joint frame in the parent joint's frame
    placement_translation: np.ndarray
    mass: float
    lever: np.ndarray  # centre of mass in the joint frame [m]
    inertia_at_com: np.ndarray  # rotational inertia about the centre of mass [kg m²]


def _read_joint(model: pin.Model, index: int) -> _Joint:
    joint = model.joints[index]
    kind_name = joint.shortname()
    name = model.names[index]
    if kind_name not in SUPPORTED_JOINTS:
        raise UnsupportedJoint(name, kind_name, SUPPORTED_JOINTS)
    axis = np.zeros(3)
    if kind_name == "JointModelFreeFlyer":
        kind = "free_flyer"
    elif kind_name.endswith("Unaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float).copy()
        if kind_name.startswith("JointModelPrismatic"):
            kind = "prismatic"
        elif "Unbounded" in kind_name:
            kind = "revolute_unbounded"
        else:
            kind = "revolute"
    else:
        axis = _AXES[kind_name[-1]].copy()
        if kind_name.startswith("JointModelRUB"):
            kind = "revolute_unbounded"
        elif kind_name.startswith("JointModelR"):
            kind = "revolute"
        else:
            kind = "prismatic"
    placement = model.jointPlacements[index]
    inertia = model.inertias[index]
    return _Joint(
        name=name,
        kind=kind,
        axis=axis,
        parent=int(model.parents[index]),
        idx_q=int(joint.idx_q),
        idx_v=int(joint.idx_v),
        nq=int(joint.nq),
        nv=int(joint.nv),
        placement_rotation=np.array(placement.rotation),
        placement_translation=np.array(placement.translation),
        mass=float(inertia.mass),
        lever=np.array(inertia.lever),
        inertia_at_com=np.array(inertia.inertia),
    )


# --- Spatial algebra on CasADi 3-vectors (pinocchio's [linear; angular] order) -------------


def _inertia_times(joint: _Joint, linear: Sym, angular: Sym) -> tuple[Sym, Sym]:
    """Spatial inertia times motion: f = m (v - c × w), n = I_c w + c × f."""
    lever = cs.DM(joint.lever)
    force = joint.mass * (linear - cs.cross(lever, angular))
    return force, cs.DM(joint.inertia_at_com) @ angular + cs.cross(lever, force)


class CasadiDynamics:
    """Inverse and forward dynamics of a pinocchio model as CasADi expressions.

    Each method accepts CasADi SX/MX symbols or numbers (a numpy array becomes a ``DM``) and
    returns an expression of the same kind. Compiled :class:`casadi.Function` objects are built
    once on first use: :meth:`function` returns them by name.

    Args:
        model: A pinocchio model whose joints are in :data:`SUPPORTED_JOINTS`.

    Raises:
        UnsupportedJoint: If any joint has another type.

    Attributes:
        nq: Configuration size.
        nv: Velocity (tangent) size.
        gravity: Linear gravity acceleration in the world frame [m/s²], from ``model.gravity``.
        joint_names: The joint names, root first (pinocchio's order, universe excluded).
    """

    def __init__(self, model: pin.Model) -> None:
        self._joints = tuple(_read_joint(model, i) for i in range(1, model.njoints))
        self.nq = int(model.nq)
        self.nv = int(model.nv)
        self.gravity = np.array(model.gravity.linear, dtype=float)
        self.joint_names = tuple(joint.name for joint in self._joints)
        self._frames = {
            frame.name: (
                int(frame.parentJoint),
                np.array(frame.placement.rotation),
                np.array(frame.placement.translation),
            )
            for frame in model.frames
        }
        self._functions: dict[str, cs.Function] = {}

    # --- Joint kinematics ---------------------------------------------------------------

    def _joint_transform(self, joint: _Joint, q: Sym) -> tuple[Sym, Sym]:
        """``liMi = jointPlacement * M_joint(q)`` as (rotation, translation)."""
        q_j = q[joint.idx_q : joint.idx_q + joint.nq]
        if joint.kind == "revolute":
            rotation, translation = (
                rodrigues(joint.axis, cs.cos(q_j[0]), cs.sin(q_j[0])),
                cs.DM.zeros(3),
            )
        elif joint.kind == "revolute_unbounded":
            rotation, translation = rodrigues(joint.axis, q_j[0], q_j[1]), cs.DM.zeros(3)
        elif joint.kind == "prismatic":
            rotation, translation = cs.DM.eye(3), cs.DM(joint.axis) * q_j[0]
        else:  # free_flyer
            rotation, translation = quaternion_rotation(q_j[3:7]), q_j[0:3]
        placement_rotation = cs.DM(joint.placement_rotation)
        return (
            placement_rotation @ rotation,
            cs.DM(joint.placement_translation) + placement_rotation @ translation,
        )

    @staticmethod
    def _motion_subspace_times(joint: _Joint, x: Sym) -> tuple[Sym, Sym]:
        """``S_i x`` for the joint's tangent coordinates ``x`` (size ``nv``)."""
        if joint.kind in ("revolute", "revolute_unbounded"):
            return cs.DM.zeros(3), cs.DM(joint.axis) * x[0]
        if joint.kind == "prismatic":
            return cs.DM(joint.axis) * x[0], cs.DM.zeros(3)
        return x[0:3], x[3:6]

    @staticmethod
    def _motion_subspace_transpose(joint: _Joint, force: Sym, torque: Sym) -> Sym:
        """``S_iᵀ f``: the joint's generalised force."""
        if joint.kind in ("revolute", "revolute_unbounded"):
            return cs.dot(cs.DM(joint.axis), torque)
        if joint.kind == "prismatic":
            return cs.dot(cs.DM(joint.axis), force)
        return cs.vertcat(force, torque)

    # --- Kinematics ---------------------------------------------------------------------

    def joint_placements(self, q: Sym) -> list[tuple[Sym, Sym]]:
        """Each joint's frame in the world, ``oMi`` = (rotation, translation), root first."""
        q = as_casadi(q)
        placements: list[tuple[Sym, Sym]] = []
        for joint in self._joints:
            rotation, translation = self._joint_transform(joint, q)
            if joint.parent > 0:
                parent_rotation, parent_translation = placements[joint.parent - 1]
                rotation, translation = (
                    parent_rotation @ rotation,
                    parent_translation + parent_rotation @ translation,
                )
            placements.append((rotation, translation))
        return placements

    def frame_placement(self, q: Sym, frame: str) -> tuple[Sym, Sym]:
        """A frame's rotation and position [m] in the world at ``q`` (pinocchio's ``oMf``).

        Raises:
            KeyError: If the model has no such frame (the message lists those it has).
        """
        if frame not in self._frames:
            raise KeyError(f"no frame named {frame!r}; the model has: {', '.join(self._frames)}")
        parent, rotation, translation = self._frames[frame]
        if parent == 0:
            return cs.DM(rotation), cs.DM(translation)
        joint_rotation, joint_translation = self.joint_placements(q)[parent - 1]
        return (
            joint_rotation @ cs.DM(rotation),
            joint_translation + joint_rotation @ cs.DM(translation),
        )

    def frame_position(self, q: Sym, frame: str) -> Sym:
        """A frame's origin in the world at ``q`` [m], size 3."""
        return self.frame_placement(q, frame)[1]

    # --- Algorithms ---------------------------------------------------------------------

    def rnea(self, q: Sym, v: Sym, a: Sym, *, gravity: bool = True) -> Sym:
        """Inverse dynamics τ = M(q) q̈ + h(q, v) by recursive Newton–Euler.

        Args:
            q: Configuration, size ``nq``.
            v: Velocity, size ``nv`` [rad/s, m/s].
            a: Acceleration, size ``nv`` [rad/s², m/s²].
            gravity: Include gravity (``False`` gives the gravity-free dynamics).

        Returns:
            Generalised forces τ, size ``nv`` [N m, N].
        """
        q, v, a = (as_casadi(x) for x in (q, v, a))
        zero = cs.DM.zeros(3)
        g = cs.DM(-self.gravity) if gravity else zero
        transforms: list[tuple[Sym, Sym]] = []
        velocities: list[tuple[Sym, Sym]] = []
        accelerations: list[tuple[Sym, Sym]] = []
        forces: list[list[Sym]] = []
        for joint in self._joints:
            rotation, translation = self._joint_transform(joint, q)
            v_j = v[joint.idx_v : joint.idx_v + joint.nv]
            a_j = a[joint.idx_v : joint.idx_v + joint.nv]
            if joint.parent == 0:
                parent_v, parent_w, parent_a, parent_alpha = zero, zero, g, zero
            else:
                k = joint.parent - 1
                (parent_v, parent_w), (parent_a, parent_alpha) = velocities[k], accelerations[k]
            joint_v, joint_w = self._motion_subspace_times(joint, v_j)
            lin, ang = act_inv(rotation, translation, parent_v, parent_w)
            vel = (lin + joint_v, ang + joint_w)
            lin_a, ang_a = act_inv(rotation, translation, parent_a, parent_alpha)
            sa_lin, sa_ang = self._motion_subspace_times(joint, a_j)
            c_lin, c_ang = cross_motion(vel[0], vel[1], joint_v, joint_w)
            acc = (lin_a + sa_lin + c_lin, ang_a + sa_ang + c_ang)
            f_lin, f_ang = _inertia_times(joint, acc[0], acc[1])
            h_lin, h_ang = _inertia_times(joint, vel[0], vel[1])
            b_lin, b_ang = cross_force(vel[0], vel[1], h_lin, h_ang)
            transforms.append((rotation, translation))
            velocities.append(vel)
            accelerations.append(acc)
            forces.append([f_lin + b_lin, f_ang + b_ang])
        tau: list[Sym] = [None] * len(self._joints)
        for k in range(len(self._joints) - 1, -1, -1):
            joint = self._joints[k]
            force, torque = forces[k]
            tau[k] = self._motion_subspace_transpose(joint, force, torque)
            if joint.parent > 0:
                rotation, translation = transforms[k]
                pf, pt = act_force(rotation, translation, force, torque)
                forces[joint.parent - 1][0] = forces[joint.parent - 1][0] + pf
                forces[joint.parent - 1][1] = forces[joint.parent - 1][1] + pt
        ordered = sorted(zip(self._joints, tau, strict=True), key=lambda pair: pair[0].idx_v)
        return cs.vertcat(*[t for _, t in ordered])

    def nonlinear_effects(self, q: Sym, v: Sym) -> Sym:
        """Bias forces h(q, v) = C(q, v) v + g(q), pinocchio's ``nonLinearEffects`` [N m, N]."""
        return self.rnea(q, v, cs.DM.zeros(self.nv))

    def mass_matrix(self, q: Sym) -> Sym:
        """Joint-space inertia M(q), ``nv × nv`` (pinocchio's ``crba``, both triangles)."""
        q = as_casadi(q)
        kind = cs.MX if isinstance(q, cs.MX) else cs.SX
        a = kind.sym("a", self.nv)
        tau = self.rnea(q, cs.DM.zeros(self.nv), a, gravity=False)
        return cs.jacobian(tau, a)

    def forward_dynamics(self, q: Sym, v: Sym, tau: Sym, gravity: Sym | None = None) -> Sym:
        """Joint accelerations q̈ = M(q)⁻¹ (τ - h(q, v)) by the articulated-body algorithm.

        Featherstone's ABA (2008, Table 7.1), as pinocchio's ``aba``: it never forms M, and it
        is as accurate as pinocchio's where a symbolic ``solve(M, ·)`` (a QR without pivoting)
        loses digits on the light, fast feet. The 6 × 6 articulated inertia of a free-flyer is
        inverted by a Cholesky factorisation (it is symmetric positive definite).

            forward:  v_i = X_i v_λ + S_i q̇_i,  c_i = v_i × S_i q̇_i,
                      I^A_i = I_i,  p^A_i = v_i ×* I_i v_i
            backward: U_i = I^A_i S_i,  D_i = S_iᵀ U_i,  u_i = τ_i - S_iᵀ p^A_i,
                      I^a = I^A_i - U_i D_i⁻¹ U_iᵀ,  p^a = p^A_i + I^a c_i + U_i D_i⁻¹ u_i,
                      I^A_λ += X_iᵀ I^a X_i,  p^A_λ += X_iᵀ p^a
            forward:  a'_i = X_i a_λ + c_i (a_0 = -g),  q̈_i = D_i⁻¹ (u_i - U_iᵀ a'_i),
                      a_i = a'_i + S_i q̈_i

        Args:
            q: Configuration, size ``nq``.
            v: Velocity, size ``nv``.
            tau: Generalised forces, size ``nv`` [N m, N].
            gravity: The linear gravity in the world frame, size 3 [m/s²]; by default
                :attr:`gravity`. A root that translates without turning, with acceleration
                a, is a fixed root under the gravity g - a (what the swing's rising stance
                ankle uses).

        Returns:
            q̈, size ``nv`` [rad/s², m/s²].
        """
        q, v, tau = (as_casadi(x) for x in (q, v, tau))
        g_linear = cs.DM(self.gravity) if gravity is None else as_casadi(gravity)
        n = len(self._joints)
        xs: list[Sym] = []
        subspaces: list[Sym] = []
        velocities: list[Sym] = []
        biases: list[Sym] = []
        inertias: list[Sym] = []
        bias_forces: list[Sym] = []
        for joint in self._joints:
            rotation, translation = self._joint_transform(joint, q)
            x = motion_transform_inv(rotation, translation)
            s = _motion_subspace(joint)
            v_j = s @ v[joint.idx_v : joint.idx_v + joint.nv]
            parent_v = cs.DM.zeros(6) if joint.parent == 0 else velocities[joint.parent - 1]
            vel = x @ parent_v + v_j
            inertia = _spatial_inertia(joint)
            xs.append(x)
            subspaces.append(s)
            velocities.append(vel)
            biases.append(cross_motion_matrix(vel) @ v_j)
            inertias.append(inertia)
            bias_forces.append(-cross_motion_matrix(vel).T @ (inertia @ vel))
        gains, d_inverse_u, d_factors = [None] * n, [None] * n, [None] * n
        for k in range(n - 1, -1, -1):
            joint, s = self._joints[k], subspaces[k]
            u_mat = inertias[k] @ s
            d_mat = s.T @ u_mat
            u_vec = tau[joint.idx_v : joint.idx_v + joint.nv] - s.T @ bias_forces[k]
            d_inv_ut = spd_solve(d_mat, u_mat.T)
            d_inv_u = spd_solve(d_mat, u_vec)
            gains[k], d_inverse_u[k], d_factors[k] = u_mat, d_inv_u, d_inv_ut
            if joint.parent > 0:
                articulated = inertias[k] - u_mat @ d_inv_ut
                pa = bias_forces[k] + articulated @ biases[k] + u_mat @ d_inv_u
                p = joint.parent - 1
                inertias[p] = inertias[p] + xs[k].T @ articulated @ xs[k]
                bias_forces[p] = bias_forces[p] + xs[k].T @ pa
        gravity = cs.vertcat(-g_linear, cs.DM.zeros(3))
        accelerations: list[Sym] = [None] * n
        qdd: list[Sym] = [None] * n
        for k, joint in enumerate(self._joints):
            parent_a = gravity if joint.parent == 0 else accelerations[joint.parent - 1]
            a_prime = xs[k] @ parent_a + biases[k]
            qdd[k] = d_inverse_u[k] - d_factors[k] @ a_prime
            accelerations[k] = a_prime + subspaces[k] @ qdd[k]
        ordered = sorted(zip(self._joints, qdd, strict=True), key=lambda pair: pair[0].idx_v)
        return cs.vertcat(*[a for _, a in ordered])

    # --- Compiled functions -------------------------------------------------------------

    def function(self, name: str) -> cs.Function:
        """A compiled :class:`casadi.Function` on SX, built on first request.

        Args:
            name: ``"rnea"`` (q, v, a → τ), ``"mass_matrix"`` (q → M),
                ``"nonlinear_effects"`` (q, v → h) or ``"forward_dynamics"`` (q, v, τ → q̈).

        Raises:
            ValueError: For any other name.
        """
        if name not in self._functions:
            q = cs.SX.sym("q", self.nq)
            v = cs.SX.sym("v", self.nv)
            x = cs.SX.sym("x", self.nv)
            builders = {
                "rnea": lambda: cs.Function(
                    name, [q, v, x], [self.rnea(q, v, x)], ["q", "v", "a"], ["tau"]
                ),
                "mass_matrix": lambda: cs.Function(name, [q], [self.mass_matrix(q)], ["q"], ["M"]),
                "nonlinear_effects": lambda: cs.Function(
                    name, [q, v], [self.nonlinear_effects(q, v)], ["q", "v"], ["h"]
                ),
                "forward_dynamics": lambda: cs.Function(
                    name, [q, v, x], [self.forward_dynamics(q, v, x)], ["q", "v", "tau"], ["a"]
                ),
            }
            if name not in builders:
                raise ValueError(f"function name must be one of {sorted(builders)}, got {name!r}")
            self._functions[name] = builders[name]()
        return self._functions[name]


def _spatial_inertia(joint: _Joint) -> Sym:
    """6 × 6 spatial inertia in the joint frame: [[m I, -m [c]×], [m [c]×, I_c - m [c]×²]]."""
    m, cx = joint.mass, skew(cs.DM(joint.lever))
    return cs.vertcat(
        cs.horzcat(m * cs.DM.eye(3), -m * cx),
        cs.horzcat(m * cx, cs.DM(joint.inertia_at_com) - m * (cx @ cx)),
    )


def _motion_subspace(joint: _Joint) -> Sym:
    """The joint's 6 × nv motion subspace S."""
    if joint.kind in ("revolute", "revolute_unbounded"):
        return cs.vertcat(cs.DM.zeros(3), cs.DM(joint.axis))
    if joint.kind == "prismatic":
        return cs.vertcat(cs.DM(joint.axis), cs.DM.zeros(3))
    return cs.DM.eye(6)
