"""Gait parameters, the seed's four-stage walking model, and gait events with their labels.

Terms, as biomechanics uses them and as pedlab uses them everywhere:

- a **step** is heel strike of one foot to heel strike of the other; its length is the distance
  between the two heels along the walking direction;
- a **stride** (one **cycle**, period T) is two steps: heel strike to the next heel strike of the
  same foot, so stride length = 2 × step length;
- **stance** (foot on the floor) ≈ 60 % of the cycle, **swing** ≈ 40 %, **double support**
  (both feet down) twice ≈ 10 %; single support of one leg is the swing of the other.

The seed (Nakao, Wada, Yano, §2.1) cuts a cycle into four equal Stages and has no double
support: Stage 1 = the right leg swings from behind to beside the left (accelerating), Stage 2
= it passes and lands (decelerating), Stages 3 and 4 = the same for the left leg. Its d in
eq. 13, which it calls the "stride", is the distance the idling foot travels in one swing: a
foot swinging from behind the stance foot to ahead of it travels two step lengths, so the
seed's d is the biomechanical stride length. :class:`GaitParameters` follows that reading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from typing import Literal

import numpy as np

from common.checks import check_in_range

__all__ = [
    "SIDES",
    "SIDE_PAIRS",
    "AccelerationForm",
    "GaitEvent",
    "GaitParameters",
    "Side",
    "Stage",
    "other",
    "seed_acceleration_magnitude",
    "seed_idling_acceleration",
    "seed_idling_speed",
    "seed_stage",
    "stage_labels",
]

Side = Literal["left", "right"]
"""A leg or a foot, the walker's own left or right."""

SIDES: tuple[str, str] = ("left", "right")
"""Both sides, left first (the order of every per-leg table)."""

SIDE_PAIRS: tuple[tuple[str, str], tuple[str, str]] = (("left", "right"), ("right", "left"))
"""Each side with the other one."""


def other(side: str) -> str:
    """The other side: ``other("left") == "right"``."""
    return "right" if side == "left" else "left"


WALK_RATIO_M_PER_STEPS_PER_MIN = 0.0068
"""Step length over cadence for an adult of 1.75 m [m/(steps/min)]: nearly constant over
comfortable speeds (Sekiya & Nagasaki 1998: 0.0064 ± 0.0006 in men; 0.0068 gives the step of
0.41-0.45 H that DESIGN.md asks at 1.3 m/s)."""

COMFORTABLE_SPEED_MPS = 1.3
"""Comfortable adult walking speed [m/s] (DESIGN.md; Bohannon 1997: 1.3-1.4 m/s)."""


class Stage(IntEnum):
    """Gait stage labels: the seed's four Stages, and double support, which the seed lacks."""

    DOUBLE_SUPPORT = 0
    RIGHT_SWING_ACCELERATING = 1
    RIGHT_SWING_DECELERATING = 2
    LEFT_SWING_ACCELERATING = 3
    LEFT_SWING_DECELERATING = 4


@dataclass(frozen=True)
class GaitParameters:
    """A steady walk.

    Attributes:
        stride_m: Stride length, two steps, heel to heel of the same foot [m], in (0, 5]; a
            stride too long for the legs is refused by the swing OCP (GaitInfeasible).
        period_s: Gait cycle T, one stride [s], in [0.6, 3.0].
        step_width_m: Lateral distance between the two feet's centre lines [m], in [0, 0.4].
        double_support_fraction: Fraction of the cycle with both feet down, both double support
            phases together [-], in [0, 0.45]. Normative: 0.2.
    """

    stride_m: float
    period_s: float
    step_width_m: float = 0.1
    double_support_fraction: float = 0.2

    def __post_init__(self) -> None:
        check_in_range("stride_m", self.stride_m, 0.0, 5.0, "m", open_low=True)
        check_in_range("period_s", self.period_s, 0.6, 3.0, "s")
        check_in_range("step_width_m", self.step_width_m, 0.0, 0.4, "m")
        check_in_range("double_support_fraction", self.double_support_fraction, 0.0, 0.45)

    @classmethod
    def normal(cls, height_m: float = 1.75, speed_mps: float | None = None) -> GaitParameters:
        """A believable adult walk for a height and speed, from normative relations.

        The walk ratio r = step length / cadence is nearly constant across comfortable speeds
        (Sekiya & Nagasaki 1998); scaled with height squared, so that the step is a fixed
        fraction of height at a given speed. With speed v = step × cadence / 60,
        cadence = sqrt(60 v / r) and step = r × cadence. At 1.75 m and 1.3 m/s: 107 steps/min,
        step 0.73 m (0.42 H), period 1.12 s. Step width 0.055 H; double support 20 %.

        Args:
            height_m: Standing height [m], in [1.2, 2.2].
            speed_mps: Walking speed [m/s], in [0.3, 2.2]; default the comfortable 1.3 m/s.
        """
        speed = COMFORTABLE_SPEED_MPS if speed_mps is None else speed_mps
        if not (1.2 <= height_m <= 2.2):
            raise ValueError(f"height_m must be in [1.2, 2.2], got {height_m!r}")
        if not (0.3 <= speed <= 2.2):
            raise ValueError(f"speed_mps must be in [0.3, 2.2], got {speed!r}")
        ratio = WALK_RATIO_M_PER_STEPS_PER_MIN * (height_m / 1.75) ** 2
        cadence = math.sqrt(60.0 * speed / ratio)
        step = ratio * cadence
        if not (0.6 <= 120.0 / cadence <= 3.0):
            raise ValueError(
                f"no normative walk for height {height_m:g} m at {speed:g} m/s: its period "
                f"{120.0 / cadence:.2f} s is outside [0.6, 3] s; choose a slower speed"
            )
        return cls(
            stride_m=2.0 * step,
            period_s=120.0 / cadence,
            step_width_m=0.055 * height_m,
            double_support_fraction=0.2,
        )

    @classmethod
    def from_step(cls, step_length_m: float, period_s: float, **kwargs: float) -> GaitParameters:
        """Parameters from a step length (heel to opposite heel, in (0, 2.5] m) and a period [s]."""
        check_in_range("step_length_m", step_length_m, 0.0, 2.5, "m", open_low=True)
        return cls(stride_m=2.0 * step_length_m, period_s=period_s, **kwargs)

    @property
    def step_length_m(self) -> float:
        """Step length, half a stride [m]."""
        return self.stride_m / 2.0

    @property
    def speed_mps(self) -> float:
        """Walking speed, stride over period [m/s]."""
        return self.stride_m / self.period_s

    @property
    def cadence_steps_per_min(self) -> float:
        """Steps per minute [1/min]."""
        return 120.0 / self.period_s

    @property
    def swing_time_s(self) -> float:
        """One foot's swing, the other's single support: T (1 - DS) / 2 [s]."""
        return self.period_s * (1.0 - self.double_support_fraction) / 2.0

    @property
    def double_support_time_s(self) -> float:
        """One double-support phase: T DS / 2 [s]."""
        return self.period_s * self.double_support_fraction / 2.0

    @property
    def stance_fraction(self) -> float:
        """Fraction of the cycle a foot is down: (1 + DS) / 2 [-]."""
        return (1.0 + self.double_support_fraction) / 2.0


# --- The seed's walking model (eqs. 1-4, 9-13) ----------------------------------------------


class AccelerationForm(IntEnum):
    """Which A_ave (the idling foot's acceleration magnitude) to use."""

    SEED = 1
    """Eq. 13 as the seed writes it: A = 2d / T_i² = 8d / T²."""
    CONSISTENT = 2
    """The kinematically consistent form: A = 4d / T_i² = 16d / T²."""


def seed_acceleration_magnitude(
    stride_m: float, swing_time_s: float, form: AccelerationForm = AccelerationForm.SEED
) -> float:
    """The idling foot's acceleration magnitude A_ave [m/s²] (seed eq. 13).

    The seed writes A_ave = 2d / T_i² with T_i = T/2, the time the leg idles. But its own model
    (eqs. 1-4) accelerates for T_i/2 and decelerates for T_i/2, a triangular speed profile that
    covers A T_i² / 4: with A = 2d / T_i² the foot moves only d/2 in a swing. A foot that
    travels the stride d needs A = 4d / T_i² (:attr:`AccelerationForm.CONSISTENT`).

    Args:
        stride_m: d, the distance the idling foot travels in one swing [m].
        swing_time_s: T_i, the idling time [s] (T/2 in the seed's model).
        form: The seed's formula as written, or the consistent one.
    """
    if swing_time_s <= 0.0:
        raise ValueError(f"swing_time_s must be > 0, got {swing_time_s!r}")
    factor = 2.0 if form == AccelerationForm.SEED else 4.0
    return factor * stride_m / swing_time_s**2


def _cycle_phase(t_s: np.ndarray | float, period_s: float, t0_s: float) -> np.ndarray:
    """Fraction of the cycle since the last start of Stage 1, in [0, 1)."""
    return np.mod((np.asarray(t_s, dtype=float) - t0_s) / period_s, 1.0)


def seed_stage(t_s: np.ndarray | float, period_s: float, t0_s: float = 0.0) -> np.ndarray:
    """The seed's Stage (1-4) at times t: four equal quarters of the cycle from t0 (eqs. 1-4).

    Stage 1 starts at t0 = Tn, when the right leg leaves the floor.
    """
    return (np.floor(_cycle_phase(t_s, period_s, t0_s) * 4.0).astype(int) % 4) + 1


def seed_idling_acceleration(
    t_s: np.ndarray | float,
    period_s: float,
    stride_m: float,
    form: AccelerationForm = AccelerationForm.SEED,
    t0_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Signed acceleration along the walking direction of (right, left) foot [m/s²], eqs. 1-4.

    Eqs. 9-12 are garbled in the seed (``a_lx``, ``a_ry``); read here as: the idling leg's
    acceleration is +A_ave along its velocity in its first quarter and -A_ave in its second,
    the supporting leg's is 0.
    """
    amplitude = seed_acceleration_magnitude(stride_m, period_s / 2.0, form)
    stage = seed_stage(t_s, period_s, t0_s)
    sign = np.where(np.isin(stage, (1, 3)), 1.0, -1.0)
    right = np.where(np.isin(stage, (1, 2)), sign * amplitude, 0.0)
    left = np.where(np.isin(stage, (3, 4)), sign * amplitude, 0.0)
    return right, left


def seed_idling_speed(
    t_s: np.ndarray | float,
    period_s: float,
    stride_m: float,
    form: AccelerationForm = AccelerationForm.SEED,
    t0_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Speed of (right, left) foot [m/s] in the seed's model: a triangle over each swing.

    v rises as A (t - Tn) in Stage 1 to v_st1 = A T/4 and falls back to 0 by the end of Stage
    2 (eqs. 1-2); the same for the left leg in Stages 3-4.
    """
    amplitude = seed_acceleration_magnitude(stride_m, period_s / 2.0, form)
    phase = _cycle_phase(t_s, period_s, t0_s)
    quarter = period_s / 4.0

    def triangle(local_phase: np.ndarray) -> np.ndarray:
        time_in_swing = local_phase * period_s
        rising = amplitude * time_in_swing
        falling = amplitude * (2.0 * quarter - time_in_swing)
        return np.where(local_phase < 0.25, rising, np.where(local_phase < 0.5, falling, 0.0))

    return triangle(phase), triangle(np.mod(phase - 0.5, 1.0))


# --- Gait events ------------------------------------------------------------------------


@dataclass(frozen=True)
class GaitEvent:
    """One gait event of one foot.

    Attributes:
        time_s: When it happens [s].
        side: ``"left"`` or ``"right"``.
        kind: ``"toe_off"``, ``"mid_swing"`` (the swing ankle passes the stance ankle) or
            ``"heel_strike"``.
    """

    time_s: float
    side: str
    kind: str

    def __post_init__(self) -> None:
        if self.side not in SIDES:
            raise ValueError(f"side must be 'left' or 'right', got {self.side!r}")
        if self.kind not in ("toe_off", "mid_swing", "heel_strike"):
            raise ValueError(
                f"kind must be 'toe_off', 'mid_swing' or 'heel_strike', got {self.kind!r}"
            )


def stage_labels(t_s: np.ndarray, events: list[GaitEvent]) -> tuple[np.ndarray, np.ndarray]:
    """True stage and the seed's stage at each time, from gait events.

    Single support is labelled by the swinging side and whether its ankle has passed the stance
    ankle: right toe-off → mid-swing = 1, mid-swing → heel strike = 2, left = 3 and 4. Double
    support is :attr:`Stage.DOUBLE_SUPPORT` (0) in the true labels; the seed's model has no
    double support, so its label there is the Stage that follows (a landing of the right foot
    starts Stage 3 in the seed's timeline). Times before the first event are double support
    (standing) and seed Stage 1.

    Returns:
        ``(stage, seed_stage)``, integer arrays shaped like ``t_s``.
    """
    t_s = np.asarray(t_s, dtype=float)
    ordered = sorted(events, key=lambda e: e.time_s)
    stage = np.zeros(t_s.shape, dtype=int)
    current = int(Stage.DOUBLE_SUPPORT)
    upcoming = int(Stage.RIGHT_SWING_ACCELERATING)
    boundaries = [(e.time_s, e) for e in ordered]
    seed = np.full(t_s.shape, upcoming, dtype=int)
    index = 0
    for k, time in enumerate(t_s):
        while index < len(boundaries) and boundaries[index][0] <= time:
            event = boundaries[index][1]
            first = 1 if event.side == "right" else 3
            if event.kind == "toe_off":
                current = first
            elif event.kind == "mid_swing":
                current = first + 1
            else:
                current = int(Stage.DOUBLE_SUPPORT)
                upcoming = 3 if event.side == "right" else 1
            index += 1
        stage[k] = current
        seed[k] = current if current != Stage.DOUBLE_SUPPORT else upcoming
    return stage, seed
