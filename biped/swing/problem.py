"""The swing as an optimal control problem: its specification and its transcription."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import casadi as cs
import numpy as np
import pinocchio as pin

from biped.dynamics import CasadiDynamics
from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.swing.model import SegmentParameters, planar_swing_model
from common.checks import check_in_range, check_integer

__all__ = [
    "HEEL_STRIKE_DESCENT_MPS",
    "JOINT_FRAMES",
    "SwingProblem",
    "SwingSpec",
    "build_swing_problem",
    "foot_points",
    "plantarflexion_rad",
]


HEEL_STRIKE_DESCENT_MPS = 0.05
"""The heel's least downward speed at heel strike [m/s] (Winter 2009: about 0.05-0.2)."""


JOINT_FRAMES = ("hip", "swing_knee", "swing_ankle")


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


def foot_points(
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
    points = foot_points(ankle[0], ankle[2], x[0] + x[1] + x[2], plantarflexion, segments)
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
        return foot_points(ankle[0], ankle[1], a_shank, plantarflexion, segments)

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
