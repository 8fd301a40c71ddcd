"""The leg filter against filterpy's KalmanFilter, and its consistency by NEES and NIS."""

from __future__ import annotations

import numpy as np
import pytest
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter

from estimation.kalman import (
    FilterParameters,
    LegFilter,
    LegPhase,
    seed_acceleration_input,
    transition_matrices,
)

REFERENCE_AGREEMENT = 1e-12
DT = 1.0 / 75.0
# χ² bounds (DESIGN.md): 4-dim NEES over 50 runs, mean in [3.25, 4.82]; 2-dim NIS in [1.48, 2.59].
NEES_BOUNDS = (3.25, 4.82)
NIS_BOUNDS = (1.48, 2.59)
RUNS = 50
STEPS = 300


def _reference(parameters: FilterParameters, start: np.ndarray) -> KalmanFilter:
    reference = KalmanFilter(dim_x=4, dim_z=2, dim_u=2)
    reference.x = np.array([start[0], start[1], 0.0, 0.0])
    reference.P = np.diag(
        [parameters.measurement_sigma_m**2] * 2 + [parameters.initial_velocity_sigma_mps**2] * 2
    )
    # The seed's matrices written out here, not taken from pedlab (eq. 8, 16).
    reference.F = np.array([[1, 0, DT, 0], [0, 1, 0, DT], [0, 0, 1, 0], [0, 0, 0, 1]], float)
    reference.B = np.array([[DT**2 / 2, 0], [0, DT**2 / 2], [DT, 0], [0, DT]])
    reference.H = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], float)
    reference.R = parameters.measurement_sigma_m**2 * np.eye(2)
    reference.Q = Q_continuous_white_noise(
        dim=2,
        dt=DT,
        spectral_density=parameters.acceleration_density_m2ps3,
        block_size=2,
        order_by_dim=False,
    )
    return reference


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("with_input", [False, True])
def test_filter_matches_filterpy_over_1000_steps_with_hidden_stretches(
    with_input: bool, compiled: bool, rng: np.random.Generator
) -> None:
    parameters = FilterParameters()
    ours = LegFilter(np.array([2.0, 0.1]), 0.0, parameters, compiled=compiled)
    reference = _reference(parameters, np.array([2.0, 0.1]))
    for k in range(1, 1001):
        u = rng.normal(size=2) * 5.0 if with_input else np.zeros(2)
        ours.predict(k * DT, u)
        reference.predict(u=u)
        if (k // 40) % 3 != 2:  # every third stretch of 40 steps is hidden: prediction only
            z = np.array([2.0 - 0.01 * k, 0.1]) + rng.normal(size=2) * 0.02
            ours.update(z)
            reference.update(z)
            np.testing.assert_allclose(
                ours.innovation, reference.y, rtol=0, atol=REFERENCE_AGREEMENT
            )
            np.testing.assert_allclose(ours.K, reference.K, rtol=0, atol=REFERENCE_AGREEMENT)
        np.testing.assert_allclose(ours.x, reference.x, rtol=0, atol=REFERENCE_AGREEMENT)
        np.testing.assert_allclose(ours.P, reference.P, rtol=0, atol=REFERENCE_AGREEMENT)


def _simulate(
    parameters: FilterParameters, rng: np.random.Generator, wrong_input_mps2: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """NEES and NIS per step of one run on data drawn from the filter's own model."""
    F, _ = transition_matrices(DT)
    Q = parameters.process_covariance(DT)
    R = parameters.measurement_covariance
    truth = np.array([3.0, 0.0, -1.2, 0.1])
    first = truth[:2] + rng.multivariate_normal(np.zeros(2), R)
    leg = LegFilter(first, 0.0, parameters)
    # Start the filter with the truth's uncertainty actually being what P says.
    leg.x[2:] = truth[2:] + rng.normal(size=2) * parameters.initial_velocity_sigma_mps
    nees, nis = np.zeros(STEPS), np.zeros(STEPS)
    for k in range(STEPS):
        truth = F @ truth + rng.multivariate_normal(np.zeros(4), Q)
        leg.predict((k + 1) * DT, np.array([wrong_input_mps2, 0.0]))
        z = truth[:2] + rng.multivariate_normal(np.zeros(2), R)
        leg.update(z)
        error = leg.x - truth
        nees[k] = error @ np.linalg.solve(leg.P, error)
        nis[k] = leg.nis
    return nees, nis


def test_filter_is_consistent_on_model_matched_data() -> None:
    rng = np.random.default_rng(11)
    parameters = FilterParameters()
    runs = [_simulate(parameters, rng) for _ in range(RUNS)]
    nees = np.mean([r[0] for r in runs], axis=0)
    nis = np.mean([r[1] for r in runs], axis=0)
    assert np.mean((nees >= NEES_BOUNDS[0]) & (nees <= NEES_BOUNDS[1])) >= 0.90
    assert np.mean((nis >= NIS_BOUNDS[0]) & (nis <= NIS_BOUNDS[1])) >= 0.90
    assert NIS_BOUNDS[0] <= nis.mean() <= NIS_BOUNDS[1]


def test_biased_innovations_fail_the_nis_test() -> None:
    """A wrong acceleration input biases every innovation.

    The mismatch: 60 m/s², about 3 × the consistent A_ave of a normal walk.
    """
    rng = np.random.default_rng(12)
    parameters = FilterParameters()
    runs = [_simulate(parameters, rng, wrong_input_mps2=60.0) for _ in range(RUNS)]
    nis = np.mean([r[1] for r in runs], axis=0)
    assert np.mean((nis >= NIS_BOUNDS[0]) & (nis <= NIS_BOUNDS[1])) < 0.5


def test_covariance_stays_symmetric_positive_definite_through_long_occlusion() -> None:
    leg = LegFilter(np.array([1.0, 0.0]), 0.0)
    for k in range(1, 151):  # 2 s hidden
        leg.predict(k * DT)
        np.testing.assert_array_equal(leg.P, leg.P.T)
        assert np.linalg.eigvalsh(leg.P).min() > 0
    assert leg.hidden_steps == 150
    assert leg.position_sigma_m > 0.1
    leg.update(np.array([1.0, 0.0]))
    assert leg.hidden_steps == 0 and np.linalg.eigvalsh(leg.P).min() > 0


def test_time_going_backwards_is_refused() -> None:
    leg = LegFilter(np.array([1.0, 0.0]), 1.0)
    with pytest.raises(ValueError, match="backwards"):
        leg.predict(0.5)


def test_seed_input_accelerates_along_the_velocity_and_supports_at_zero() -> None:
    velocity = np.array([-3.0, 4.0])
    np.testing.assert_allclose(
        seed_acceleration_input(velocity, LegPhase.ACCELERATING, 10.0), [-6.0, 8.0]
    )
    np.testing.assert_allclose(
        seed_acceleration_input(velocity, LegPhase.DECELERATING, 10.0), [6.0, -8.0]
    )
    np.testing.assert_array_equal(
        seed_acceleration_input(velocity, LegPhase.SUPPORTING, 10.0), [0.0, 0.0]
    )
    np.testing.assert_array_equal(
        seed_acceleration_input(np.zeros(2), LegPhase.ACCELERATING, 10.0), [0.0, 0.0]
    )


def test_invalid_noise_levels_name_the_field() -> None:
    with pytest.raises(ValueError, match="measurement_sigma_m"):
        FilterParameters(measurement_sigma_m=0.0)


def test_a_constant_input_moves_the_prediction_by_half_a_t_squared() -> None:
    leg = LegFilter(np.array([0.0, 0.0]), 0.0)
    u = np.array([3.0, -2.0])
    for k in range(1, 76):  # 1 s of predictions at 75 Hz
        leg.predict(k * DT, u)
    np.testing.assert_allclose(leg.position, 0.5 * u * 1.0**2, atol=1e-9)
    np.testing.assert_allclose(leg.velocity, u * 1.0, atol=1e-9)


def test_a_started_leg_is_the_filter_of_a_foot_leaving_at_an_unknown_speed() -> None:
    """The start hypothesis against filterpy fed the prior it stands for.

    A foot at rest lifts off between two 10 Hz scans and is 0.3 m on at the next: the prior
    is "from where last measured, at speed s ~ N(0, σ²) along the walking direction", i.e.
    P = diag(P_pos, σ_v² I) + σ² J Jᵀ with J = [d Δt; d].
    """
    parameters = FilterParameters()
    leg = LegFilter(np.array([1.0, 2.0]), 0.0, parameters)
    leg.update_zero_velocity(0.05)  # a standing foot (the supporting leg's update)
    dt, sigma, direction = 0.1, 3.0, np.array([0.6, 0.8])
    leg.predict(dt)
    ahead = np.array([1.0, 2.0]) + 0.3 * direction + np.array([0.01, -0.0075])
    assert leg.mahalanobis2(ahead) > 9.21  # out of the gate of the leg at rest
    jacobian = np.concatenate([direction * dt, direction])
    prior = np.zeros((4, 4))
    prior[:2, :2] = leg.P[:2, :2]
    prior[2:, 2:] = 0.3**2 * np.eye(2)
    prior += sigma**2 * np.outer(jacobian, jacobian)
    reference = KalmanFilter(dim_x=4, dim_z=2)
    reference.x = np.array([1.0, 2.0, 0.0, 0.0])
    reference.P = prior
    reference.H = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], float)
    reference.R = parameters.measurement_sigma_m**2 * np.eye(2)
    innovation = ahead - reference.x[:2]
    S = reference.H @ prior @ reference.H.T + reference.R
    expected = float(innovation @ np.linalg.solve(S, innovation))
    assert leg.started_mahalanobis2(ahead, direction, sigma) == pytest.approx(expected, rel=1e-12)
    assert expected < 9.21  # inside the gate under the hypothesis
    behind = np.array([1.0, 2.0]) - 0.3 * direction
    assert leg.started_mahalanobis2(behind, direction, sigma) == np.inf  # feet swing forward
    leg.start(direction, sigma, 0.3)
    leg.update(ahead)
    reference.update(ahead)
    np.testing.assert_allclose(leg.x, reference.x, atol=REFERENCE_AGREEMENT)
    np.testing.assert_allclose(leg.P, reference.P, atol=REFERENCE_AGREEMENT)
    assert float(leg.velocity @ direction) > 2.0  # the swing's speed, learnt from one scan


def test_the_compiled_filter_follows_the_numpy_form_through_every_kind_of_step(
    rng: np.random.Generator,
) -> None:
    parameters = FilterParameters()
    legs = [LegFilter(np.array([1.0, -0.5]), 0.0, parameters, compiled=c) for c in (True, False)]
    t = 0.0
    for k in range(1000):
        t += float(rng.uniform(0.005, 0.15))  # any scan rate, and gaps
        u = rng.normal(size=2) * 5.0
        density = float(rng.choice([1.0, 20.0]))
        z = np.array([1.0 + 0.01 * k, -0.5]) + rng.normal(size=2) * 0.02
        kind = k % 7
        for leg in legs:
            leg.predict(t, u, density)
            if kind == 3:
                leg.stop(0.05)
            elif kind == 5:
                leg.start(np.array([0.8, 0.6]), 1.0, 0.1)
            if kind != 6:  # hidden at every seventh scan
                leg.update(z)
            if kind == 2:
                leg.update_zero_velocity(0.02)
        compiled, reference = legs
        for name in ("x", "P", "x_prior", "P_prior", "x_post", "P_post"):
            np.testing.assert_allclose(
                getattr(compiled, name), getattr(reference, name), rtol=0, atol=1e-12, err_msg=name
            )
        assert compiled.mahalanobis2(z + 0.03) == pytest.approx(
            reference.mahalanobis2(z + 0.03), rel=1e-12
        )
        if kind != 6:
            assert compiled.nis == pytest.approx(reference.nis, rel=1e-12)
            np.testing.assert_allclose(compiled.K, reference.K, rtol=0, atol=1e-12)
            np.testing.assert_allclose(compiled.S, reference.S, rtol=0, atol=1e-12)
