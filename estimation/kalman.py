"""The seed's Kalman filter for one leg (eqs. 5-8, 14-16), showing its equations.

State, input and measurement in the world frame W (seed eqs. 6, 7, 15):

    x = [p_x  p_y  v_x  v_y]ᵀ        u = [a_x  a_y]ᵀ        y = [p_x  p_y]ᵀ

Transition and measurement (eqs. 5, 8, 14, 16), with Δt the time since the last step:

    x(k+1) = F x(k) + G u(k) + w,    F = [[I, Δt I], [0, I]],    G = [[Δt²/2 I], [Δt I]]
    y(k)   = H x(k) + ε,             H = [I 0]

The process noise w is the discretised white acceleration noise of spectral density q
(Bar-Shalom, Li & Kirubarajan 2001, §6.2.2), Q = q [[Δt³/3 I, Δt²/2 I], [Δt²/2 I, Δt I]], and
ε ~ N(0, R) with R = σ² I. The acceleration input u is the seed's stage-dependent one
(eqs. 9-13, :func:`seed_acceleration_input`): the filter takes it as given. While a leg is
hidden the filter only predicts (the seed: "estimates its behavior only with a forecast
update"). The update uses the Joseph form, which keeps P symmetric positive definite even
with the rounding of a badly scaled gain:

    ν = y - H x⁻,   S = H P⁻ Hᵀ + R,   K = P⁻ Hᵀ S⁻¹
    x⁺ = x⁻ + K ν,  P⁺ = (I - K H) P⁻ (I - K H)ᵀ + K R Kᵀ

Like filterpy, the filter keeps its prior, posterior, innovation, S, K and the normalised
innovation squared NIS = νᵀ S⁻¹ ν of the last step for inspection. By default the steps run
compiled (:mod:`estimation.kalman_kernel`: the same equations entry by entry, in place on
these arrays, 20× faster than the numpy form written here, which is kept as its reference).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from enum import Enum

import numpy as np

from common.checks import check_in_range
from common.kernels import compiled as resolve_compiled
from estimation.errors import TimestampError

__all__ = [
    "FilterParameters",
    "LegFilter",
    "LegPhase",
    "seed_acceleration_input",
    "transition_matrices",
]

_H = np.hstack([np.eye(2), np.zeros((2, 2))])
_H_VELOCITY = np.hstack([np.zeros((2, 2)), np.eye(2)])
_EYE2 = np.eye(2)
_EYE4 = np.eye(4)


def _inverse2(matrix: np.ndarray) -> np.ndarray:
    """The inverse of a 2 × 2 matrix in closed form (numpy's solver costs ~10 µs a call).

    The innovation covariances it inverts are at least R = σ² I; a determinant that is not
    clearly positive goes to numpy, which raises for a singular matrix.
    """
    a, b, c, d = matrix[0, 0], matrix[0, 1], matrix[1, 0], matrix[1, 1]
    determinant = a * d - b * c
    if not determinant > 1e-12 * max(abs(a * d), abs(b * c), 1e-300):
        return np.linalg.inv(matrix)
    return np.array([[d, -b], [-c, a]]) / determinant


def _mahalanobis2(innovation: np.ndarray, covariance: np.ndarray) -> float:
    """νᵀ S⁻¹ ν for a 2-vector and a symmetric positive definite 2 × 2 S."""
    return float(innovation @ _inverse2(covariance) @ innovation)


@functools.lru_cache(maxsize=64)
def _unit_process_covariance(dt_s: float) -> np.ndarray:
    block = np.array([[dt_s**3 / 3, dt_s**2 / 2], [dt_s**2 / 2, dt_s]])
    covariance = np.kron(block, np.eye(2))
    covariance.setflags(write=False)
    return covariance


@dataclass(frozen=True)
class FilterParameters:
    """Noise levels of one leg's filter.

    Attributes:
        measurement_sigma_m: σ of the measured leg centre [m], in (0, 1]; the laser's 5 mm and
            the centre estimate from a partial arc together give about 2 cm.
        acceleration_density_m2ps3: Spectral density q of the white acceleration noise
            [m²/s³], in (0, 1000]; a foot's acceleration is tens of m/s² over 0.1 s.
        initial_velocity_sigma_mps: σ of the velocity at track start [m/s], in (0, 10].
        supporting_density_m2ps3: q for a leg on the floor [m²/s³], in (0, 1000]: a supporting
            foot barely moves, so its filter may trust its model more.
    """

    measurement_sigma_m: float = 0.02
    acceleration_density_m2ps3: float = 20.0
    initial_velocity_sigma_mps: float = 1.0
    supporting_density_m2ps3: float = 1.0

    def __post_init__(self) -> None:
        check_in_range(
            "supporting_density_m2ps3", self.supporting_density_m2ps3, 0.0, 1000.0, open_low=True
        )
        check_in_range(
            "measurement_sigma_m", self.measurement_sigma_m, 0.0, 1.0, "m", open_low=True
        )
        check_in_range(
            "acceleration_density_m2ps3",
            self.acceleration_density_m2ps3,
            0.0,
            1000.0,
            open_low=True,
        )
        check_in_range(
            "initial_velocity_sigma_mps",
            self.initial_velocity_sigma_mps,
            0.0,
            10.0,
            "m/s",
            open_low=True,
        )

    @property
    def measurement_covariance(self) -> np.ndarray:
        """R = σ² I [m²]."""
        return self.measurement_sigma_m**2 * _EYE2

    def process_covariance(self, dt_s: float, density_m2ps3: float | None = None) -> np.ndarray:
        """Q for a step of Δt [s] (module docstring), with q by default the idling one."""
        q = self.acceleration_density_m2ps3 if density_m2ps3 is None else density_m2ps3
        return q * _unit_process_covariance(float(dt_s))


@functools.lru_cache(maxsize=64)
def _matrices(dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    eye = np.eye(2)
    transition = np.block([[eye, dt_s * eye], [np.zeros((2, 2)), eye]])
    control = np.vstack([0.5 * dt_s**2 * eye, dt_s * eye])
    transition.setflags(write=False)
    control.setflags(write=False)
    return transition, control


def transition_matrices(dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """F and G of seed eq. 8 for a step of Δt [s] (read-only; a laser's Δt repeats, so cached)."""
    return _matrices(float(dt_s))


class LegPhase(Enum):
    """What a leg is doing, for the acceleration input of seed eqs. 9-12."""

    SUPPORTING = "supporting"
    ACCELERATING = "accelerating"  # the idling leg's first half: Stages 1 and 3
    DECELERATING = "decelerating"  # its second half: Stages 2 and 4


def seed_acceleration_input(
    direction: np.ndarray, phase: LegPhase, a_ave_mps2: float
) -> np.ndarray:
    """The acceleration input u of one leg: seed eqs. 9-12 as DESIGN.md settles them.

    The printed equations are garbled (``a_lx``, ``a_ry``); their meaning: the idling leg
    accelerates at ±A_ave along the unit direction of velocity v̂ (+ in Stages 1 and 3, - in 2
    and 4) and the supporting leg's acceleration is 0. The tracker passes the pedestrian's
    direction of travel as v̂: a straight swing moves the foot along it, and the leg's own
    estimated velocity would feed its noise back (a supporting leg whose noisy velocity was
    taken for a swing's would be pushed away by +A_ave).

    Args:
        direction: v̂ (x, y); normalised here, u = 0 if it is zero.
        phase: Supporting, or the idling leg's accelerating or decelerating half.
        a_ave_mps2: A_ave of eq. 13 (either form, :func:`biped.gait.seed_acceleration_magnitude`).
    """
    if phase is LegPhase.SUPPORTING:
        return np.zeros(2)
    norm = float(np.hypot(direction[0], direction[1]))
    if norm < 1e-9:
        return np.zeros(2)
    sign = 1.0 if phase is LegPhase.ACCELERATING else -1.0
    return sign * a_ave_mps2 * np.asarray(direction, dtype=float) / norm


class LegFilter:
    """One leg's Kalman filter.

    Args:
        position: First measured centre (x, y) [m].
        time_s: Its time [s].
        parameters: Noise levels.
        position_sigma_m: σ of the first position (default: the measurement's σ); larger for
            a leg that was not measured but guessed.
        compiled: Predict, update and gate with :mod:`estimation.kalman_kernel` (in place, in
            floats); ``False`` with the numpy form written above, its reference; ``None``:
            :func:`common.kernels.use_compiled`.

    Attributes:
        x: State estimate [p_x p_y v_x v_y] [m, m/s].
        P: Its covariance.
        time_s: Time of the estimate [s].
        x_prior, P_prior: After the last predict.
        x_post, P_post: After the last update.
        innovation: ν of the last update [m] (NaN before any).
        S: Innovation covariance of the last update [m²].
        K: Gain of the last update.
        nis: νᵀ S⁻¹ ν of the last update (NaN before any).
        hidden_steps: Consecutive predictions without an update.
        updated_s: Time of the last update (or of the first measurement) [s].
    """

    def __init__(
        self,
        position: np.ndarray,
        time_s: float,
        parameters: FilterParameters | None = None,
        *,
        position_sigma_m: float | None = None,
        compiled: bool | None = None,
    ) -> None:
        self.parameters = parameters if parameters is not None else FilterParameters()
        self.compiled = resolve_compiled(compiled)
        if self.compiled:
            from estimation import kalman_kernel

            self._kernel = kalman_kernel
        p = self.parameters
        sigma = p.measurement_sigma_m if position_sigma_m is None else float(position_sigma_m)
        if not (0.0 < sigma <= 10.0):
            raise ValueError(f"position_sigma_m must be in (0, 10] m, got {position_sigma_m!r} m")
        self.x = np.array([position[0], position[1], 0.0, 0.0], dtype=float)
        self.P = np.diag([sigma**2] * 2 + [p.initial_velocity_sigma_mps**2] * 2).astype(float)
        self.time_s = float(time_s)
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self.innovation = np.full(2, np.nan)
        self.S = np.full((2, 2), np.nan)
        self.K = np.full((4, 2), np.nan)
        self.nis = float("nan")
        self.hidden_steps = 0
        self.updated_s = float(time_s)

    @property
    def position(self) -> np.ndarray:
        """Estimated position [m]."""
        return self.x[:2].copy()

    @property
    def velocity(self) -> np.ndarray:
        """Estimated velocity [m/s]."""
        return self.x[2:].copy()

    @property
    def position_sigma_m(self) -> float:
        """Square root of the largest eigenvalue of the position covariance [m]."""
        return float(np.sqrt(np.linalg.eigvalsh(self.P[:2, :2]).max()))

    def predict(
        self, time_s: float, u: np.ndarray | None = None, density_m2ps3: float | None = None
    ) -> None:
        """Predict to ``time_s`` with acceleration input ``u`` [m/s²] (eq. 5).

        ``density_m2ps3`` chooses q for this step (default: the idling one).

        Raises:
            TimestampError: If ``time_s`` is before the estimate's time (a ``ValueError``).
        """
        dt = float(time_s) - self.time_s
        if dt < 0.0:
            raise TimestampError(
                f"time_s must not go backwards: {time_s!r} s is before the estimate "
                f"at {self.time_s!r} s"
            )
        if self.compiled:
            q = (
                self.parameters.acceleration_density_m2ps3
                if density_m2ps3 is None
                else density_m2ps3
            )
            ux, uy = (0.0, 0.0) if u is None else (float(u[0]), float(u[1]))
            self._kernel.predict(self.x, self.P, self.x_prior, self.P_prior, dt, ux, uy, float(q))
            self.time_s = float(time_s)
            self.hidden_steps += 1
            return
        F, G = transition_matrices(dt)
        u = np.zeros(2) if u is None else np.asarray(u, dtype=float)
        self.x = F @ self.x + G @ u  # eq. 5, without the noise
        self.P = F @ self.P @ F.T + self.parameters.process_covariance(dt, density_m2ps3)
        self.P = 0.5 * (self.P + self.P.T)
        self.time_s = float(time_s)
        self.x_prior, self.P_prior = self.x.copy(), self.P.copy()
        self.hidden_steps += 1

    def innovation_for(self, measurement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """ν and S for a candidate measurement at the current (predicted) estimate."""
        innovation = np.asarray(measurement, dtype=float) - _H @ self.x  # eq. 14
        covariance = _H @ self.P @ _H.T + self.parameters.measurement_covariance
        return innovation, covariance

    def mahalanobis2(self, measurement: np.ndarray) -> float:
        """νᵀ S⁻¹ ν for a candidate measurement (χ² with 2 dof under the model) [-]."""
        if self.compiled:
            r = self.parameters.measurement_sigma_m**2
            value = self._kernel.mahalanobis2(
                self.x, self.P, float(measurement[0]), float(measurement[1]), r
            )
            if value == value:  # not NaN: S was clearly invertible
                return float(value)
        innovation, covariance = self.innovation_for(measurement)
        return _mahalanobis2(innovation, covariance)

    def stopped_mahalanobis2(self, measurement: np.ndarray) -> float:
        """νᵀ S⁻¹ ν against the hypothesis that the leg stopped where it was last measured.

        S takes the current (predicted) position covariance: the foot may have moved on for a
        scan or two before it stopped, and the longer it has been unseen, the less is known.
        """
        innovation = np.asarray(measurement, dtype=float) - self.x_post[:2]
        covariance = self.P[:2, :2] + self.parameters.measurement_covariance
        return _mahalanobis2(innovation, covariance)

    def stop(self, velocity_sigma_mps: float) -> None:
        """Take the stopped hypothesis: back where last measured, at rest, before an update."""
        self.x = np.array([*self.x_post[:2], 0.0, 0.0])
        P = np.zeros((4, 4))
        P[:2, :2] = self.P[:2, :2]
        P[2:, 2:] = velocity_sigma_mps**2 * _EYE2
        self.P = P

    def _start_spread(self, direction: np.ndarray, speed_sigma_mps: float) -> np.ndarray:
        """The spread of a leg that left its last measurement at an unknown speed along a line.

        s ~ N(0, σ²) along ``direction``: J σ² Jᵀ with J = [d Δt; d], Δt since that measurement.
        """
        d = np.asarray(direction, dtype=float)
        jacobian = np.concatenate([d * (self.time_s - self.updated_s), d])
        return speed_sigma_mps**2 * np.outer(jacobian, jacobian)

    def started_mahalanobis2(
        self, measurement: np.ndarray, direction: np.ndarray, speed_sigma_mps: float
    ) -> float:
        """νᵀ S⁻¹ ν against the hypothesis that the leg began a swing along ``direction``.

        A standing foot lifts off between two scans, before the stage machine knows its swing
        began (the filter still holds it at rest): the leg left where it was last measured at
        an unknown speed along ``direction`` (σ ``speed_sigma_mps``), so S spreads along it by
        σ × the time since. Only a candidate ahead of that place fits (``inf`` otherwise).
        """
        innovation = np.asarray(measurement, dtype=float) - self.x_post[:2]
        if float(innovation @ np.asarray(direction, dtype=float)) <= 0.0:
            return float("inf")
        spread = self._start_spread(direction, speed_sigma_mps)[:2, :2]
        covariance = self.P[:2, :2] + spread + self.parameters.measurement_covariance
        return _mahalanobis2(innovation, covariance)

    def start(
        self, direction: np.ndarray, speed_sigma_mps: float, velocity_sigma_mps: float
    ) -> None:
        """Take the started hypothesis before an update (:meth:`started_mahalanobis2`).

        The leg restarts where last measured, moving along ``direction`` at an unknown speed;
        the update then infers the speed from the measurement.
        """
        spread = self._start_spread(direction, speed_sigma_mps)
        self.x = np.array([*self.x_post[:2], 0.0, 0.0])
        P = np.zeros((4, 4))
        P[:2, :2] = self.P[:2, :2]
        P[2:, 2:] = velocity_sigma_mps**2 * _EYE2
        self.P = P + spread

    def update_zero_velocity(self, sigma_mps: float) -> None:
        """A pseudo-measurement v = 0 with σ [m/s]: the seed's supporting foot is at rest.

        The same Joseph-form update with H = [0 I] and R = σ² I (pedestrian dead reckoning calls
        it a zero-velocity update). It leaves the last position innovation and NIS as they are.
        """
        H = _H_VELOCITY
        R = sigma_mps**2 * _EYE2
        S = H @ self.P @ H.T + R
        K = self.P @ H.T @ _inverse2(S)
        self.x = self.x + K @ (np.zeros(2) - H @ self.x)
        joseph = _EYE4 - K @ H
        self.P = joseph @ self.P @ joseph.T + K @ R @ K.T
        self.P = 0.5 * (self.P + self.P.T)

    def update(self, measurement: np.ndarray) -> None:
        """Correct with a measured centre (eqs. 14-16), Joseph form."""
        if self.compiled:
            z = (float(measurement[0]), float(measurement[1]))
            r = self.parameters.measurement_sigma_m**2
            outputs = (self.x_post, self.P_post, self.innovation, self.S, self.K)
            nis = self._kernel.update(self.x, self.P, *outputs, *z, r)
            if nis == nis:  # not NaN: S was clearly invertible
                self.nis = float(nis)
                self.hidden_steps = 0
                self.updated_s = self.time_s
                return
        R = self.parameters.measurement_covariance
        innovation, S = self.innovation_for(measurement)
        K = self.P @ _H.T @ _inverse2(S)  # P Hᵀ S⁻¹
        self.x = self.x + K @ innovation
        joseph = _EYE4 - K @ _H
        self.P = joseph @ self.P @ joseph.T + K @ R @ K.T
        self.P = 0.5 * (self.P + self.P.T)
        self.innovation, self.S, self.K = innovation, S, K
        self.nis = _mahalanobis2(innovation, S)
        self.x_post, self.P_post = self.x.copy(), self.P.copy()
        self.hidden_steps = 0
        self.updated_s = self.time_s
