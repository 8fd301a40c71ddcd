"""The cut model: its table's interpolation, the leg's phase from the stage, the ankle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from biped.gait import Stage
from estimation.cut import CutModel, ankle_from_centre, phase_of
from estimation.landing import Landing
from estimation.stage import StageState


def _model() -> CutModel:
    """Two heights, four bins; along = 0.01 * bin + height, across = -0.001 * bin."""
    heights = (0.1, 0.3)
    bins = 4

    def table(shift: float) -> np.ndarray:
        out = np.zeros((2, bins, 4))
        for j, h in enumerate(heights):
            for k in range(bins):
                out[j, k] = (0.01 * k + h + shift, -0.001 * k, 0.02, 0.005)
        return out

    return CutModel(heights, bins, table(0.0), table(1.0), "test")


def test_the_table_is_read_at_bin_centres_and_linear_between() -> None:
    model = _model()
    # Bin k's centre is at (k + 1/2) / 4: there the table's value itself.
    assert model.offset(True, 0.125, 0.1).along_m == pytest.approx(0.1)
    assert model.offset(True, 0.375, 0.1).along_m == pytest.approx(0.11)
    assert model.offset(True, 0.25, 0.1).along_m == pytest.approx(0.105)
    assert model.offset(False, 0.875, 0.1).along_m == pytest.approx(1.13)
    # Flat beyond the end bins, and the fraction clipped to [0, 1].
    assert model.offset(True, 0.0, 0.1).along_m == pytest.approx(0.1)
    assert model.offset(True, 1.7, 0.1).along_m == pytest.approx(0.13)
    # Linear in the laser height.
    assert model.offset(True, 0.125, 0.2).along_m == pytest.approx(0.2)
    assert model.offset(True, 0.375, 0.3).across_m == pytest.approx(-0.001)
    assert model.offset(True, 0.5, 0.3).along_sd_m == pytest.approx(0.02)
    with pytest.raises(ValueError, match=r"laser height must be in \[0.1, 0.3\] m, got 0.5"):
        model.offset(True, 0.5, 0.5)


def test_the_table_goes_through_json_and_bad_tables_are_refused() -> None:
    model = _model()
    again = CutModel.from_json(model.to_json())
    assert again.laser_heights_m == model.laser_heights_m and again.source == "test"
    np.testing.assert_allclose(again.stance, model.stance, atol=1e-5)
    with pytest.raises(ValueError, match="shape"):
        CutModel((0.1,), 4, np.zeros((1, 3, 4)), np.zeros((1, 4, 4)))
    with pytest.raises(ValueError, match="increase"):
        CutModel((0.2, 0.1), 4, np.zeros((2, 4, 4)), np.zeros((2, 4, 4)))
    with pytest.raises(ValueError, match="not a cut model"):
        CutModel.from_json('{"bins": 3}')


def test_the_shipped_table_says_what_the_cut_at_ten_centimetres_is() -> None:
    model = CutModel.load()
    assert model.laser_heights_m[0] <= 0.1 <= model.laser_heights_m[-1]
    assert "walkers" in model.source
    # At the heel strike the plane cuts the dorsiflexed forefoot, ahead of the ankle; in
    # mid-stance the foot is flat and the shank upright over it: the cut is at the ankle.
    assert model.offset(True, 0.01, 0.1).along_m > 0.06
    assert abs(model.offset(True, 0.3, 0.1).along_m) < 0.02
    assert abs(model.offset(True, 0.3, 0.1).across_m) < 0.02


def _stage(
    idling: str | None, liftoff: float | None, landing: Landing | None, *, t_i: float = 0.4
) -> StageState:
    return StageState(
        idling=idling,
        stage=Stage.DOUBLE_SUPPORT,
        seed_stage=Stage.DOUBLE_SUPPORT,
        landing=None,
        last_landing=landing,
        next_landing_s=math.nan,
        idle_time_s=t_i,
        stride_m=1.2,
        cycle_s=1.0,
        a_ave_mps2=1.0,
        liftoff_s=liftoff,
    )


def test_a_legs_phase_comes_from_its_liftoff_or_its_landing() -> None:
    landed = Landing(2.0, "left", np.zeros(2))
    stage = _stage("right", 2.1, landed)
    assert phase_of(stage, "right", 2.3) == (False, pytest.approx(0.5))  # 0.2 s of T_i 0.4
    # The left leg landed at 2.0 and stands through T - T_i = 0.6 s.
    assert phase_of(stage, "left", 2.3) == (True, pytest.approx(0.5))
    # In double support, the leg that did not land last landed half a cycle earlier.
    double = _stage(None, None, landed)
    assert phase_of(double, "right", 2.05) == (True, pytest.approx(0.55 / 0.6))
    assert phase_of(_stage(None, None, None), "left", 1.0) is None


def test_the_ankle_is_the_centre_less_the_offset_turned_into_the_walk() -> None:
    model = _model()
    centre = np.array([1.0, 2.0])
    phase = (True, 0.125)  # along 0.1, across 0 at 0.1 m
    # Walking along +y: ahead is +y, the left leg's outward is -x.
    ankle = ankle_from_centre(centre, "left", phase, np.array([0.0, 1.3]), model)
    np.testing.assert_allclose(ankle, [1.0, 1.9])
    phase = (True, 0.375)  # along 0.11, across -0.001: the centre 1 mm inward of the ankle
    right = ankle_from_centre(centre, "right", phase, np.array([0.0, 1.3]), model)
    np.testing.assert_allclose(right, [1.0 + 0.001, 2.0 - 0.11])  # inward of it: -x
    left = ankle_from_centre(centre, "left", phase, np.array([0.0, 1.3]), model)
    np.testing.assert_allclose(left, [1.0 - 0.001, 2.0 - 0.11])
    # Standing still or without a phase: the walk's direction is unknown, the centre stays.
    np.testing.assert_allclose(ankle_from_centre(centre, "left", phase, np.zeros(2), model), centre)
    np.testing.assert_allclose(
        ankle_from_centre(centre, "left", None, np.array([1.0, 0.0]), model), centre
    )
