"""A solved swing, its checks against pinocchio, and the solve itself (IPOPT)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from biped.errors import GaitInfeasible
from biped.swing.model import SegmentParameters, planar_swing_model
from biped.swing.problem import (
    JOINT_FRAMES,
    SwingProblem,
    SwingSpec,
    effective_gravity,
    foot_points,
    plantarflexion_rad,
    stance_ankle_motion,
)
from common.interrupts import noting_interrupts

__all__ = ["SwingSolution", "SwingVerification", "solve_swing"]


_SUCCESS = "Solve_Succeeded"


_ACCEPTABLE = "Solved_To_Acceptable_Level"


_GRAVITY = np.array(pin.Model().gravity.linear)
"""Gravity in the planar model's world [m/s²] (pinocchio's default)."""


@dataclass(frozen=True)
class SwingVerification:
    """The solution re-integrated by pinocchio's ABA with scipy's DOP853 (rtol 1e-11).

    Attributes:
        max_ankle_deviation_m: Largest distance between the OCP's swing-ankle path and the
            re-integrated one at the shooting nodes [m].
        heel_strike_error_s: Re-integrated time the heel reaches the floor minus the OCP's
            swing time [s].
        passive_energy_drift: Over the passive half, how far the kinetic energy (in the
            stance ankle's frame) departs from the work of gravity, over the energy at its
            start (kinetic + potential, the floor as zero) [-]: T(t) - ∫ M g·ċ dt is
            constant for a torque-free chain, with g the effective gravity of the rising
            stance ankle (g - a); with a flat stance foot it is |ΔE| / E.
        ocp_passive_energy_drift: The same on the OCP's own (Hermite–Simpson) states, the
            work integrated as the collocation integrates the dynamics [-].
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

        x from the stance ankle's place with the foot flat (it rolls up and forward over the
        toe in terminal stance: :func:`~biped.swing.problem.stance_ankle_motion`); z is height
        above the floor.
        """
        model = self.model()
        data = model.createData()
        q = self.q if q is None else q
        paths: dict[str, list[np.ndarray]] = {name: [] for name in JOINT_FRAMES}
        for row in q:
            pin.framesForwardKinematics(model, data, row)
            for name in JOINT_FRAMES:
                position = data.oMf[model.getFrameId(name)].translation
                paths[name].append(np.array([position[0], position[2]]))
        offset, _, _ = stance_ankle_motion(
            np.linspace(0.0, self.spec.swing_time_s, len(q)), self.spec, self.segments
        )
        result = {name: np.array(rows) + offset for name, rows in paths.items()}
        fraction = np.linspace(0.0, 1.0, len(q))
        points = foot_points(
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

    def _work_rate(self, model: pin.Model, data: pin.Data, t: float, x: np.ndarray) -> float:
        """M g·ċ: the power of the effective gravity at a time and state [W]."""
        g = effective_gravity(t, self.spec, self.segments, _GRAVITY)
        pin.centerOfMass(model, data, x[:3], x[3:])
        return float(data.mass[0] * g @ data.vcom[0])

    def _balance(self, model: pin.Model, data: pin.Data, x: np.ndarray, work: float) -> float:
        """Kinetic energy less the work of gravity since the start of the window [J]."""
        return float(pin.computeKineticEnergy(model, data, x[:3], x[3:])) - work

    def verify(self) -> SwingVerification:
        """Re-integrate the initial state and torques with pinocchio's ABA and compare."""
        from scipy.integrate import solve_ivp

        model = self.model()
        data = model.createData()
        spec = self.spec

        def accelerations(t: float, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
            # The stance ankle's rise is the effective gravity g - a of a fixed root.
            model.gravity.linear = effective_gravity(t, spec, self.segments, _GRAVITY)
            return np.asarray(pin.aba(model, data, x[:3], x[3:], tau))

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            tau = np.concatenate([[0.0], self.torque_at(t)])
            rates = np.concatenate([x[3:6], accelerations(t, x[:6], tau)])
            return np.concatenate([rates, [self._work_rate(model, data, t, x[:6])]])

        half = spec.intervals // 2
        x = np.concatenate([self.q[0], self.v[0], [0.0]])
        nodes = [x]
        for k in range(spec.intervals):
            t0, t1 = k * spec.dt_s, (k + 1) * spec.dt_s
            # One integration per interval: the torque is constant inside it.
            result = solve_ivp(rhs, (t0, t1), x, method="DOP853", rtol=1e-11, atol=1e-12)
            x = result.y[:, -1]
            if k + 1 == half:
                x = np.concatenate([x[:6], [0.0]])  # the work counted over the passive half
            nodes.append(x)
        states = np.array(nodes)
        q_re = states[:, :3]
        ankle_ocp = self.frame_paths()["swing_ankle"]
        ankle_re = self.frame_paths(q_re)["swing_ankle"]
        deviation = float(np.linalg.norm(ankle_ocp - ankle_re, axis=1).max())

        # Heel strike: when the re-integrated heel reaches the floor, near the end.
        ankle_index = model.getFrameId("swing_ankle")

        def heel_height(t: float, state: np.ndarray) -> float:
            pin.framesForwardKinematics(model, data, state[:3])
            ankle = data.oMf[ankle_index].translation
            _, z = foot_points(ankle[0], ankle[2], state[:3].sum(), 0.0, self.segments)[
                "swing_heel"
            ]
            rise, _, _ = stance_ankle_motion(t, spec, self.segments)
            return float(z + rise[1])

        last = spec.intervals - 1
        window = solve_ivp(
            rhs,
            (last * spec.dt_s, spec.swing_time_s + 4 * spec.dt_s),
            states[last],
            method="DOP853",
            rtol=1e-11,
            atol=1e-12,
            events=heel_height,
            max_step=spec.dt_s / 50,  # the heel meets the floor at a shallow angle
        )
        strikes = window.t_events[0]
        strike = float(strikes[0]) if len(strikes) else math.inf

        model.gravity.linear = _GRAVITY
        scale = float(self.energy_j(self.q[half : half + 1], self.v[half : half + 1])[0])
        balance_re = [
            self._balance(model, data, states[k, :6], states[k, 6])
            for k in range(half, spec.intervals + 1)
        ]
        return SwingVerification(
            max_ankle_deviation_m=deviation,
            heel_strike_error_s=strike - spec.swing_time_s,
            passive_energy_drift=float(np.ptp(balance_re) / scale),
            ocp_passive_energy_drift=float(np.ptp(self._ocp_balance(model, data)) / scale),
        )

    def _ocp_balance(self, model: pin.Model, data: pin.Data) -> np.ndarray:
        """:meth:`_balance` over the passive half on the OCP's nodes [J].

        The work is integrated as the collocation integrates the dynamics (Simpson's rule
        over each interval, the midpoint state the Hermite interpolant's), so the check
        measures the OCP's states, not a coarser quadrature.
        """
        spec, h = self.spec, self.spec.dt_s
        half = spec.intervals // 2

        def derivative(t: float, x: np.ndarray) -> np.ndarray:
            model.gravity.linear = effective_gravity(t, spec, self.segments, _GRAVITY)
            acceleration = pin.aba(model, data, x[:3], x[3:], np.zeros(3))
            return np.concatenate([x[3:], acceleration])

        work, balances = 0.0, []
        states = np.hstack([self.q, self.v])
        for k in range(half, spec.intervals + 1):
            if k > half:
                t0 = (k - 1) * h
                left, right = states[k - 1], states[k]
                f_left, f_right = derivative(t0, left), derivative(t0 + h, right)
                middle = (left + right) / 2 + h / 8 * (f_left - f_right)
                rates = [
                    self._work_rate(model, data, t, state)
                    for t, state in ((t0, left), (t0 + h / 2, middle), (t0 + h, right))
                ]
                work += h / 6 * (rates[0] + 4 * rates[1] + rates[2])
            model.gravity.linear = _GRAVITY
            balances.append(self._balance(model, data, states[k], work))
        return np.array(balances)


def solve_swing(problem: SwingProblem, *, accept_acceptable: bool = False) -> SwingSolution:
    """Solve a built problem.

    Args:
        problem: From :func:`build_swing_problem`.
        accept_acceptable: Also accept IPOPT's ``Solved_To_Acceptable_Level``.

    Raises:
        GaitInfeasible: When IPOPT ends otherwise; carries the status and the spec.
    """
    start = time.perf_counter()
    with noting_interrupts() as interrupted:
        try:
            solution = problem.opti.solve()
            stats = problem.opti.stats()
        except RuntimeError as err:
            if interrupted:  # Ctrl-C inside IPOPT: the user's, not the walk's failure
                raise KeyboardInterrupt from None
            stats = problem.opti.stats()
            raise GaitInfeasible(str(stats.get("return_status", "unknown")), problem.spec) from err
    if interrupted:  # a Ctrl-C CasADi caught where IPOPT did not stop for it
        raise KeyboardInterrupt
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
