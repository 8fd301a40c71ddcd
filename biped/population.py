"""Who walks: the distributions walkers' heights, masses and speeds are drawn from.

One sampler for every place that draws walkers. Its presets are the populations the lab uses:
``report`` (the estimator report), ``dataset`` (gait datasets) and ``encounter`` (sampled
encounters). Each preset draws in its own fixed order from the generator it is given, so a
seed gives the same walkers as it always has.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from common.checks import check_in_range

__all__ = ["POPULATIONS", "Body", "ClippedNormal", "Population", "Uniform"]


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high]."""

    low: float
    high: float

    def __post_init__(self) -> None:
        check_in_range("high", self.high, self.low, 1e6)

    def draw(self, rng: np.random.Generator) -> float:
        """One value."""
        return float(rng.uniform(self.low, self.high))


@dataclass(frozen=True)
class ClippedNormal:
    """Normal (mean, sd), clipped to [low, high]."""

    mean: float
    sd: float
    low: float
    high: float

    def __post_init__(self) -> None:
        check_in_range("sd", self.sd, 0.0, 1e6)
        check_in_range("high", self.high, self.low, 1e6)

    def draw(self, rng: np.random.Generator) -> float:
        """One value."""
        return float(np.clip(rng.normal(self.mean, self.sd), self.low, self.high))


class Body(NamedTuple):
    """One walker: height [m], mass [kg] and walking speed [m/s]."""

    height_m: float
    mass_kg: float
    speed_mps: float


@dataclass(frozen=True)
class Population:
    """A population of walkers.

    Attributes:
        height_m: Heights [m].
        speed_mps: Walking speeds [m/s].
        bmi: The body-mass index is ``bmi_scale`` times a draw of this [kg/m²].
        bmi_scale: See ``bmi``.
        mass_limits_kg: Masses are clipped to this range [kg].
        mass_before_speed: Whether :meth:`draw` draws the mass before the speed.
    """

    height_m: Uniform | ClippedNormal
    speed_mps: Uniform | ClippedNormal
    bmi: Uniform
    bmi_scale: float = 1.0
    mass_limits_kg: tuple[float, float] = (30.0, 150.0)
    mass_before_speed: bool = False

    def __post_init__(self) -> None:
        check_in_range("height low", self.height_m.low, 0.5, 2.5, "m")
        check_in_range("height high", self.height_m.high, 0.5, 2.5, "m")
        check_in_range("speed low", self.speed_mps.low, 0.0, 5.0, "m/s", open_low=True)
        check_in_range("speed high", self.speed_mps.high, 0.0, 5.0, "m/s", open_low=True)
        check_in_range("bmi_scale", self.bmi_scale, 0.0, 100.0, open_low=True)
        low, high = self.mass_limits_kg
        check_in_range("mass low", low, 10.0, 300.0, "kg")
        check_in_range("mass high", high, low, 300.0, "kg")

    def height(self, rng: np.random.Generator) -> float:
        """A height [m]."""
        return self.height_m.draw(rng)

    def speed(self, rng: np.random.Generator) -> float:
        """A walking speed [m/s]."""
        return self.speed_mps.draw(rng)

    def mass(self, rng: np.random.Generator, height_m: float) -> float:
        """A mass [kg] for a walker of ``height_m``."""
        low, high = self.mass_limits_kg
        return float(np.clip(self.bmi_scale * height_m**2 * self.bmi.draw(rng), low, high))

    def draw(self, rng: np.random.Generator) -> Body:
        """One walker: height, then speed and mass (mass first if ``mass_before_speed``)."""
        height = self.height(rng)
        if self.mass_before_speed:
            mass = self.mass(rng, height)
            return Body(height, mass, self.speed(rng))
        speed = self.speed(rng)
        return Body(height, self.mass(rng, height), speed)

    @classmethod
    def preset(cls, name: str) -> Population:
        """A named population (:data:`POPULATIONS`)."""
        try:
            return POPULATIONS[name]
        except KeyError:
            raise ValueError(
                f"population must be one of {', '.join(POPULATIONS)}, got {name!r}"
            ) from None


POPULATIONS: dict[str, Population] = {
    # Adults across the usual range at comfortable speeds, BMI 19-27.
    "report": Population(Uniform(1.55, 1.95), Uniform(0.9, 1.5), Uniform(19.0, 27.0)),
    # Adult heights N(1.72, 0.09) m and speeds N(1.25, 0.15) m/s, BMI 19-28.
    "dataset": Population(
        ClippedNormal(1.72, 0.09, 1.5, 2.0),
        ClippedNormal(1.25, 0.15, 0.8, 1.7),
        Uniform(19.0, 28.0),
        mass_limits_kg=(35.0, 140.0),
        mass_before_speed=True,
    ),
    # The encounters' pedestrians: BMI 22 × (0.85-1.2); sample_scenario draws the mass after
    # the stride, compliance, noise and side preference.
    "encounter": Population(
        Uniform(1.55, 1.90), Uniform(1.0, 1.5), Uniform(0.85, 1.2), bmi_scale=22.0
    ),
}
"""The lab's populations by name."""
