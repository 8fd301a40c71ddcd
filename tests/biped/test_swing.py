"""The ballistic swing OCP: its physics against pinocchio, its physiology, its errors, its cache."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from biped.dynamics import CasadiDynamics
from biped.errors import GaitInfeasible
from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.swing import (
    SegmentParameters,
    SwingCache,
    SwingSolution,
    SwingSpec,
    build_swing_problem,
    planar_swing_model,
    solve_swing,
)

ANKLE_PATH_TOLERANCE_M = 1e-3  # the issue: re-integration within 1 mm
HEEL_STRIKE_TOLERANCE_S = 1e-3  # and heel strike within 1 ms
ENERGY_DRIFT_TOLERANCE = 1e-6  # |ΔE| / E in the passive half


@pytest.fixture(scope="module")
def segments(human: HumanModel) -> SegmentParameters:
    return SegmentParameters.from_human(human)


@pytest.fixture(scope="module")
def nominal(
    segments: SegmentParameters, normal_gait: GaitParameters, swing_cache: SwingCache
) -> SwingSolution:
    return swing_cache.solve(segments, SwingSpec.steady(normal_gait))


def test_segment_parameters_come_from_the_model(
    human: HumanModel, segments: SegmentParameters
) -> None:
    legs = 2 * (segments.thigh_mass_kg + segments.shank_mass_kg + segments.foot_mass_kg)
    assert segments.hat_mass_kg + legs == pytest.approx(human.total_mass_kg(), rel=1e-12)
    lengths = human.segment_lengths_m()
    assert segments.thigh_length_m == pytest.approx(lengths["thigh"])
    assert segments.shank_length_m == pytest.approx(lengths["shank"])
    assert segments.heel_m + segments.toe_m == pytest.approx(lengths["foot"])


def test_planar_model_kinematics_match_pinocchio(segments: SegmentParameters) -> None:
    model = planar_swing_model(segments)
    data = model.createData()
    dynamics = CasadiDynamics(model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-1.0, 1.0, 3)
        pin.framesForwardKinematics(model, data, q)
        for frame in ("hip", "swing_knee", "swing_ankle"):
            ours = np.ravel(dynamics.frame_position(q, frame).full())
            np.testing.assert_allclose(
                ours, data.oMf[model.getFrameId(frame)].translation, atol=1e-12
            )
    # With the legs straight and upright, the hip is one leg length above the stance ankle.
    pin.framesForwardKinematics(model, data, np.zeros(3))
    hip = data.oMf[model.getFrameId("hip")].translation
    assert hip[2] == pytest.approx(segments.ankle_height_m + segments.leg_length_m)


def test_reintegration_with_pinocchio_aba_reproduces_the_swing(nominal: SwingSolution) -> None:
    check = nominal.verify()
    assert check.max_ankle_deviation_m < ANKLE_PATH_TOLERANCE_M
    assert abs(check.heel_strike_error_s) < HEEL_STRIKE_TOLERANCE_S
    assert check.passive_energy_drift < ENERGY_DRIFT_TOLERANCE
    assert check.ocp_passive_energy_drift < ENERGY_DRIFT_TOLERANCE


def test_muscles_act_in_the_first_half_only(nominal: SwingSolution) -> None:
    half = nominal.spec.intervals // 2
    assert np.all(nominal.torque_nm[half:] == 0.0)
    assert np.abs(nominal.torque_nm[:half]).max() > 1.0
    assert nominal.cost > 0.0


def test_boundary_conditions_hold(nominal: SwingSolution, segments: SegmentParameters) -> None:
    paths = nominal.frame_paths()
    spec = nominal.spec
    np.testing.assert_allclose(
        paths["swing_toe"][0], [segments.toe_m - spec.step_from_m, 0.0], atol=1e-8
    )
    np.testing.assert_allclose(
        paths["swing_heel"][-1], [spec.step_to_m - segments.heel_m, 0.0], atol=1e-8
    )
    assert nominal.q[-1, 2] == pytest.approx(0.0, abs=1e-8)  # knee extended at heel strike
    hip = paths["hip"][:, 0]
    assert hip[-1] - hip[0] == pytest.approx(spec.hip_travel_m, abs=1e-8)
    assert nominal.q[:, 2].min() >= -1e-8  # no hyperextension


def test_normal_swing_is_physiological(nominal: SwingSolution) -> None:
    assert 0.35 <= nominal.spec.swing_time_s <= 0.5
    assert 45.0 <= math.degrees(nominal.peak_knee_flexion_rad()) <= 75.0
    assert nominal.min_toe_clearance_m() >= 0.01 - 1e-6


def test_an_impossible_step_raises_gait_infeasible_with_the_status(
    segments: SegmentParameters,
) -> None:
    spec = SwingSpec(step_from_m=1.0, step_to_m=2.0, swing_time_s=0.4, hip_travel_m=1.2)
    with pytest.raises(GaitInfeasible) as info:
        solve_swing(build_swing_problem(segments, spec))
    assert info.value.status != "Solve_Succeeded"
    assert info.value.parameters == spec
    assert "2.000 m ahead" in str(info.value)


@pytest.mark.parametrize(
    ("field", "value"), [("swing_time_s", 0.05), ("intervals", 7), ("clearance_m", -0.01)]
)
def test_invalid_specs_name_the_field(field: str, value: float) -> None:
    kwargs = {"step_from_m": 0.7, "step_to_m": 0.7, "swing_time_s": 0.45, "hip_travel_m": 0.6}
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        SwingSpec(**kwargs)  # type: ignore[arg-type]


def test_cache_answers_a_repeated_spec_without_solving(
    segments: SegmentParameters, tmp_path: Path
) -> None:
    spec = SwingSpec(step_from_m=0.6, step_to_m=0.6, swing_time_s=0.45, hip_travel_m=0.48)
    cache = SwingCache(folder=tmp_path)
    first = cache.solve(segments, spec)
    assert (cache.misses, cache.hits) == (1, 0)
    assert cache.solve(segments, spec) is first
    assert cache.hits == 1
    # A new process (a new cache on the same folder) reads the stored solution.
    reread = SwingCache(folder=tmp_path).solve(segments, spec)
    np.testing.assert_array_equal(reread.q, first.q)
    np.testing.assert_array_equal(reread.torque_nm, first.torque_nm)
    assert len(list(tmp_path.glob("swing-*.npz"))) == 1
    assert not list(tmp_path.glob(".*"))  # no temporary files left


def test_cache_remembers_a_spec_ipopt_found_no_swing_for(
    segments: SegmentParameters, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import biped.swing.cache as cache_module
    from biped.errors import GaitInfeasible

    solves: list[SwingSpec] = []

    def infeasible(problem):  # type: ignore[no-untyped-def]
        solves.append(problem.spec)
        raise GaitInfeasible("Infeasible_Problem_Detected", problem.spec)

    monkeypatch.setattr(cache_module, "solve_swing", infeasible)
    spec = SwingSpec(step_from_m=0.6, step_to_m=0.6, swing_time_s=0.45, hip_travel_m=0.48)
    cache = SwingCache(folder=tmp_path)
    for _ in range(3):
        with pytest.raises(GaitInfeasible, match="Infeasible_Problem_Detected"):
            cache.solve(segments, spec)
    assert len(solves) == 1 and (cache.misses, cache.hits) == (1, 2)
    # A new process reads the failure from the folder and does not solve again either.
    with pytest.raises(GaitInfeasible) as raised:
        SwingCache(folder=tmp_path).solve(segments, spec)
    assert raised.value.status == "Infeasible_Problem_Detected" and raised.value.parameters == spec
    assert len(solves) == 1
    assert [p.name.endswith(".infeasible.json") for p in tmp_path.iterdir()] == [True]
    # Another spec is solved (and fails) on its own.
    with pytest.raises(GaitInfeasible):
        cache.solve(segments, dataclasses.replace(spec, step_to_m=0.61))
    assert len(solves) == 2


@pytest.mark.parametrize("status", ["User_Requested_Stop", "NonIpopt_Exception_Thrown"])
def test_cache_does_not_remember_a_solve_that_was_stopped_or_crashed(
    status: str, segments: SegmentParameters, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Such an ending says nothing of the spec: the next walk must solve it again.
    import biped.swing.cache as cache_module
    from biped.errors import GaitInfeasible

    solves: list[SwingSpec] = []

    def stopped(problem):  # type: ignore[no-untyped-def]
        solves.append(problem.spec)
        raise GaitInfeasible(status, problem.spec)

    monkeypatch.setattr(cache_module, "solve_swing", stopped)
    spec = SwingSpec(step_from_m=0.6, step_to_m=0.6, swing_time_s=0.45, hip_travel_m=0.48)
    cache = SwingCache(folder=tmp_path)
    for _ in range(2):
        with pytest.raises(GaitInfeasible, match=status):
            cache.solve(segments, spec)
    assert len(solves) == 2 and cache.misses == 2
    assert list(tmp_path.iterdir()) == []


def test_same_problem_gives_identical_solutions(segments: SegmentParameters) -> None:
    spec = SwingSpec(step_from_m=0.5, step_to_m=0.5, swing_time_s=0.45, hip_travel_m=0.4)
    a = solve_swing(build_swing_problem(segments, spec))
    b = solve_swing(build_swing_problem(segments, spec))
    assert a.q.tobytes() == b.q.tobytes()


# --- The forefoot rocker: the stance heel rising in terminal stance -------------------------


@pytest.fixture(scope="module")
def push_off_swing(
    human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache
) -> SwingSolution:
    """The walker's steady swing: heel rise, toe-off knee target, knee bound, travel slack."""
    from biped.walk import Walker

    walker = Walker(human, normal_gait, cache=swing_cache)
    length = normal_gait.step_length_m
    return walker.solve_swing(length, length)


def test_the_stance_ankle_rolls_about_the_fixed_toe(segments: SegmentParameters) -> None:
    """Position against the rolling geometry, velocity and acceleration against differences."""
    from biped.swing.problem import stance_ankle_motion, stance_heel_rise

    spec = SwingSpec(
        step_from_m=0.7, step_to_m=0.7, swing_time_s=0.45, hip_travel_m=0.56, heel_rise_rad=0.33
    )
    t = np.linspace(0.0, spec.swing_time_s, 91)
    position, velocity, acceleration = stance_ankle_motion(t, spec, segments)
    phi, rate, _ = stance_heel_rise(t, spec)
    toe, height = segments.toe_m, segments.ankle_height_m
    # The ankle keeps its distance from the toe, which stays on the floor, and turns with φ.
    from_toe = position + np.array([-toe, height])  # toe at (toe, -height) from the ankle
    np.testing.assert_allclose(np.hypot(*from_toe.T), math.hypot(toe, height), atol=1e-12)
    turned = np.arctan2(from_toe[:, 1], -from_toe[:, 0]) - math.atan2(height, toe)
    np.testing.assert_allclose(turned, phi, atol=1e-12)
    assert position[-1, 1] > 0.05  # 19° lifts the ankle 6 cm, and forward
    assert position[-1, 0] > 0.03
    h = 1e-6
    ahead, _, _ = stance_ankle_motion(t + h, spec, segments)
    behind, _, _ = stance_ankle_motion(t - h, spec, segments)
    np.testing.assert_allclose(velocity, (ahead - behind) / (2 * h), atol=1e-7)
    _, v_ahead, _ = stance_ankle_motion(t + h, spec, segments)
    _, v_behind, _ = stance_ankle_motion(t - h, spec, segments)
    np.testing.assert_allclose(acceleration, (v_ahead - v_behind) / (2 * h), atol=1e-4)
    assert np.all(np.diff(phi) >= 0.0) and rate[-1] > 0.0  # rising into double support


def test_the_heel_rises_from_rest_without_a_jump_in_acceleration() -> None:
    """φ, φ̇, φ̈ are zero where the rise starts (the collocation sees no jump); φ₁ at the end."""
    from biped.swing.problem import stance_heel_rise

    spec = SwingSpec(
        step_from_m=0.7, step_to_m=0.7, swing_time_s=0.45, hip_travel_m=0.56, heel_rise_rad=0.3
    )
    start = spec.heel_rise_from * spec.swing_time_s
    for value in stance_heel_rise(np.array([0.0, start]), spec):
        np.testing.assert_allclose(value, 0.0, atol=1e-15)
    phi, _, acceleration = stance_heel_rise(spec.swing_time_s, spec)
    assert float(phi) == pytest.approx(0.3)
    assert float(acceleration) == pytest.approx(0.0, abs=1e-9)


def test_a_translating_root_is_a_fixed_root_under_gravity_less_its_acceleration(
    segments: SegmentParameters,
) -> None:
    """The OCP's heel rise, against pinocchio with the root on two prismatic joints.

    The reference drives the root's x and z with the prescribed acceleration: M q̈ = τ - h
    split into root and chain rows, solved for the chain given the root's q̈.
    """
    chain = planar_swing_model(segments)
    base = pin.Model()
    x = base.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "root_x")
    z = base.addJoint(x, pin.JointModelPZ(), pin.SE3.Identity(), "root_z")
    base.addFrame(pin.Frame("root", z, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    moving = pin.appendModel(base, chain, base.getFrameId("root"), pin.SE3.Identity())
    data_moving, data_fixed = moving.createData(), chain.createData()
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, v = rng.uniform(-1.0, 1.0, 3), rng.uniform(-3.0, 3.0, 3)
        tau = np.concatenate([[0.0], rng.uniform(-20.0, 20.0, 2)])
        root_acceleration = rng.uniform(-8.0, 8.0, 2)
        root_velocity = rng.uniform(-1.0, 1.0, 2)
        q_all = np.concatenate([[0.1, 0.05], q])
        v_all = np.concatenate([root_velocity, v])
        mass = pin.crba(moving, data_moving, q_all)
        mass = np.triu(mass) + np.triu(mass, 1).T
        bias = pin.nonLinearEffects(moving, data_moving, q_all, v_all)
        reference = np.linalg.solve(mass[2:, 2:], tau - bias[2:] - mass[2:, :2] @ root_acceleration)
        chain.gravity.linear = np.array([-root_acceleration[0], 0.0, -9.81 - root_acceleration[1]])
        ours = pin.aba(chain, data_fixed, q, v, tau)
        np.testing.assert_allclose(ours, reference, rtol=1e-9, atol=1e-9)


def test_the_walkers_swing_reintegrates_with_pinocchio_aba(push_off_swing: SwingSolution) -> None:
    """The heel-rise swing: the ABA under g - a of the rising ankle, energy against work."""
    assert push_off_swing.spec.heel_rise_rad > 0.3
    check = push_off_swing.verify()
    assert check.max_ankle_deviation_m < ANKLE_PATH_TOLERANCE_M
    assert abs(check.heel_strike_error_s) < HEEL_STRIKE_TOLERANCE_S
    assert check.passive_energy_drift < ENERGY_DRIFT_TOLERANCE
    assert check.ocp_passive_energy_drift < ENERGY_DRIFT_TOLERANCE


def test_the_walkers_swing_starts_at_the_stance_knee_and_keeps_its_bounds(
    push_off_swing: SwingSolution, segments: SegmentParameters
) -> None:
    spec = push_off_swing.spec
    assert spec.toe_off_knee_rad is not None
    assert math.degrees(push_off_swing.q[0, 2]) == pytest.approx(40.0, abs=3.0)
    assert push_off_swing.q[:, 2].max() <= spec.knee_max_rad + 1e-6
    paths = push_off_swing.frame_paths()
    travel = paths["hip"][-1, 0] - paths["hip"][0, 0]
    assert (1 - spec.hip_travel_slack) * spec.hip_travel_m - 1e-8 <= travel
    assert travel <= spec.hip_travel_m + 1e-8
    # The heel lands one step ahead of where the stance ankle stood flat, on the floor.
    np.testing.assert_allclose(
        paths["swing_heel"][-1], [spec.step_to_m - segments.heel_m, 0.0], atol=1e-8
    )
    assert push_off_swing.min_toe_clearance_m() >= spec.clearance_m - 1e-6


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("heel_rise_rad", 0.7),
        ("heel_rise_from", 0.95),
        ("toe_off_knee_rad", 1.5),
        ("toe_off_knee_weight", -1.0),
        ("hip_travel_slack", 0.5),
        ("knee_max_rad", 0.1),
    ],
)
def test_invalid_push_off_fields_name_the_field(field: str, value: float) -> None:
    kwargs = {"step_from_m": 0.7, "step_to_m": 0.7, "swing_time_s": 0.45, "hip_travel_m": 0.6}
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        SwingSpec(**kwargs)  # type: ignore[arg-type]
