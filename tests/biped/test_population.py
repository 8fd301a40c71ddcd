"""The walker populations: their distributions, their draw order, their errors."""

from __future__ import annotations

import numpy as np
import pytest

from biped.population import POPULATIONS, ClippedNormal, Population, Uniform


def _bodies(name: str, count: int = 4000) -> np.ndarray:
    rng = np.random.default_rng(7)
    return np.array([POPULATIONS[name].draw(rng) for _ in range(count)])


def test_report_population_is_uniform_in_its_ranges() -> None:
    bodies = _bodies("report")
    height, mass, speed = bodies.T
    assert height.min() >= 1.55 and height.max() <= 1.95
    assert height.mean() == pytest.approx(1.75, abs=0.01)
    assert speed.mean() == pytest.approx(1.2, abs=0.01)
    bmi = mass / height**2
    assert bmi.min() >= 19.0 and bmi.max() <= 27.0
    assert bmi.mean() == pytest.approx(23.0, abs=0.15)


def test_dataset_population_is_the_clipped_normal_adults() -> None:
    height, mass, speed = _bodies("dataset").T
    assert height.mean() == pytest.approx(1.72, abs=0.005)
    assert height.std() == pytest.approx(0.09, abs=0.005)
    assert speed.std() == pytest.approx(0.15, abs=0.008)
    assert speed.min() >= 0.8 and speed.max() <= 1.7
    assert mass.min() >= 35.0 and mass.max() <= 140.0


def test_encounter_population_scales_its_bmi() -> None:
    height, mass, _ = _bodies("encounter").T
    bmi = mass / height**2
    assert bmi.min() >= 22.0 * 0.85 - 1e-9 and bmi.max() <= 22.0 * 1.2 + 1e-9


def test_draw_order_is_the_presets() -> None:
    """Dataset draws the mass before the speed, report after: the same values, another order."""
    for name, order in (("dataset", "hms"), ("report", "hsm")):
        population = POPULATIONS[name]
        body = population.draw(np.random.default_rng(3))
        rng = np.random.default_rng(3)
        height = population.height(rng)
        if order == "hms":
            mass, speed = population.mass(rng, height), population.speed(rng)
        else:
            speed = population.speed(rng)
            mass = population.mass(rng, height)
        assert body == (height, mass, speed)


def test_same_seed_same_bodies() -> None:
    assert np.array_equal(_bodies("dataset", 50), _bodies("dataset", 50))


def test_bad_populations_are_refused() -> None:
    with pytest.raises(ValueError, match="population must be one of report, dataset"):
        Population.preset("crowd")
    with pytest.raises(ValueError, match="high"):
        Uniform(2.0, 1.0)
    with pytest.raises(ValueError, match="sd"):
        ClippedNormal(1.7, -0.1, 1.5, 2.0)
    with pytest.raises(ValueError, match="height high"):
        Population(Uniform(1.5, 3.5), Uniform(1.0, 1.5), Uniform(19.0, 27.0))
