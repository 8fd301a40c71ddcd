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
    "effective_gravity",
    "foot_points",
    "plantarflexion_rad",
    "stance_ankle_motion",
    "stance_heel_rise",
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
        heel_rise_rad: The stance foot's pitch about its toe at heel strike [rad], in
            [0, 0.6]: its heel rises in terminal stance, so the stance ankle goes up and
            forward and the body rolls over the forefoot (Perry & Burnfield 2010: heel rise
            from ~31 % of the cycle, the forefoot rocker); 0 keeps the stance foot flat.
        heel_rise_from: The fraction of the swing where the stance heel starts to rise, in
            [0.1, 0.9] (terminal stance begins at 31 % of the cycle, about half-way through
            single support).
        toe_off_knee_rad: The knee's flexion at toe-off the swing should start from [rad], in
            [0, 1.2]: where the stance leaves it (Perry & Burnfield 2010: ≈ 40° at toe-off,
            after the pre-swing flexion of double support); ``None`` leaves it to the
            optimiser. A soft target, weighted by ``toe_off_knee_weight``: held exactly, it
            fixes the stance lean at toe-off (the toe is on the floor), which with the heel
            strike's fixes the hip's travel, so only steps of one length could be swung.
        toe_off_knee_weight: The target's weight in the cost [N² m² s / rad²], in
            [0, 1e8]: at 1e5 (the default) a 5° miss costs 760, about half the torque cost
            of a full step's swing.
        hip_travel_slack: How much less than ``hip_travel_m`` the hip may advance, as a
            fraction of it, in [0, 0.3]: the rest is made up in double support (the hip is
            slowest in single support, fastest in double support); 0 makes it exact.
        knee_max_rad: The most the swing knee flexes [rad], in [0.5, 2.4].
        intervals: Collocation intervals, even, in [8, 200]; the first half carry torque.
    """

    step_from_m: float
    step_to_m: float
    swing_time_s: float
    hip_travel_m: float
    clearance_m: float = 0.01
    toe_off_plantarflexion_rad: float = 0.35
    heel_rise_rad: float = 0.0
    heel_rise_from: float = 0.5
    toe_off_knee_rad: float | None = None
    toe_off_knee_weight: float = 1e5
    hip_travel_slack: float = 0.0
    knee_max_rad: float = 2.4
    intervals: int = 30

    def __post_init__(self) -> None:
        check_in_range("step_from_m", self.step_from_m, 0.0, 2.5, "m")
        check_in_range("step_to_m", self.step_to_m, 0.0, 2.5, "m")
        check_in_range("swing_time_s", self.swing_time_s, 0.2, 1.5, "s")
        check_in_range("hip_travel_m", self.hip_travel_m, 0.0, 1.5, "m")
        check_in_range("clearance_m", self.clearance_m, 0.0, 0.1, "m")
        check_in_range("toe_off_plantarflexion_rad", self.toe_off_plantarflexion_rad, 0.0, 0.7)
        check_in_range("heel_rise_rad", self.heel_rise_rad, 0.0, 0.6, "rad")
        check_in_range("heel_rise_from", self.heel_rise_from, 0.1, 0.9)
        if self.toe_off_knee_rad is not None:
            check_in_range("toe_off_knee_rad", self.toe_off_knee_rad, 0.0, 1.2, "rad")
        check_in_range("toe_off_knee_weight", self.toe_off_knee_weight, 0.0, 1e8)
        check_in_range("knee_max_rad", self.knee_max_rad, 0.5, 2.4, "rad")
        check_in_range("hip_travel_slack", self.hip_travel_slack, 0.0, 0.3)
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
    g = cs.SX.sym("g", 3)
    tau = cs.vertcat(0, u)
    acceleration = dynamics.forward_dynamics(x[0:3], x[3:6], tau, g)
    return cs.Function("xdot", [x, u, g], [cs.vertcat(x[3:6], acceleration)])


def stance_heel_rise(
    time_s: np.ndarray | float, spec: SwingSpec
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The stance foot's pitch about its toe at times from toe-off: φ, φ̇, φ̈ [rad, /s, /s²].

    φ₁ (2u³ - u⁴), u the time since the heel starts to rise over the time left to heel
    strike (u = 0 before): the heel leaves the floor with zero rate and acceleration (the
    dynamics see no jump, which the collocation could not resolve inside an interval), its
    acceleration peaks half-way, and it reaches heel strike still rising, at 2 φ₁ over the
    time it took, with no acceleration, into double support, where the walk carries on
    rolling the foot to its toe-off pitch. Past heel strike the polynomial goes on, so an
    integration that overshoots it stays smooth.
    """
    t = np.asarray(time_s, dtype=float)
    start = spec.heel_rise_from * spec.swing_time_s
    span = spec.swing_time_s - start
    u = np.maximum((t - start) / span, 0.0)
    peak = spec.heel_rise_rad
    pitch = peak * (2.0 * u**3 - u**4)
    rate = peak * (6.0 * u**2 - 4.0 * u**3) / span
    acceleration = peak * (12.0 * u - 12.0 * u**2) / span**2
    return pitch, rate, acceleration


def stance_ankle_motion(
    time_s: np.ndarray | float, spec: SwingSpec, segments: SegmentParameters
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the stance ankle is, as the stance foot rolls over its toe [m, m/s, m/s²].

    Position, velocity and acceleration of the ankle relative to its flat-foot place, each
    shaped (..., 2) as (x, z): the foot pitched by φ (:func:`stance_heel_rise`) about the toe,
    which stays on the floor ``toe_m`` ahead of the flat ankle.
    """
    phi, rate, acceleration = stance_heel_rise(time_s, spec)
    toe, height = segments.toe_m, segments.ankle_height_m
    c, s = np.cos(phi), np.sin(phi)
    position = np.stack([toe - toe * c + height * s, toe * s + height * c - height], axis=-1)
    first = np.stack([toe * s + height * c, toe * c - height * s], axis=-1)
    second = np.stack([toe * c - height * s, -toe * s - height * c], axis=-1)
    velocity = first * rate[..., None]
    accel = first * acceleration[..., None] + second * (rate**2)[..., None]
    return position, velocity, accel


def effective_gravity(
    time_s: np.ndarray | float, spec: SwingSpec, segments: SegmentParameters, g: np.ndarray
) -> np.ndarray:
    """The effective gravity g - a of the rising stance ankle at times in the swing [m/s²].

    Shaped (..., 3): the planar model is rooted at the stance ankle, and a root that
    translates without turning is a fixed one under this gravity.
    """
    _, _, acceleration = stance_ankle_motion(time_s, spec, segments)
    result = np.broadcast_to(np.asarray(g, dtype=float), (*acceleration.shape[:-1], 3)).copy()
    result[..., 0] -= acceleration[..., 0]
    result[..., 2] -= acceleration[..., 1]
    return result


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

    offset, _, _ = stance_ankle_motion(spec.swing_time_s, spec, segments)

    def end_residual(unknown: np.ndarray) -> np.ndarray:
        x, z = foot(np.array([unknown[0], unknown[1], 0.0]), 0.0)["swing_heel"]
        return np.array([x + offset[0] - (spec.step_to_m - segments.heel_m), z + offset[1]])

    with warnings.catch_warnings():  # a poor guess is IPOPT's to refine or to refuse
        warnings.simplefilter("ignore", RuntimeWarning)
        lean_end, hip_end = fsolve(end_residual, np.array([0.3, -0.6]))
    lean_start = math.asin(
        float(np.clip(math.sin(lean_end) - (spec.hip_travel_m - offset[0]) / leg, -0.99, 0.99))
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
    # The stance ankle rolls up and forward over the toe in terminal stance: the dynamics see
    # it as the gravity g - a at each node and midpoint, the world as an offset of the model's
    # points (the model is rooted at the flat-foot ankle).
    h = spec.dt_s
    node_times = np.linspace(0.0, spec.swing_time_s, n + 1)
    gravity_nodes = effective_gravity(node_times, spec, segments, dynamics.gravity).T
    gravity_mid = effective_gravity(node_times[:-1] + h / 2, spec, segments, dynamics.gravity).T
    midpoints = opti.variable(6, n)
    controls = cs.horzcat(torques, cs.DM.zeros(2, n - active))
    rates = xdot.map(n)
    left, right = states[:, :n], states[:, 1:]
    f_left = rates(left, controls, cs.DM(gravity_nodes[:, :n]))
    f_right = rates(right, controls, cs.DM(gravity_nodes[:, 1:]))
    f_mid = rates(midpoints, controls, cs.DM(gravity_mid))
    opti.subject_to(midpoints == (left + right) / 2 + h / 8 * (f_left - f_right))
    opti.subject_to(right == left + h / 6 * (f_left + 4 * f_mid + f_right))
    offset_np, velocity_np, _ = stance_ankle_motion(node_times, spec, segments)
    offset, offset_velocity = cs.DM(offset_np), cs.DM(velocity_np)

    start, end = states[:, 0], states[:, n]
    p0 = spec.toe_off_plantarflexion_rad
    _, toe_start, toe_start_velocity, _ = foot(start, p0)
    heel_end, _, _, heel_velocity = foot(end, 0.0)
    opti.subject_to(
        toe_start + offset[0, :].T == cs.vertcat(segments.toe_m - spec.step_from_m, 0.0)
    )
    opti.subject_to(toe_start_velocity + offset_velocity[0, :].T == 0)
    opti.subject_to(heel_end + offset[n, :].T == cs.vertcat(spec.step_to_m - segments.heel_m, 0.0))
    opti.subject_to(end[2] == 0)  # knee extended at heel strike
    # It lands, it does not graze.
    opti.subject_to(heel_velocity[1] + offset_velocity[n, 1] <= -HEEL_STRIKE_DESCENT_MPS)
    travel = offset[n, 0] - offset[0, 0] + leg * (cs.sin(end[0]) - cs.sin(start[0]))
    if spec.hip_travel_slack > 0.0:
        shortest = (1.0 - spec.hip_travel_slack) * spec.hip_travel_m
        opti.subject_to(opti.bounded(shortest, travel, spec.hip_travel_m))
    else:
        opti.subject_to(travel == spec.hip_travel_m)
    opti.subject_to(opti.bounded(-0.8, states[0, :], 0.8))
    opti.subject_to(opti.bounded(0.0, states[2, :], spec.knee_max_rad))  # no hyperextension
    opti.subject_to(opti.bounded(-300.0, torques, 300.0))
    for k in range(1, n):
        fraction = k / n
        floor = _clearance_floor(fraction, spec.clearance_m)
        heel, toe, _, _ = foot(states[:, k], float(plantarflexion_rad(fraction, p0)))
        opti.subject_to(heel[1] + offset[k, 1] >= floor)
        opti.subject_to(toe[1] + offset[k, 1] >= floor)

    cost = spec.dt_s * cs.sumsqr(torques)
    if spec.toe_off_knee_rad is not None:  # the swing starts where the stance ended
        cost = cost + spec.toe_off_knee_weight * (start[2] - spec.toe_off_knee_rad) ** 2
    opti.minimize(cost)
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
