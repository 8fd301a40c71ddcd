"""The landing detectors on their own: what ends a swing, when and where."""

from __future__ import annotations

import numpy as np
import pytest

from estimation.landing import (
    FootprintLandingDetector,
    LandingRule,
    SpeedLandingDetector,
    Swing,
    landing_detector,
)
from estimation.stage import StageParameters

RATE_HZ = 75.0
FORWARD = np.array([1.0, 0.0])


@pytest.mark.parametrize(
    ("rule", "kind"),
    [(LandingRule.SPEED, SpeedLandingDetector), (LandingRule.FOOTPRINT, FootprintLandingDetector)],
)
def test_the_rule_chooses_the_detector(rule: LandingRule, kind: type) -> None:
    assert isinstance(landing_detector(StageParameters(landing_rule=rule)), kind)


def test_the_seed_rule_calls_a_slow_swing_shorter_than_the_shortest_noise() -> None:
    detector = SpeedLandingDetector(StageParameters())
    swing = Swing("left", 0.0)
    positions = {"left": np.zeros(2), "right": np.array([0.3, 0.0])}
    t = 0.1  # 0.1 s after the lift-off, shorter than the shortest swing (0.2 s)
    detector.observe(t, positions, dict.fromkeys(("left", "right"), True), None)
    decision = detector.decide(swing, t, positions, {"left": 0.1, "right": 0.0}, 0.6, FORWARD)
    assert decision is not None and decision.noise and decision.landing is None


def test_the_seed_rule_lands_a_leg_when_its_speed_falls_below_v_min() -> None:
    detector = SpeedLandingDetector(StageParameters())
    swing = Swing("left", 0.0)
    measured = dict.fromkeys(("left", "right"), True)
    for k, speed in enumerate([2.0] * 30 + [0.3]):
        t = (k + 1) / RATE_HZ
        positions = {"left": np.array([min(t, 0.4) * 2.0, 0.1]), "right": np.array([0.5, -0.1])}
        detector.observe(t, positions, measured, None)
        decision = detector.decide(swing, t, positions, {"left": speed, "right": 0.0}, 0.6, FORWARD)
    assert decision is not None and decision.landing is not None
    assert decision.landing.time_s == pytest.approx(31 / RATE_HZ)
    assert decision.idle_time_s == pytest.approx(31 / RATE_HZ)


def test_the_footprint_rule_dates_the_landing_back_to_the_heel_strike() -> None:
    # A swing forward at 2 m/s that stops dead at x = 0.6 at t = 0.3 s; its measured centres
    # then stay put. The footprint is confirmed 65 ms later and dated back to 0.3 s.
    detector = FootprintLandingDetector(StageParameters(landing_rule=LandingRule.FOOTPRINT))
    swing = Swing("left", 0.0)
    measured = dict.fromkeys(("left", "right"), True)
    decision = None
    for k in range(1, 40):
        t = k / RATE_HZ
        x = min(2.0 * t, 0.6)
        positions = {"left": np.array([x, 0.1]), "right": np.array([0.0, -0.1])}
        observed: dict[str, np.ndarray | None] = {"left": positions["left"], "right": None}
        detector.observe(t, positions, measured, observed)
        decision = detector.decide(swing, t, positions, {"left": 2.0, "right": 0.0}, 0.6, FORWARD)
        if decision is not None:
            break
    assert decision is not None and decision.landing is not None
    assert decision.landing.time_s == pytest.approx(0.3, abs=1.5 / RATE_HZ)
    assert t - decision.landing.time_s == pytest.approx(0.065, abs=1.5 / RATE_HZ)
    np.testing.assert_allclose(decision.landing.position, [0.6, 0.1], atol=0.01)
