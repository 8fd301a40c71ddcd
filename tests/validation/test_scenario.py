"""Scenarios: the seed's experiment by default, named variations, sampling, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from validation.run.scenario import SCENARIOS, Scenario, UnknownScenario, sample_scenario, scenario


def test_the_default_is_the_seeds_experiment() -> None:
    default = scenario()
    assert default == SCENARIOS["head-on"] == Scenario()
    np.testing.assert_array_equal(default.goal_xy, [5.0, 0.0])
    start, heading = default.pedestrian_start
    np.testing.assert_array_equal(start, default.goal_xy)  # it starts where the robot goes
    assert heading == pytest.approx(math.pi)  # face to face
    assert default.laser_spec().name == "sick-lms200-1deg"


def test_a_stride_sets_the_step_length() -> None:
    slow = scenario("head-on", stride_m=0.4)
    assert slow.gait().step_length_m == pytest.approx(0.2)
    assert scenario().gait().speed_mps == pytest.approx(1.3)


def test_unknown_scenarios_name_the_known_ones() -> None:
    with pytest.raises(UnknownScenario, match="head-on"):
        scenario("moon")


@pytest.mark.parametrize(
    ("field", "value"),
    [("goal_distance_m", 0.5), ("speed_mps", 3.0), ("laser", "radar"), ("timeout_s", 1.0)],
)
def test_out_of_range_fields_are_refused_by_name(field: str, value: object) -> None:
    with pytest.raises(ValueError, match=field):
        scenario("head-on", **{field: value})


def test_sampling_is_seeded_and_stays_in_range() -> None:
    a = [sample_scenario(np.random.default_rng(s)) for s in range(30)]
    b = [sample_scenario(np.random.default_rng(s)) for s in range(30)]
    assert a == b
    assert all(1.55 <= s.height_m <= 1.90 and abs(s.lateral_offset_m) <= 0.3 for s in a)
    assert {s.stride_m for s in a} == {0.0, 0.4}  # the seed's short stride is among them
    assert all(0.5 <= s.pedestrian.p_comply <= 1.0 for s in a)
    fixed = sample_scenario(np.random.default_rng(0), p_comply=0.9, noise_sigma_m=0.01)
    assert fixed.pedestrian.p_comply == 0.9 and fixed.laser_spec().noise_sigma_m == 0.01


def test_a_scenario_survives_a_round_trip_through_plain_values() -> None:
    for named in SCENARIOS.values():
        assert Scenario.from_dict(named.to_dict()) == named


def test_the_crossing_walker_crosses_the_robots_path_ahead_of_it() -> None:
    start, heading = scenario("crossing").pedestrian_start
    direction = np.array([math.cos(heading), math.sin(heading)])
    steps = -start[1] / direction[1]  # along its direction to y = 0
    assert steps > 0.0
    crossing_x = start[0] + steps * direction[0]
    assert 0.0 < crossing_x < scenario("crossing").goal_distance_m


def test_fixing_p_comply_leaves_the_rest_of_the_trial_alone() -> None:
    free = sample_scenario(np.random.default_rng(3))
    fixed = sample_scenario(np.random.default_rng(3), p_comply=0.95)
    assert fixed.pedestrian.p_comply == 0.95
    assert fixed.height_m == free.height_m and fixed.lateral_offset_m == free.lateral_offset_m
    assert fixed.pedestrian.p_right == free.pedestrian.p_right
    assert sample_scenario(np.random.default_rng(3), base=scenario("noisy")).noise_sigma_m == 0.03
