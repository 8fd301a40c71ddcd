"""The swing as ballistic walking, with the seed's twist: muscles in the first half only.

Mochon & McMahon (1980) model the swing phase as a double pendulum (thigh; shank with the
foot) hung from the hip, and the stance leg as an inverted pendulum about the ankle, and show
that such a passive swing reproduces walking. The seed (§3.3) adds that muscle force acts in
the first half of the swing and the second half is passive, which is why a walker cannot turn
once a swing is half done. This module solves that swing as an optimal control problem:

- **model**: a planar (sagittal, x forward, z up) 3-link chain built as a pinocchio model from
  the :class:`~biped.model.HumanModel`'s segments — never typed in. Joint 1 is the stance ankle
  (stance leg: thigh + shank, straight, the upper body's mass as a point at the hip; the stance
  foot stays flat on the floor), joint 2 the swing hip, joint 3 the swing knee; the swing foot
  is rigid with the shank, perpendicular to it. Angles rotate about +y (z towards x):
  ``q1`` is the stance leg's lean (+ forward), ``q2`` the swing thigh relative to the stance
  leg (hip flexion is negative), ``q3`` the knee (flexion is positive);
- **controls**: hip and knee torque, piecewise constant on each interval of the first half of
  the swing, zero in the second half; no stance-ankle torque;
- **cost**: ∫ (τ_hip² + τ_knee²) dt;
- **boundary conditions**: at toe-off the swing toe is on the floor one step behind (it was
  just in contact, so its velocity is zero); at heel strike the heel is on the floor one step
  ahead and the knee is extended; over the swing the hip advances by the walking speed times
  the swing time;
- **path constraints**: the swing foot's heel and toe stay above the floor, and above the toe
  clearance (1 cm by default) in the middle 60 % of the swing; the heel comes down at heel
  strike (it does not graze the floor); no knee hyperextension;
- **transcription**: Hermite–Simpson collocation (30 intervals by default), solved by IPOPT
  through CasADi with exact Hessians.

:func:`build_swing_problem` returns the inspectable problem; :func:`solve_swing` its
solution, or raises :class:`~biped.errors.GaitInfeasible` with IPOPT's status. A
:class:`SwingCache` keeps solutions by parameters, so many similar walkers solve once.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as cs
import numpy as np
import pinocchio as pin

from biped.dynamics import CasadiDynamics
from biped.errors import GaitInfeasible
from biped.gait import GaitParameters
from biped.model import HumanModel
from common.checks import check_in_range, check_integer
from common.files import write_atomic

__all__ = [
    "SegmentParameters",
    "SwingCache",
    "SwingProblem",
    "SwingSolution",
    "SwingSpec",
    "SwingVerification",
    "build_swing_problem",
    "planar_swing_model",
    "solve_swing",
]

FORMULATION_VERSION = 1
"""Bumped whenever the OCP's model, constraints or solver options change: cached solutions of
another formulation are not reused."""

HEEL_STRIKE_DESCENT_MPS = 0.05
"""The heel's least downward speed at heel strike [m/s] (Winter 2009: about 0.05-0.2)."""
_SUCCESS = "Solve_Succeeded"
_ACCEPTABLE = "Solved_To_Acceptable_Level"
_JOINT_FRAMES = ("hip", "swing_knee", "swing_ankle")


@dataclass(frozen=True)
class SegmentParameters:
    """Sagittal-plane segment parameters of one subject, read from a :class:`HumanModel`.

    Centres of mass are given in the segment's joint frame at the neutral pose (x forward,
    z up): the thigh's relative to the hip, the shank-and-foot's relative to the knee.

    Attributes:
        thigh_length_m: Hip to knee [m].
        shank_length_m: Knee to ankle [m].
        ankle_height_m: Ankle to sole [m].
        heel_m: Heel behind the ankle, along the sole [m].
        toe_m: Toe tip ahead of the ankle, along the sole [m].
        hat_mass_kg: Head, arms and trunk (with the pelvis): a point mass at the hip [kg].
        thigh_mass_kg: One thigh [kg].
        thigh_com_m: (x, z) of the thigh's centre of mass [m].
        thigh_inertia_kgm2: Thigh inertia about the sagittal axis through its COM [kg m²].
        shank_mass_kg: One shank [kg].
        shank_com_m: (x, z) of the shank's centre of mass relative to the knee [m].
        shank_inertia_kgm2: Shank inertia about the sagittal axis through its COM [kg m²].
        foot_mass_kg: One foot [kg].
        foot_com_m: (x, z) of the foot's centre of mass relative to the knee [m].
        foot_inertia_kgm2: Foot inertia about the sagittal axis through its COM [kg m²].
    """

    thigh_length_m: float
    shank_length_m: float
    ankle_height_m: float
    heel_m: float
    toe_m: float
    hat_mass_kg: float
    thigh_mass_kg: float
    thigh_com_m: tuple[float, float]
    thigh_inertia_kgm2: float
    shank_mass_kg: float
    shank_com_m: tuple[float, float]
    shank_inertia_kgm2: float
    foot_mass_kg: float
    foot_com_m: tuple[float, float]
    foot_inertia_kgm2: float

    @property
    def leg_length_m(self) -> float:
        """Hip to ankle with the knee straight [m]."""
        return self.thigh_length_m + self.shank_length_m

    @classmethod
    def from_human(cls, human: HumanModel, side: str = "left") -> SegmentParameters:
        """Measure one leg of ``human`` at its neutral pose (both legs are alike)."""
        model, data = human.model, human.model.createData()
        q = human.neutral_configuration()
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)

        def body(joint: str) -> tuple[float, np.ndarray, float]:
            index = model.getJointId(joint)
            inertia = model.inertias[index]
            placement = data.oMi[index]
            com = placement.act(inertia.lever)
            rotational = placement.rotation @ inertia.inertia @ placement.rotation.T
            return float(inertia.mass), com, float(rotational[1, 1])

        hip = data.oMi[model.getJointId(f"{side}_hip_Z")].translation
        knee = data.oMi[model.getJointId(f"{side}_knee_Z")].translation
        ankle = data.oMi[model.getJointId(f"{side}_ankle_Z")].translation
        sole = data.oMf[human.frame_id(f"{side}_sole")].translation
        thigh_m, thigh_c, thigh_i = body(f"{side}_hip_Y")
        shank_m, shank_c, shank_i = body(f"{side}_knee_Z")
        foot_m, foot_c, foot_i = body(f"{side}_ankle_X")
        placement = data.oMf[human.frame_id(f"{side}_foot_segment")]
        vertices = np.concatenate(
            [v.mesh.vertices for v in human.visual_meshes if v.link == f"{side}_foot_segment"]
        )
        foot_x = (vertices @ placement.rotation.T + placement.translation)[:, 0] - ankle[0]
        hat = human.body_mass_kg("trunk")

        def xz(point: np.ndarray, origin: np.ndarray) -> tuple[float, float]:
            return float(point[0] - origin[0]), float(point[2] - origin[2])

        return cls(
            thigh_length_m=float(np.linalg.norm(hip - knee)),
            shank_length_m=float(np.linalg.norm(knee - ankle)),
            ankle_height_m=float(ankle[2] - sole[2]),
            heel_m=float(-foot_x.min()),
            toe_m=float(foot_x.max()),
            hat_mass_kg=hat,
            thigh_mass_kg=thigh_m,
            thigh_com_m=xz(thigh_c, hip),
            thigh_inertia_kgm2=thigh_i,
            shank_mass_kg=shank_m,
            shank_com_m=xz(shank_c, knee),
            shank_inertia_kgm2=shank_i,
            foot_mass_kg=foot_m,
            foot_com_m=xz(foot_c, knee),
            foot_inertia_kgm2=foot_i,
        )

    def key(self) -> tuple[float, ...]:
        """The parameters as a flat tuple rounded to 1e-9, for caching."""
        values: list[float] = []
        for item in dataclasses.astuple(self):
            values.extend(item if isinstance(item, tuple) else (item,))
        return tuple(round(float(v), 9) for v in values)


def _planar_inertia(mass: float, com_xz: tuple[float, float], inertia_yy: float) -> pin.Inertia:
    """A spatial inertia for the planar model: only I_yy acts in the sagittal plane."""
    lever = np.array([com_xz[0], 0.0, com_xz[1]])
    return pin.Inertia(mass, lever, np.diag([inertia_yy, inertia_yy, inertia_yy]))


def planar_swing_model(segments: SegmentParameters) -> pin.Model:
    """The 3-link sagittal model of the swing as a pinocchio model (see the module docstring).

    Frames: ``hip``, ``swing_knee``, ``swing_ankle``. The stance ankle is at (0, 0, ankle
    height) in the world. Heel and toe are placed by :func:`_foot_points`, because the foot
    turns at the ankle in early swing (:func:`plantarflexion_rad`).
    """
    model = pin.Model()
    model.name = "ballistic_swing"
    leg = segments.leg_length_m
    s = segments
    ankle = model.addJoint(
        0,
        pin.JointModelRY(),
        pin.SE3(np.eye(3), np.array([0.0, 0.0, s.ankle_height_m])),
        "stance_ankle",
    )
    # The stance leg: the knee straight, the thigh's COM measured from the hip going down, so in
    # the ankle's frame it is at leg + z (z < 0); the shank's the same from the knee.
    model.appendBodyToJoint(
        ankle,
        _planar_inertia(
            s.thigh_mass_kg, (s.thigh_com_m[0], leg + s.thigh_com_m[1]), s.thigh_inertia_kgm2
        ),
        pin.SE3.Identity(),
    )
    model.appendBodyToJoint(
        ankle,
        _planar_inertia(
            s.shank_mass_kg,
            (s.shank_com_m[0], s.shank_length_m + s.shank_com_m[1]),
            s.shank_inertia_kgm2,
        ),
        pin.SE3.Identity(),
    )
    model.appendBodyToJoint(
        ankle,
        pin.Inertia(s.hat_mass_kg, np.array([0.0, 0.0, leg]), np.zeros((3, 3))),
        pin.SE3.Identity(),
    )
    hip = model.addJoint(
        ankle, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, leg])), "swing_hip"
    )
    model.appendBodyToJoint(
        hip,
        _planar_inertia(s.thigh_mass_kg, s.thigh_com_m, s.thigh_inertia_kgm2),
        pin.SE3.Identity(),
    )
    knee = model.addJoint(
        hip,
        pin.JointModelRY(),
        pin.SE3(np.eye(3), np.array([0.0, 0.0, -s.thigh_length_m])),
        "swing_knee",
    )
    model.appendBodyToJoint(
        knee,
        _planar_inertia(s.shank_mass_kg, s.shank_com_m, s.shank_inertia_kgm2),
        pin.SE3.Identity(),
    )
    model.appendBodyToJoint(
        knee,
        _planar_inertia(s.foot_mass_kg, s.foot_com_m, s.foot_inertia_kgm2),
        pin.SE3.Identity(),
    )
    for name, joint, xyz in (
        ("hip", hip, (0.0, 0.0, 0.0)),
        ("swing_knee", knee, (0.0, 0.0, 0.0)),
        ("swing_ankle", knee, (0.0, 0.0, -s.shank_length_m)),
    ):
        model.addFrame(
            pin.Frame(name, joint, pin.SE3(np.eye(3), np.array(xyz)), pin.FrameType.OP_FRAME)
        )
    return model


@dataclass(frozen=True)
class SwingSpec:
    """What one swing must do.

    Attributes:
        step_from_m: The previous step: how far behind the stance ankle the swing foot stood
            before toe-off [m], in [0, 2.5]; 0 for a first step from standing.
        step_to_m: The step this swing makes: how far ahead of the stance ankle it lands [m],
            in [0, 2.5]; 0 for a step that lands beside the stance foot.
        swing_time_s: Toe-off to heel strike [s], in [0.2, 1.5].
        hip_travel_m: How far the hip advances during the swing [m], in [0, 1.5].
        clearance_m: Minimum toe (and heel) clearance in mid-swing [m], in [0, 0.1].
        toe_off_plantarflexion_rad: Ankle plantarflexion at toe-off [rad], in [0, 0.7]
            (Winter 2009: ≈ 20°); it returns to neutral by mid-swing.
        intervals: Collocation intervals, even, in [8, 200]; the first half carry torque.
    """

    step_from_m: float
    step_to_m: float
    swing_time_s: float
    hip_travel_m: float
    clearance_m: float = 0.01
    toe_off_plantarflexion_rad: float = 0.35
    intervals: int = 30

    def __post_init__(self) -> None:
        check_in_range("step_from_m", self.step_from_m, 0.0, 2.5, "m")
        check_in_range("step_to_m", self.step_to_m, 0.0, 2.5, "m")
        check_in_range("swing_time_s", self.swing_time_s, 0.2, 1.5, "s")
        check_in_range("hip_travel_m", self.hip_travel_m, 0.0, 1.5, "m")
        check_in_range("clearance_m", self.clearance_m, 0.0, 0.1, "m")
        check_in_range("toe_off_plantarflexion_rad", self.toe_off_plantarflexion_rad, 0.0, 0.7)
        check_integer("intervals", self.intervals, 8, 200)
        if self.intervals % 2:
            raise ValueError(f"intervals must be even and in [8, 200], got {self.intervals!r}")

    def __str__(self) -> str:
        return (
            f"a swing from {self.step_from_m:.3f} m behind to {self.step_to_m:.3f} m ahead in "
            f"{self.swing_time_s:.3f} s, the hip travelling {self.hip_travel_m:.3f} m"
        )

    @classmethod
    def steady(cls, gait: GaitParameters, **kwargs: Any) -> SwingSpec:
        """The swing of a steady walk: one step behind to one step ahead, the hip at speed."""
        return cls(
            step_from_m=gait.step_length_m,
            step_to_m=gait.step_length_m,
            swing_time_s=gait.swing_time_s,
            hip_travel_m=gait.speed_mps * gait.swing_time_s,
            **kwargs,
        )

    @property
    def dt_s(self) -> float:
        """Length of one shooting interval [s]."""
        return self.swing_time_s / self.intervals


@dataclass
class SwingProblem:
    """The transcribed OCP, before solving: inspect or change it, then :func:`solve_swing`.

    Attributes:
        spec: What the swing must do.
        segments: The subject's segment parameters.
        model: The planar pinocchio model the dynamics come from.
        opti: The CasADi ``Opti`` problem.
        states: Decision variables, 6 × (intervals + 1): q1 q2 q3 v1 v2 v3 at each node.
        torques: Decision variables, 2 × intervals/2: hip and knee torque [N m] of the active
            half.
        dynamics: The CasADi dynamics of :attr:`model`.
    """

    spec: SwingSpec
    segments: SegmentParameters
    model: pin.Model
    opti: cs.Opti
    states: Any
    torques: Any
    dynamics: CasadiDynamics = field(repr=False)


def _state_derivative(dynamics: CasadiDynamics) -> cs.Function:
    x = cs.SX.sym("x", 6)
    u = cs.SX.sym("u", 2)
    tau = cs.vertcat(0, u)
    acceleration = dynamics.forward_dynamics(x[0:3], x[3:6], tau)
    return cs.Function("xdot", [x, u], [cs.vertcat(x[3:6], acceleration)])


def plantarflexion_rad(fraction: np.ndarray | float, toe_off_rad: float) -> np.ndarray:
    """The swing foot's plantarflexion relative to the shank at a fraction of the swing [rad].

    p0 cos²(π s) for s ≤ 1/2, then 0: the ankle returns from its toe-off plantarflexion to
    neutral by mid-swing (Winter 2009: ≈ 20° at toe-off, neutral by mid-swing) with zero rate
    at both ends. It is kinematic: the foot's mass stays rigid with the shank at the neutral
    angle, so the passive second half is exactly the 3-link pendulum.
    """
    s = np.clip(np.asarray(fraction, dtype=float), 0.0, 1.0)
    return np.where(s <= 0.5, toe_off_rad * np.cos(np.pi * s) ** 2, 0.0)


def _foot_points(
    ankle_x: Any, ankle_z: Any, shank_angle: Any, plantarflexion: Any, segments: SegmentParameters
) -> dict[str, tuple[Any, Any]]:
    """(x, z) of heel and toe: the sole points rotated with the shank and the ankle, about +y.

    Works on numbers, numpy arrays and CasADi symbols alike.
    """
    sin, cos = (cs.sin, cs.cos) if isinstance(shank_angle, cs.SX | cs.MX) else (np.sin, np.cos)
    angle = shank_angle + plantarflexion
    c, s = cos(angle), sin(angle)
    points = {}
    for name, x_local in (("swing_heel", -segments.heel_m), ("swing_toe", segments.toe_m)):
        z_local = -segments.ankle_height_m
        points[name] = (ankle_x + x_local * c + z_local * s, ankle_z - x_local * s + z_local * c)
    return points


def _foot_function(dynamics: CasadiDynamics, segments: SegmentParameters) -> cs.Function:
    """State and plantarflexion → heel and toe (x, z) [m], the toe's and heel's velocity."""
    x = cs.SX.sym("x", 6)
    plantarflexion = cs.SX.sym("p")
    ankle = dynamics.frame_position(x[0:3], "swing_ankle")
    points = _foot_points(ankle[0], ankle[2], x[0] + x[1] + x[2], plantarflexion, segments)
    heel = cs.vertcat(*points["swing_heel"])
    toe = cs.vertcat(*points["swing_toe"])
    toe_velocity = cs.jacobian(toe, x[0:3]) @ x[3:6]
    heel_velocity = cs.jacobian(heel, x[0:3]) @ x[3:6]
    return cs.Function("foot", [x, plantarflexion], [heel, toe, toe_velocity, heel_velocity])


def _clearance_floor(fraction: float, clearance_m: float) -> float:
    """Lowest height [m] the heel and toe may have at a fraction of the swing.

    The toe clearance from 20 % to 80 % of the swing, where the minimum toe clearance of
    walking falls (near mid-swing); the floor before and after, where the foot leaves and
    reaches it.
    """
    return clearance_m if 0.2 <= fraction <= 0.8 else 0.0


def _boundary_configurations(
    segments: SegmentParameters, spec: SwingSpec
) -> tuple[np.ndarray, np.ndarray]:
    """Q at toe-off and at heel strike that meet the boundary conditions (for the guess)."""
    from scipy.optimize import fsolve

    leg, ankle_z = segments.leg_length_m, segments.ankle_height_m
    thigh, shank = segments.thigh_length_m, segments.shank_length_m

    def foot(q: np.ndarray, plantarflexion: float) -> dict[str, tuple[Any, Any]]:
        hip = np.array([leg * math.sin(q[0]), ankle_z + leg * math.cos(q[0])])
        a_thigh, a_shank = q[0] + q[1], q[0] + q[1] + q[2]
        knee = hip + thigh * np.array([-math.sin(a_thigh), -math.cos(a_thigh)])
        ankle = knee + shank * np.array([-math.sin(a_shank), -math.cos(a_shank)])
        return _foot_points(ankle[0], ankle[1], a_shank, plantarflexion, segments)

    def end_residual(unknown: np.ndarray) -> np.ndarray:
        x, z = foot(np.array([unknown[0], unknown[1], 0.0]), 0.0)["swing_heel"]
        return np.array([x - (spec.step_to_m - segments.heel_m), z])

    with warnings.catch_warnings():  # a poor guess is IPOPT's to refine or to refuse
        warnings.simplefilter("ignore", RuntimeWarning)
        lean_end, hip_end = fsolve(end_residual, np.array([0.3, -0.6]))
    lean_start = math.asin(
        float(np.clip(math.sin(lean_end) - spec.hip_travel_m / leg, -0.99, 0.99))
    )

    def start_residual(unknown: np.ndarray) -> np.ndarray:
        point = foot(
            np.array([lean_start, unknown[0], unknown[1]]), spec.toe_off_plantarflexion_rad
        )
        x, z = point["swing_toe"]
        return np.array([x - (segments.toe_m - spec.step_from_m), z])

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        hip_start, knee_start = fsolve(start_residual, np.array([0.2, 0.9]))
    return (
        np.array([lean_start, hip_start, abs(knee_start)]),
        np.array([lean_end, hip_end, 0.0]),
    )


def _initial_guess(segments: SegmentParameters, spec: SwingSpec) -> np.ndarray:
    """States along a plausible swing between the boundary configurations (IPOPT refines it).

    The stance lean and the swing thigh's absolute angle go linearly; the knee adds a
    flexion bump early in the swing, which lifts the foot over the floor.
    """
    start, end = _boundary_configurations(segments, spec)
    s = np.linspace(0.0, 1.0, spec.intervals + 1)
    lean = start[0] + (end[0] - start[0]) * s
    thigh = (start[0] + start[1]) + ((end[0] + end[1]) - (start[0] + start[1])) * s
    knee = start[2] * (1 - s) + 0.5 * np.sin(np.pi * s) ** 2 * (s < 0.7) + 0.0 * s
    q = np.vstack([lean, thigh - lean, np.maximum(knee, 0.0)])
    v = np.gradient(q, spec.dt_s, axis=1)
    return np.vstack([q, v])


def build_swing_problem(
    human_or_segments: HumanModel | SegmentParameters, spec: SwingSpec
) -> SwingProblem:
    """Transcribe the swing OCP (see the module docstring) for a subject and a spec."""
    segments = (
        human_or_segments
        if isinstance(human_or_segments, SegmentParameters)
        else SegmentParameters.from_human(human_or_segments)
    )
    model = planar_swing_model(segments)
    dynamics = CasadiDynamics(model)
    xdot = _state_derivative(dynamics)
    foot = _foot_function(dynamics, segments)
    leg = segments.leg_length_m

    opti = cs.Opti()
    n = spec.intervals
    active = n // 2
    states = opti.variable(6, n + 1)
    torques = opti.variable(2, active)
    # Hermite-Simpson collocation (separated form), the torque constant on each interval:
    #   x_m = (x_k + x_k+1) / 2 + h/8 (f_k - f_k+1),   x_k+1 = x_k + h/6 (f_k + 4 f_m + f_k+1)
    midpoints = opti.variable(6, n)
    controls = cs.horzcat(torques, cs.DM.zeros(2, n - active))
    rates = xdot.map(n)
    left, right = states[:, :n], states[:, 1:]
    f_left, f_right = rates(left, controls), rates(right, controls)
    f_mid = rates(midpoints, controls)
    h = spec.dt_s
    opti.subject_to(midpoints == (left + right) / 2 + h / 8 * (f_left - f_right))
    opti.subject_to(right == left + h / 6 * (f_left + 4 * f_mid + f_right))

    start, end = states[:, 0], states[:, n]
    p0 = spec.toe_off_plantarflexion_rad
    _, toe_start, toe_start_velocity, _ = foot(start, p0)
    heel_end, _, _, heel_velocity = foot(end, 0.0)
    opti.subject_to(toe_start == cs.vertcat(segments.toe_m - spec.step_from_m, 0.0))
    opti.subject_to(toe_start_velocity == 0)
    opti.subject_to(heel_end == cs.vertcat(spec.step_to_m - segments.heel_m, 0.0))
    opti.subject_to(end[2] == 0)  # knee extended at heel strike
    opti.subject_to(heel_velocity[1] <= -HEEL_STRIKE_DESCENT_MPS)  # lands, does not graze
    opti.subject_to(leg * (cs.sin(end[0]) - cs.sin(start[0])) == spec.hip_travel_m)
    opti.subject_to(opti.bounded(-0.8, states[0, :], 0.8))
    opti.subject_to(opti.bounded(0.0, states[2, :], 2.4))  # no hyperextension
    opti.subject_to(opti.bounded(-300.0, torques, 300.0))
    for k in range(1, n):
        fraction = k / n
        floor = _clearance_floor(fraction, spec.clearance_m)
        heel, toe, _, _ = foot(states[:, k], float(plantarflexion_rad(fraction, p0)))
        opti.subject_to(heel[1] >= floor)
        opti.subject_to(toe[1] >= floor)

    opti.minimize(spec.dt_s * cs.sumsqr(torques))
    guess = _initial_guess(segments, spec)
    opti.set_initial(states, guess)
    opti.set_initial(midpoints, (guess[:, :-1] + guess[:, 1:]) / 2)
    opti.set_initial(torques, 0.0)
    opti.solver(
        "ipopt",
        {"print_time": False, "expand": True},
        {"print_level": 0, "sb": "yes", "max_iter": 1000, "tol": 1e-9, "acceptable_tol": 1e-6},
    )
    return SwingProblem(spec, segments, model, opti, states, torques, dynamics)


@dataclass(frozen=True)
class SwingVerification:
    """The solution re-integrated by pinocchio's ABA with scipy's DOP853 (rtol 1e-11).

    Attributes:
        max_ankle_deviation_m: Largest distance between the OCP's swing-ankle path and the
            re-integrated one at the shooting nodes [m].
        heel_strike_error_s: Re-integrated time the heel reaches the floor minus the OCP's
            swing time [s].
        passive_energy_drift: |ΔE| / E over the passive half, E = kinetic + potential with the
            floor as zero [-].
        ocp_passive_energy_drift: The same on the OCP's own (Hermite–Simpson) states [-].
    """

    max_ankle_deviation_m: float
    heel_strike_error_s: float
    passive_energy_drift: float
    ocp_passive_energy_drift: float


@dataclass(frozen=True)
class SwingSolution:
    """A solved swing.

    Attributes:
        spec: What was asked.
        segments: The subject's segment parameters.
        time_s: Node times from toe-off, shape (intervals + 1,) [s].
        q: Joint angles at the nodes, shape (intervals + 1, 3) [rad]: stance lean, hip, knee.
        v: Joint velocities at the nodes, shape (intervals + 1, 3) [rad/s].
        torque_nm: Hip and knee torque per interval, shape (intervals, 2) [N m]; zero in the
            second half.
        status: IPOPT's return status.
        iterations: IPOPT iterations.
        solve_time_s: Wall time of the solve [s].
        cost: ∫ τ² dt [N² m² s].
    """

    spec: SwingSpec
    segments: SegmentParameters
    time_s: np.ndarray
    q: np.ndarray
    v: np.ndarray
    torque_nm: np.ndarray
    status: str
    iterations: int
    solve_time_s: float
    cost: float

    def __post_init__(self) -> None:
        for array in (self.time_s, self.q, self.v, self.torque_nm):
            array.setflags(write=False)

    def model(self) -> pin.Model:
        """The planar pinocchio model this swing was solved on."""
        return planar_swing_model(self.segments)

    def frame_paths(self, q: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """World (x, z) of the planar model's frames at each node [m], shape (nodes, 2).

        The stance ankle is at x = 0; z is height above the floor.
        """
        model = self.model()
        data = model.createData()
        q = self.q if q is None else q
        paths: dict[str, list[np.ndarray]] = {name: [] for name in _JOINT_FRAMES}
        for row in q:
            pin.framesForwardKinematics(model, data, row)
            for name in _JOINT_FRAMES:
                position = data.oMf[model.getFrameId(name)].translation
                paths[name].append(np.array([position[0], position[2]]))
        result = {name: np.array(rows) for name, rows in paths.items()}
        fraction = np.linspace(0.0, 1.0, len(q))
        points = _foot_points(
            result["swing_ankle"][:, 0],
            result["swing_ankle"][:, 1],
            q.sum(axis=1),
            plantarflexion_rad(fraction, self.spec.toe_off_plantarflexion_rad),
            self.segments,
        )
        for name, (x, z) in points.items():
            result[name] = np.column_stack([x, z])
        return result

    def torque_at(self, t_s: float) -> np.ndarray:
        """Hip and knee torque at a time in the swing [N m] (piecewise constant)."""
        k = min(int(t_s / self.spec.dt_s), self.spec.intervals - 1)
        return np.array(self.torque_nm[max(k, 0)])

    def peak_knee_flexion_rad(self) -> float:
        """Largest knee flexion during the swing [rad]."""
        return float(self.q[:, 2].max())

    def min_toe_clearance_m(self) -> float:
        """Lowest point of the foot (heel or toe) in the middle 60 % of the swing [m]."""
        paths = self.frame_paths()
        fraction = self.time_s / self.spec.swing_time_s
        middle = (fraction >= 0.2) & (fraction <= 0.8)
        low = np.minimum(paths["swing_heel"][:, 1], paths["swing_toe"][:, 1])
        return float(low[middle].min())

    def energy_j(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Kinetic plus potential energy [J] (the floor at zero) at each row of q, v."""
        model = self.model()
        data = model.createData()
        energies = []
        for q_row, v_row in zip(q, v, strict=True):
            kinetic = pin.computeKineticEnergy(model, data, q_row, v_row)
            potential = pin.computePotentialEnergy(model, data, q_row)
            energies.append(kinetic + potential)
        return np.array(energies)

    def verify(self) -> SwingVerification:
        """Re-integrate the initial state and torques with pinocchio's ABA and compare."""
        from scipy.integrate import solve_ivp

        model = self.model()
        data = model.createData()
        spec = self.spec

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            tau = np.concatenate([[0.0], self.torque_at(t)])
            return np.concatenate([x[3:], pin.aba(model, data, x[:3], x[3:], tau)])

        x = np.concatenate([self.q[0], self.v[0]])
        nodes_q = [x[:3]]
        nodes_v = [x[3:]]
        for k in range(spec.intervals):
            t0, t1 = k * spec.dt_s, (k + 1) * spec.dt_s
            # One integration per interval: the torque is constant inside it.
            result = solve_ivp(
                rhs,
                (t0, t1),
                x,
                method="DOP853",
                rtol=1e-11,
                atol=1e-12,
                args=(),
                first_step=None,
            )
            x = result.y[:, -1]
            nodes_q.append(x[:3])
            nodes_v.append(x[3:])
        q_re, v_re = np.array(nodes_q), np.array(nodes_v)
        ankle_ocp = self.frame_paths()["swing_ankle"]
        ankle_re = self.frame_paths(q_re)["swing_ankle"]
        deviation = float(np.linalg.norm(ankle_ocp - ankle_re, axis=1).max())

        # Heel strike: when the re-integrated heel reaches the floor, near the end.
        ankle_index = model.getFrameId("swing_ankle")

        def heel_height(t: float, state: np.ndarray) -> float:
            pin.framesForwardKinematics(model, data, state[:3])
            ankle = data.oMf[ankle_index].translation
            _, z = _foot_points(ankle[0], ankle[2], state[:3].sum(), 0.0, self.segments)[
                "swing_heel"
            ]
            return float(z)

        last = spec.intervals - 1
        start_state = np.concatenate([q_re[last], v_re[last]])
        window = solve_ivp(
            rhs,
            (last * spec.dt_s, spec.swing_time_s + 4 * spec.dt_s),
            start_state,
            method="DOP853",
            rtol=1e-11,
            atol=1e-12,
            events=heel_height,
            max_step=spec.dt_s / 50,  # the heel meets the floor at a shallow angle
        )
        strikes = window.t_events[0]
        strike = float(strikes[0]) if len(strikes) else math.inf
        passive = slice(spec.intervals // 2, spec.intervals + 1)
        energy_re = self.energy_j(q_re[passive], v_re[passive])
        energy_ocp = self.energy_j(self.q[passive], self.v[passive])
        return SwingVerification(
            max_ankle_deviation_m=deviation,
            heel_strike_error_s=strike - spec.swing_time_s,
            passive_energy_drift=float(np.ptp(energy_re) / energy_re[0]),
            ocp_passive_energy_drift=float(np.ptp(energy_ocp) / energy_ocp[0]),
        )


def solve_swing(problem: SwingProblem, *, accept_acceptable: bool = False) -> SwingSolution:
    """Solve a built problem.

    Args:
        problem: From :func:`build_swing_problem`.
        accept_acceptable: Also accept IPOPT's ``Solved_To_Acceptable_Level``.

    Raises:
        GaitInfeasible: When IPOPT ends otherwise; carries the status and the spec.
    """
    start = time.perf_counter()
    try:
        solution = problem.opti.solve()
        stats = problem.opti.stats()
    except RuntimeError as err:
        stats = problem.opti.stats()
        raise GaitInfeasible(str(stats.get("return_status", "unknown")), problem.spec) from err
    elapsed = time.perf_counter() - start
    status = str(stats.get("return_status", "unknown"))
    if status != _SUCCESS and not (accept_acceptable and status == _ACCEPTABLE):
        raise GaitInfeasible(status, problem.spec)
    states = np.array(solution.value(problem.states)).reshape(6, -1)
    torques = np.array(solution.value(problem.torques)).reshape(2, -1)
    spec = problem.spec
    full = np.zeros((spec.intervals, 2))
    full[: spec.intervals // 2] = torques.T
    return SwingSolution(
        spec=spec,
        segments=problem.segments,
        time_s=np.linspace(0.0, spec.swing_time_s, spec.intervals + 1),
        q=states[:3].T.copy(),
        v=states[3:].T.copy(),
        torque_nm=full,
        status=status,
        iterations=int(stats.get("iter_count", -1)),
        solve_time_s=elapsed,
        cost=float(spec.dt_s * np.sum(torques**2)),
    )


class SwingCache:
    """Solved swings kept by (segment parameters, spec), in memory and optionally on disk.

    Args:
        folder: If given, solutions are also stored there (one ``.npz`` per key, written
            atomically) and found again by later processes.
        max_entries: In-memory entries kept, least recently used dropped first.

    Attributes:
        hits: Lookups answered from the cache.
        misses: Lookups that had to solve.
    """

    def __init__(self, folder: str | Path | None = None, max_entries: int = 256) -> None:
        if max_entries < 1:
            raise ValueError(f"max_entries must be >= 1, got {max_entries!r}")
        self.folder = Path(folder) if folder is not None else None
        self.max_entries = max_entries
        self._entries: OrderedDict[str, SwingSolution] = OrderedDict()
        self.hits = 0
        self.misses = 0

    @staticmethod
    def key(segments: SegmentParameters, spec: SwingSpec) -> str:
        """A stable digest of the parameters (rounded to 1e-9)."""
        payload = json.dumps(
            {
                "formulation": FORMULATION_VERSION,
                "segments": segments.key(),
                "spec": dataclasses.astuple(spec),
            },
            sort_keys=True,
        )
        return hashlib.sha256(payload.encode()).hexdigest()[:32]

    def solve(
        self, human_or_segments: HumanModel | SegmentParameters, spec: SwingSpec
    ) -> SwingSolution:
        """The cached solution, or a new solve stored for next time."""
        segments = (
            human_or_segments
            if isinstance(human_or_segments, SegmentParameters)
            else SegmentParameters.from_human(human_or_segments)
        )
        key = self.key(segments, spec)
        if key in self._entries:
            self.hits += 1
            self._entries.move_to_end(key)
            return self._entries[key]
        stored = self._load(key, segments, spec)
        if stored is not None:
            self.hits += 1
            self._remember(key, stored)
            return stored
        self.misses += 1
        solution = solve_swing(build_swing_problem(segments, spec))
        self._remember(key, solution)
        self._store(key, solution)
        return solution

    def __len__(self) -> int:
        return len(self._entries)

    def _remember(self, key: str, solution: SwingSolution) -> None:
        self._entries[key] = solution
        self._entries.move_to_end(key)
        while len(self._entries) > self.max_entries:
            self._entries.popitem(last=False)

    def _path(self, key: str) -> Path | None:
        return None if self.folder is None else self.folder / f"swing-{key}.npz"

    def _store(self, key: str, solution: SwingSolution) -> None:
        path = self._path(key)
        if path is None:
            return
        import io

        buffer = io.BytesIO()
        np.savez(
            buffer,
            time_s=solution.time_s,
            q=solution.q,
            v=solution.v,
            torque_nm=solution.torque_nm,
            meta=np.array(
                json.dumps(
                    {
                        "status": solution.status,
                        "iterations": solution.iterations,
                        "solve_time_s": solution.solve_time_s,
                        "cost": solution.cost,
                    }
                )
            ),
        )
        write_atomic(path, buffer.getvalue())

    def _load(self, key: str, segments: SegmentParameters, spec: SwingSpec) -> SwingSolution | None:
        path = self._path(key)
        if path is None or not path.is_file():
            return None
        with np.load(path) as stored:
            if stored["q"].shape != (spec.intervals + 1, 3):
                return None  # not this spec's solution: solve again
            meta = json.loads(str(stored["meta"]))
            return SwingSolution(
                spec=spec,
                segments=segments,
                time_s=stored["time_s"].copy(),
                q=stored["q"].copy(),
                v=stored["v"].copy(),
                torque_nm=stored["torque_nm"].copy(),
                status=meta["status"],
                iterations=int(meta["iterations"]),
                solve_time_s=float(meta["solve_time_s"]),
                cost=float(meta["cost"]),
            )
