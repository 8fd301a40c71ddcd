"""The checks a sampled walker and its sensor share, wherever they are sampled or loaded."""

from __future__ import annotations

from biped.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG
from common.checks import check_in_range, check_integer
from robot.laser import PRESETS

__all__ = ["check_laser", "check_walker_and_laser"]

_SEED_MAX = 2**63 - 1


def check_walker_and_laser(
    *,
    height_m: float,
    mass_kg: float,
    stride_m: float,
    period_s: float,
    steps: int,
    noise_sigma_m: float,
    spec: str,
    seed: int,
) -> None:
    """Raise ``ValueError`` naming the first value out of its range.

    The ranges are those the models themselves accept (:class:`~biped.model.HumanModel`,
    :class:`~biped.gait.GaitParameters`, :meth:`~biped.walk.Walker.straight_plan`,
    :class:`~robot.laser.LaserSpec`), so a bad record is refused when it is read, not deep
    inside the run it starts.
    """
    check_in_range("height_m", height_m, *HEIGHT_RANGE_M, "m")
    check_in_range("mass_kg", mass_kg, *MASS_RANGE_KG, "kg")
    check_in_range("stride_m", stride_m, 0.0, 5.0, "m", open_low=True)
    check_in_range("period_s", period_s, 0.6, 3.0, "s")
    check_integer("steps", steps, 2, 200)
    check_laser(noise_sigma_m, spec, seed)


def check_laser(noise_sigma_m: float, spec: str, seed: int) -> None:
    """Raise ``ValueError`` naming a sensor value out of its range (noise, preset, seed)."""
    check_in_range("noise_sigma_m", noise_sigma_m, 0.0, 1.0, "m")
    if spec not in PRESETS:
        raise ValueError(
            f"spec must be a laser preset ({', '.join(sorted(PRESETS))}), got {spec!r}"
        )
    check_integer("seed", seed, 0, _SEED_MAX)
