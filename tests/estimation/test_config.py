"""Tracker parameters as TOML: every field round-trips, bad files name what is wrong."""

from __future__ import annotations

import pytest

from estimation.stage import LandingRule
from estimation.tracker import TrackerParameters


def test_every_parameter_round_trips_through_toml() -> None:
    parameters = TrackerParameters()
    assert TrackerParameters.from_toml(parameters.to_toml()) == parameters


def test_a_file_may_change_a_few_fields_and_keeps_the_defaults_for_the_rest() -> None:
    text = '[stage]\nlanding_rule = "footprint"\n[initiation]\nwindow_s = 1.5\n'
    parameters = TrackerParameters.from_toml(text)
    assert parameters.stage.landing_rule is LandingRule.FOOTPRINT
    assert parameters.initiation.window_s == 1.5
    assert parameters.background == TrackerParameters().background


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[stage]\nv_mn = 1.0\n", r"unknown parameter 'v_mn' in \[stage\]; valid: \["),
        ("[background]\ncell_m = 5.0\n", r"cell_m must be in \[0.01, 0.5\] m, got 5 m"),
        ('[stage]\nlanding_rule = "jump"\n', r"stage.landing_rule must be one of \['speed'"),
        ("[initiation]\nwindow_s = true\n", r"initiation.window_s must be a number"),
        ("[initiation]\nreplay_s = 40\n", r"replay_s must be in \[0, 30\] s, got 40 s"),
        ("not toml [", r"not valid TOML"),
    ],
)
def test_a_bad_file_is_refused_with_what_is_wrong(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        TrackerParameters.from_toml(text)
