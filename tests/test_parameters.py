"""Every parameter class refuses a bad value with a message naming it (the checks it shares)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest

from biped.swing import SwingSpec
from common.checks import check_integer, check_interval
from estimation.initiation import InitiationParameters
from estimation.legs import DetectorParameters
from estimation.stage import StageParameters
from robot.laser import Clutter, LaserSpec
from validation.compare.estimator import sample_trials
from validation.datasets.dataset import sample_parameters
from validation.run.scenario import Scenario

_SICK = LaserSpec.preset("sick-lms200-1deg")
_SWING = SwingSpec(step_from_m=1.0, step_to_m=2.0, swing_time_s=0.4, hip_travel_m=1.2)
_TRIAL = sample_trials(1, np.random.default_rng(0))[0]
_SAMPLE = sample_parameters(0, np.random.default_rng(0), spec="sick-lms200-1deg")

BAD: list[tuple[Callable[[], object], str]] = [
    (lambda: DetectorParameters(min_width_m=-0.01), r"min_width_m must be in \[0, 1\] m"),
    (lambda: DetectorParameters(radius_range_m=(0.06, 0.03)), "radius_range_m must be"),
    (lambda: DetectorParameters(max_range_m=0.0), r"max_range_m must be in \(0, 1000\]"),
    (lambda: StageParameters(history=2.5), r"history must be an integer in \[2, 100\]"),
    (lambda: StageParameters(stride_range_m=(0.2, math.inf)), "stride_range_m must be"),
    (lambda: StageParameters(landing_rule="speed"), "landing_rule must be a LandingRule"),
    (lambda: InitiationParameters(pair_distance_m=(0.5, 0.2)), "pair_distance_m must be"),
    (lambda: dataclasses.replace(_SICK, bias_m=math.nan), r"bias_m must be in \[-1, 1\]"),
    (lambda: dataclasses.replace(_SICK, range_max_m=math.inf), "range_max_m must be"),
    (lambda: dataclasses.replace(_SICK, noise_sigma_m=math.inf), "noise_sigma_m must be"),
    (lambda: Scenario(noise_sigma_m=math.nan), "noise_sigma_m must be in"),
    (lambda: dataclasses.replace(_SWING, intervals=30.0), r"intervals must be an integer"),
    (lambda: Clutter(circles=np.array([[1.0, 0.0]])), r"circles must have shape \(n, 3\)"),
    (lambda: Clutter(circles=np.array([[1.0, 0.0, -0.1]])), "circle radii must be > 0"),
    (lambda: Clutter(segments=np.full((1, 2, 2), np.nan)), "segments must be finite"),
    (lambda: dataclasses.replace(_TRIAL, spec="lms999"), "spec must be a laser preset"),
    (lambda: dataclasses.replace(_TRIAL, height_m=3.0), r"height_m must be in \[1.2, 2.2\]"),
    (lambda: dataclasses.replace(_SAMPLE, robot="flying"), "robot must be one of static"),
    (lambda: dataclasses.replace(_SAMPLE, seed=-1), "seed must be an integer"),
    (lambda: sample_trials(0, np.random.default_rng(0)), r"trials must be an integer in \[1, "),
]


@pytest.mark.parametrize(("build", "message"), BAD)
def test_a_bad_value_is_refused_by_name(build: Callable[[], object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        build()


def test_the_shared_checks_name_the_value_and_the_valid_range() -> None:
    with pytest.raises(ValueError, match=r"^n must be an integer in \[0, 3\], got True$"):
        check_integer("n", True, 0, 3)
    check_integer("n", np.int64(2), 0, 3)  # numpy integers are integers
    with pytest.raises(ValueError, match=r"^r must be \(low, high\) with 0 < low < high <= 5 m"):
        check_interval("r", (0.0, 1.0), 0.0, 5.0, "m", open_low=True)
    check_interval("r", (0.1, 5.0), 0.0, 5.0, "m", open_low=True)
