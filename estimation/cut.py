"""What the laser sees of a leg: the measured centre's offset from the ankle, by gait phase.

The scan plane cuts a leg at one height, and the detector's centre (the mean of the leg's
returns moved back along the bearing by its radius, :func:`~estimation.legs.detect_legs`) is
the centre of what the sensor sees of that cut — not the ankle, which is what a gait
parameter or a foot placement is about. Through the stride the plane passes from the foot to
the lower shank and back: at the heel strike it cuts the dorsiflexed forefoot (the centre
runs up to 15 cm ahead of the ankle for ~80 ms), in terminal stance the heel rises and the
plane cuts the shank behind the ankle, and in swing the plantarflexed foot trails and then
leads. A :class:`CutModel` holds that offset — along the walk and across it (outward
positive, so one table serves both legs) — with its robust spread, in bins of each leg's own
stance fraction (heel strike → toe-off) and swing fraction (toe-off → heel strike), at
several laser heights (interpolated linearly between them). It is learned from the simulator,
which knows both the ankle and the scans (``pedlab learn cut-model``,
:func:`validation.compare.cut.learn_cut_model`); the shipped table is
``estimation/data/cut_model.json``.

In the simulator the offset hardly depends on the walker's size (heights 1.55-1.95 m and
speeds 1.0-1.5 m/s fall on one curve within its spread, ``pedlab learn cut-model``'s figure),
so the table is in metres, not in fractions of the height. It is learned with the robot ahead
of the walker, facing it (the seed's encounter): from the side the sensor sees another face
of the cut.

:meth:`estimation.person.PedestrianEstimate.ankles` measures the ankles through it: the leg's
phase from the tracker's stage (time since its lift-off over T_i, or since its landing over
the stance time T − T_i), its walking direction from the body's velocity, and the ankle =
leg centre − the offset at that phase. The Kalman filter itself keeps the measured centre as
its state (what the scans measure; the seed's filter as written), and the ankle is its image
through the table — the same estimate as a filter on the ankle with z − offset(φ) as its
measurement while the phase is known, without retuning the gates, stages and landings
learned on the centres.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING

import numpy as np

from common.checks import check_in_range

if TYPE_CHECKING:  # the stage machine's landing detectors read this module
    from estimation.stage import StageState

__all__ = ["MIN_WALKING_SPEED_MPS", "CutModel", "CutOffset", "ankle_from_centre", "phase_of"]

MIN_WALKING_SPEED_MPS = 0.2
"""Below this body speed the walking direction is unknown, and the ankle is the centre [m/s]."""


@dataclass(frozen=True)
class CutOffset:
    """The measured centre's offset from the ankle at one phase.

    Attributes:
        along_m: Along the walking direction (ahead positive) [m].
        across_m: Across it, outward (away from the other leg) positive [m].
        along_sd_m: Robust standard deviation of ``along_m`` [m].
        across_sd_m: Robust standard deviation of ``across_m`` [m].
    """

    along_m: float
    across_m: float
    along_sd_m: float
    across_sd_m: float


@dataclass(frozen=True)
class CutModel:
    """The measured leg centre's offset from the ankle by phase and laser height.

    Attributes:
        laser_heights_m: The scan plane heights learned, increasing [m].
        bins: Bins per phase (stance and swing each cut into ``bins`` equal fractions).
        stance: Offsets in stance, shape (heights, bins, 4): along, across, their SDs [m].
        swing: Offsets in swing, the same shape [m].
        source: How it was learned (walkers, scans, laser, pedlab version).
    """

    laser_heights_m: tuple[float, ...]
    bins: int
    stance: np.ndarray
    swing: np.ndarray
    source: str = ""

    def __post_init__(self) -> None:
        heights = np.asarray(self.laser_heights_m, dtype=float)
        if len(heights) == 0 or np.any(np.diff(heights) <= 0):
            raise ValueError(f"laser heights must increase, got {list(self.laser_heights_m)}")
        shape = (len(heights), self.bins, 4)
        for name in ("stance", "swing"):
            table = getattr(self, name)
            if table.shape != shape or not np.all(np.isfinite(table)):
                raise ValueError(f"the {name} table must be finite with shape {shape}")
            table.setflags(write=False)

    @classmethod
    def load(cls) -> CutModel:
        """The shipped table (``estimation/data/cut_model.json``; read once)."""
        return _shipped()

    def offset(self, stance: bool, fraction: float, laser_height_m: float = 0.1) -> CutOffset:
        """The offset at a leg's phase.

        Args:
            stance: The leg supports (heel strike → toe-off); else it swings.
            fraction: How far through that phase, clipped to [0, 1].
            laser_height_m: The scan plane's height, within :attr:`laser_heights_m` [m].

        Raises:
            ValueError: For a laser height outside the learned ones (extrapolating the cut
                of a leg to other heights would be a guess).
        """
        low, high = self.laser_heights_m[0], self.laser_heights_m[-1]
        check_in_range("laser height", laser_height_m, low, high, "m")
        table = self.stance if stance else self.swing
        # Bin centres at (k + 1/2) / bins; linear between them, flat beyond the end ones.
        x = min(max(fraction, 0.0), 1.0) * self.bins - 0.5
        k0 = min(max(math.floor(x), 0), self.bins - 1)
        k1 = min(k0 + 1, self.bins - 1)
        w = min(max(x - k0, 0.0), 1.0)
        heights = self.laser_heights_m
        j0 = max(0, min(int(np.searchsorted(heights, laser_height_m)) - 1, len(heights) - 1))
        j1 = min(j0 + 1, len(heights) - 1)
        v = (laser_height_m - heights[j0]) / (heights[j1] - heights[j0]) if j1 != j0 else 0.0
        value = (1 - v) * ((1 - w) * table[j0, k0] + w * table[j0, k1]) + v * (
            (1 - w) * table[j1, k0] + w * table[j1, k1]
        )
        return CutOffset(*(float(x) for x in value))

    def to_json(self) -> str:
        """The table as JSON (what :meth:`from_json` reads)."""
        return json.dumps(
            {
                "source": self.source,
                "laser_heights_m": list(self.laser_heights_m),
                "bins": self.bins,
                "columns": ["along_m", "across_m", "along_sd_m", "across_sd_m"],
                "stance": np.round(self.stance, 5).tolist(),
                "swing": np.round(self.swing, 5).tolist(),
            },
            indent=1,
        )

    @classmethod
    def from_json(cls, text: str) -> CutModel:
        """Read :meth:`to_json`'s text.

        Raises:
            ValueError: If it is not such a table.
        """
        try:
            data = json.loads(text)
            return cls(
                tuple(float(h) for h in data["laser_heights_m"]),
                int(data["bins"]),
                np.asarray(data["stance"], dtype=float),
                np.asarray(data["swing"], dtype=float),
                str(data.get("source", "")),
            )
        except (KeyError, TypeError, json.JSONDecodeError) as err:
            raise ValueError(f"not a cut model table: {err}") from err


@cache
def _shipped() -> CutModel:
    text = resources.files("estimation").joinpath("data/cut_model.json").read_text("utf-8")
    return CutModel.from_json(text)


def phase_of(stage: StageState, side: str, time_s: float) -> tuple[bool, float] | None:
    """A leg's phase from the tracker's stage: (stance?, fraction through it), or ``None``.

    The idling leg swings since its lift-off, through T_i; a standing leg stands since its
    landing, through the stance time T − T_i. The leg that did not land last landed about half
    a cycle before the one that did (it is in its late stance, or in double support before its
    lift-off). ``None`` before the first landing: no phase to tell.
    """
    if stage.idling == side and stage.liftoff_s is not None:
        return False, (time_s - stage.liftoff_s) / stage.idle_time_s
    landing = stage.last_landing
    if landing is None:
        return None
    stance_s = max(stage.cycle_s - stage.idle_time_s, 1e-3)
    landed = landing.time_s if landing.side == side else landing.time_s - stage.cycle_s / 2
    return True, (time_s - landed) / stance_s


def ankle_from_centre(
    centre: np.ndarray,
    side: str,
    phase: tuple[bool, float] | None,
    velocity: np.ndarray,
    model: CutModel,
    laser_height_m: float = 0.1,
) -> np.ndarray:
    """The ankle (x, y) under a measured leg centre: the centre less the offset at its phase.

    Args:
        centre: The leg's centre estimate [m].
        side: ``"left"`` or ``"right"`` (which way is outward).
        phase: From :func:`phase_of`; ``None`` gives the centre back.
        velocity: The body's velocity, whose direction is the walk's [m/s]; slower than
            :data:`MIN_WALKING_SPEED_MPS`, the centre is given back.
        model: The table.
        laser_height_m: The scan plane's height [m].
    """
    speed = float(np.hypot(*velocity))
    if phase is None or speed < MIN_WALKING_SPEED_MPS:
        return np.asarray(centre, dtype=float).copy()
    ahead = np.asarray(velocity, dtype=float) / speed
    left = np.array([-ahead[1], ahead[0]])
    outward = left if side == "left" else -left
    offset = model.offset(phase[0], phase[1], laser_height_m)
    return np.asarray(centre, dtype=float) - offset.along_m * ahead - offset.across_m * outward
