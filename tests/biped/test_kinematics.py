"""A walk measured as a gait lab measures it: angles from q checked against FK geometry."""

from __future__ import annotations

import numpy as np
import pytest

from biped.kinematics import (
    CYCLE_PERCENT,
    foot_points,
    gait_cycles,
    normalised,
    sagittal_angles,
)
from biped.model import HumanModel
from biped.trajectory import GaitTrajectory


def _sagittal(vector: np.ndarray, forward: np.ndarray) -> float:
    """A leg segment's inclination from straight down, distal end forward positive [deg]."""
    return float(np.degrees(np.arctan2(vector[:2] @ forward, -vector[2])))


def test_joint_angles_are_the_segments_angles_pinocchio_places(
    human: HumanModel, walk: GaitTrajectory
) -> None:
    """Hip (thigh), knee and ankle from q against the segments' directions by FK."""
    angles = sagittal_angles(walk)
    frames = ["left_upperleg", "left_lowerleg", "left_foot_segment"]

    def geometry(q: np.ndarray) -> tuple[float, float, float]:
        p = human.frame_positions(q, frames)
        trunk = human.transform_frame_to_world(q, "trunk")[:3, :3]
        forward = trunk[:2, 0] / np.linalg.norm(trunk[:2, 0])
        thigh = _sagittal(p["left_lowerleg"] - p["left_upperleg"], forward)
        shank = _sagittal(p["left_foot_segment"] - p["left_lowerleg"], forward)
        foot = human.transform_frame_to_world(q, "left_sole")[:3, :3][:, 0]  # toe-ward axis
        foot_pitch = float(np.degrees(np.arctan2(foot[2], foot[:2] @ forward)))
        return thigh, thigh - shank, foot_pitch - shank

    neutral = geometry(human.neutral_configuration())
    errors = []
    for k in range(0, len(walk.time_s), 7):
        thigh, knee, ankle = (a - b for a, b in zip(geometry(walk.q[k]), neutral, strict=True))
        errors.append(
            (
                thigh - angles.thigh_deg["left"][k],
                knee - angles.knee_deg["left"][k],
                ankle - angles.ankle_deg["left"][k],
            )
        )
    # The hip's adduction and rotation tilt the segments out of the sagittal plane a little.
    assert np.abs(errors).max(axis=0) == pytest.approx([0, 0, 0], abs=1.5)
    assert angles.knee_deg["left"].max() > 40.0  # a swing's knee, so the check saw motion
    assert np.abs(angles.pelvis_pitch_deg).max() < 1.0  # the trunk is held upright


def test_cycles_run_heel_strike_to_heel_strike_with_the_walks_timing(
    walk: GaitTrajectory,
) -> None:
    cycles = gait_cycles(walk)
    assert [c.side for c in cycles] == ["right", "left", "right", "left"]  # 6 steps
    assert [c.steady for c in cycles] == [False, True, True, False]
    for cycle in cycles:
        assert cycle.heel_strike_s < cycle.opposite_toe_off_s < cycle.opposite_heel_strike_s
        assert cycle.opposite_heel_strike_s < cycle.toe_off_s < cycle.next_heel_strike_s
        assert cycle.period_s == pytest.approx(walk.gait.period_s, abs=0.02)
        assert cycle.stance_percent == pytest.approx(100 * walk.gait.stance_fraction, abs=1.0)
        expected = 100 * walk.gait.double_support_fraction
        assert cycle.double_support_percent == pytest.approx(expected, abs=1.0)
        assert cycle.stance_percent < cycle.percent(cycle.mid_swing_s) < 100.0


def test_normalised_samples_a_cycle_at_51_points(walk: GaitTrajectory) -> None:
    cycle = gait_cycles(walk)[1]
    line = 3.0 * walk.time_s + 1.0
    expected = 3.0 * (cycle.heel_strike_s + CYCLE_PERCENT / 100 * cycle.period_s) + 1.0
    np.testing.assert_allclose(normalised(walk.time_s, line, cycle), expected, atol=1e-9)
    assert CYCLE_PERCENT[[0, 1, -1]].tolist() == [0.0, 2.0, 100.0]


def test_the_feet_stay_on_the_floor_in_stance_and_clear_it_in_swing(
    human: HumanModel, walk: GaitTrajectory
) -> None:
    feet = foot_points(human, walk)
    for cycle in gait_cycles(walk):
        side, t = cycle.side, feet.time_s
        stance = (t > cycle.heel_strike_s + 0.15 * cycle.period_s) & (
            t < cycle.opposite_heel_strike_s
        )
        assert np.abs(feet.lowest_m[side][stance]).max() < 2e-3  # flat on the floor (z = 0)
        # The swing OCP keeps its heel and toe points 1 cm up in mid-swing, and its
        # least-torque swing passes close to that (people: 1-2 cm, Winter 1992); the mesh
        # agrees.
        clearance = feet.min_toe_clearance_m(cycle)
        assert clearance >= 0.01 - 2e-4
        if cycle.steady:
            assert clearance < 0.02
        assert (feet.top_m[side] > feet.lowest_m[side]).all()
        assert (feet.heel_m[side] >= feet.lowest_m[side] - 1e-12).all()


def test_the_stance_knee_absorbs_the_landing_and_straightens_by_midstance(
    walk: GaitTrajectory,
) -> None:
    """Loading response: 15-20° near 12 % of the cycle, ~5-7° at 40 % (Perry; Schwartz 2008)."""
    from biped.walk.targets import StanceKnee

    angles = sagittal_angles(walk)
    for cycle in (c for c in gait_cycles(walk) if c.steady):
        knee = normalised(walk.time_s, angles.knee_deg[cycle.side], cycle)
        early = knee[CYCLE_PERCENT <= 30]
        peak = int(np.argmax(early))
        assert 12.0 <= early[peak] <= 22.0
        assert 8.0 <= CYCLE_PERCENT[peak] <= 18.0
        assert knee[CYCLE_PERCENT == 40][0] < 10.0
        assert early[0] < 12.0  # nearly straight at heel strike
    profile = StanceKnee()
    assert np.degrees(profile.flexion_rad(12.0)) == pytest.approx(18.0)
    assert np.degrees(profile.flexion_rad(0.0)) == pytest.approx(5.0)
    assert np.degrees(profile.flexion_rad(40.0)) == pytest.approx(5.0)
    assert np.degrees(profile.flexion_rad(45.0)) == pytest.approx(7.5)  # into pre-swing
    assert np.degrees(profile.flexion_rad(50.0)) == pytest.approx(10.0)
    with pytest.raises(ValueError, match="midstance_percent"):
        StanceKnee(loading_percent=20.0, midstance_percent=15.0)


def test_the_stance_heel_rises_over_the_toe_in_terminal_stance(
    human: HumanModel, walk: GaitTrajectory
) -> None:
    """Flat through midstance, then the heel up (19° of pitch at the other heel strike)."""
    import math

    from biped.swing import SegmentParameters

    segments = SegmentParameters.from_human(human)
    feet = foot_points(human, walk)
    for cycle in (c for c in gait_cycles(walk) if c.steady):
        heel = normalised(feet.time_s, feet.heel_m[cycle.side], cycle)
        lowest = normalised(feet.time_s, feet.lowest_m[cycle.side], cycle)
        midstance = (CYCLE_PERCENT >= 15) & (CYCLE_PERCENT <= 28)
        assert np.abs(heel[midstance]).max() < 5e-3  # flat
        assert np.abs(lowest[CYCLE_PERCENT <= 50]).max() < 2e-3  # the toe never leaves
        at_strike = float(heel[CYCLE_PERCENT == 50][0])
        expected = (segments.heel_m + segments.toe_m) * math.sin(math.radians(19.0))
        assert at_strike == pytest.approx(expected, abs=0.015)
        assert np.all(np.diff(heel[(CYCLE_PERCENT >= 32) & (CYCLE_PERCENT <= 50)]) > 0)
