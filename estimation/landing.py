"""Landing detection: when the idling leg's swing ends — the seed's t_avo.

The stage machine (:class:`~estimation.stage.StageEstimator`) decides when a swing starts (a
lift-off) and numbers the stages; a landing detector decides, scan by scan, whether the
current swing has ended, when and where. Two rules, each its own detector with its own memory
of the legs:

- :class:`SpeedLandingDetector`, the seed's rule (§3.4, :attr:`LandingRule.SPEED`): the idling
  leg's filtered speed falls below v_min (and stays there for
  :attr:`~estimation.stage.StageParameters.slow_scans` scans, dated to the first), or its
  filtered position stands still (within :attr:`~estimation.stage.StageParameters.still_m`
  over the last :attr:`~estimation.stage.StageParameters.still_scans` measured scans, as the
  seed reads a landing off its Fig. 9), whichever comes first;
- :class:`FootprintLandingDetector` (:attr:`LandingRule.FOOTPRINT`): the idling leg's measured
  centres settle into a footprint, and the landing is dated back to the heel strike.

The seed's rule trips on the 0.1 m section's centroid, which pauses mid-swing as the cut passes
from foot to shank and overshoots at the heel strike (the laser sees the front of a dorsiflexed
foot), so the filtered speed both dips before and stays high after the real landing. The
footprint rule finds more of the heel strikes, and more of its landings are real; its price is
its wait: it reports a landing after the foot has settled, after the walker has chosen its
next step at the toe-off, and the voluntary guidance needs the landing before that. So the
seed's rule is the default (the README's estimator report and evaluation give the figures).

Either way a leg hidden all its swing lands when the longest plausible swing has passed. A
detector answers with a :class:`LandingDecision`: a landing (with the swing's idle time when
it may be learned), or that the "swing" was noise on a standing leg, or nothing yet.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Protocol

import numpy as np

from biped.gait import SIDES

if TYPE_CHECKING:
    from estimation.stage import StageParameters

__all__ = [
    "FootprintLandingDetector",
    "Landing",
    "LandingDecision",
    "LandingDetector",
    "LandingRule",
    "SpeedLandingDetector",
    "Swing",
    "landing_detector",
]

UNSEEN_LIFTOFF_S = 0.05
"""A leg not measured this long (or 1.5 scans) after its lift-off may have swung unseen [s]."""
OBSERVATIONS_KEPT_S = 0.5
"""Measured centres are kept for the longest swing and this long more [s]."""


class LandingRule(Enum):
    """How a landing is recognised."""

    SPEED = "speed"
    """The seed's rule: the idling leg's filtered speed falls below v_min (for
    :attr:`StageParameters.slow_scans` scans), or its filtered position stands still."""
    FOOTPRINT = "footprint"
    """The idling leg's measured centres stay within :attr:`StageParameters.footprint_m`
    of their mean for :attr:`StageParameters.footprint_s`: dated back to the first of its
    measurements, before those, that was not behind the footprint."""


@dataclass(frozen=True)
class Landing:
    """A detected landing of the idling leg (the seed's avoidance starting point t_avo).

    Attributes:
        time_s: When the leg landed: the start of its footprint (footprint rule) or when its
            speed fell below v_min (the seed's rule) [s]. It may be earlier than the scan that
            reports it.
        side: Which leg landed.
        position: Where (x, y) [m].
    """

    time_s: float
    side: str
    position: np.ndarray


@dataclass(frozen=True)
class Swing:
    """The swing a detector judges: which leg idles, since when."""

    side: str
    liftoff_s: float


@dataclass(frozen=True)
class LandingDecision:
    """A detector's answer at one scan (``None`` instead: the swing goes on).

    Attributes:
        landing: The landing; ``None`` with ``noise``.
        idle_time_s: The swing's idle time to learn T_i from, ``None`` when it is not to be
            learned (out of the plausible range, or forced by the longest swing).
        noise: The "swing" was noise on a standing leg: no landing, the leg supports again.
    """

    landing: Landing | None
    idle_time_s: float | None = None
    noise: bool = False


class LandingDetector(Protocol):
    """What the stage machine asks of a landing detector, scan by scan."""

    def observe(
        self,
        time_s: float,
        positions: dict[str, np.ndarray],
        measured: dict[str, bool],
        observed: dict[str, np.ndarray | None] | None,
    ) -> None:
        """Take this scan's legs: filtered positions, which were measured, measured centres."""

    def decide(
        self,
        swing: Swing,
        time_s: float,
        positions: dict[str, np.ndarray],
        speed: dict[str, float],
        v_min: float,
        direction: np.ndarray,
    ) -> LandingDecision | None:
        """Whether the swing ended at this scan (``None``: it goes on)."""

    def restart(self) -> None:
        """A swing began or ended."""

    def swap_sides(self) -> None:
        """Rename left and right."""

    def settling(self, swing: Swing | None, time_s: float) -> bool:
        """Whether the idling leg is settling (its acceleration input stops)."""


class SpeedLandingDetector:
    """The seed's speed rule (module docstring).

    Args:
        parameters: The stage parameters it reads (v_min is passed per scan).
    """

    def __init__(self, parameters: StageParameters) -> None:
        self.parameters = parameters
        self._recent: dict[str, deque[tuple[float, np.ndarray]]] = {
            side: deque(maxlen=parameters.still_scans) for side in SIDES
        }
        self._slow_since: float | None = None
        self._slow_at: np.ndarray | None = None
        self._slow_scans = 0

    def observe(
        self,
        time_s: float,
        positions: dict[str, np.ndarray],
        measured: dict[str, bool],
        observed: dict[str, np.ndarray | None] | None,
    ) -> None:
        """Remember this scan's filtered positions of the measured legs."""
        for side in SIDES:
            if measured[side]:
                self._recent[side].append((time_s, np.asarray(positions[side], dtype=float).copy()))

    def restart(self) -> None:
        """A swing began or ended: forget the slowing of the last one."""
        self._slow_since, self._slow_scans = None, 0

    def swap_sides(self) -> None:
        """Rename left and right."""
        self._recent = {"left": self._recent["right"], "right": self._recent["left"]}

    def settling(self, swing: Swing | None, time_s: float) -> bool:
        """The speed rule knows no settling before a landing."""
        return False

    def decide(
        self,
        swing: Swing,
        time_s: float,
        positions: dict[str, np.ndarray],
        speed: dict[str, float],
        v_min: float,
        direction: np.ndarray,
    ) -> LandingDecision | None:
        """The decision for the idling leg at this scan."""
        p = self.parameters
        side = swing.side
        recent = list(self._recent[side])[-p.still_scans :]
        still = (
            len(recent) == p.still_scans
            and recent[0][0] > swing.liftoff_s
            and max(float(np.hypot(*(q - recent[0][1]))) for _, q in recent) < p.still_m
        )
        overdue = time_s - swing.liftoff_s > p.idle_time_range_s[1]
        still = still and speed[side] < 2.0 * v_min  # a slow swing can pause a scan or two
        # The section's centroid hesitates as the cut passes from foot to shank: a speed
        # below v_min lands the leg only when it stays there (dated to its first scan).
        if speed[side] < v_min:
            if self._slow_since is None:
                self._slow_since = time_s
                self._slow_at = np.asarray(positions[side], dtype=float).copy()
            self._slow_scans += 1
        else:
            self.restart()
        slow = self._slow_scans >= p.slow_scans
        if not (slow or still or overdue):
            return None
        if still:
            landed_at = recent[0][0]
        elif slow and self._slow_since is not None:
            landed_at = self._slow_since
        else:
            landed_at = time_s
        duration = landed_at - swing.liftoff_s
        shortest, longest = p.idle_time_range_s
        if duration >= shortest:
            if still:
                where = recent[0][1]
            elif slow and self._slow_at is not None:
                where = self._slow_at  # where it was when it slowed, as dated
            else:
                where = np.asarray(positions[side]).copy()
            return LandingDecision(
                Landing(landed_at, side, where), duration if duration <= longest else None
            )
        if slow:  # a "swing" this short was noise on a standing leg
            return LandingDecision(None, noise=True)
        # Else a young swing's measured centroid paused (the cut passing from foot to shank):
        # it is still swinging, from the same lift-off.
        return None


class FootprintLandingDetector:
    """The footprint rule (module docstring).

    Args:
        parameters: The stage parameters it reads.
    """

    def __init__(self, parameters: StageParameters) -> None:
        self.parameters = parameters
        self._observed: dict[str, deque[tuple[float, np.ndarray]]] = {
            side: deque() for side in SIDES
        }
        self._last_time: float | None = None
        self._scan_s = 0.0  # the last interval between scans

    def observe(
        self,
        time_s: float,
        positions: dict[str, np.ndarray],
        measured: dict[str, bool],
        observed: dict[str, np.ndarray | None] | None,
    ) -> None:
        """Remember this scan's measured centres (not shares of a merged cluster)."""
        p = self.parameters
        self._scan_s = time_s - self._last_time if self._last_time is not None else 0.0
        self._last_time = time_s
        oldest = time_s - p.idle_time_range_s[1] - OBSERVATIONS_KEPT_S
        for side in SIDES:
            seen = observed.get(side) if observed is not None else None
            if seen is not None:
                self._observed[side].append((time_s, np.asarray(seen, dtype=float).copy()))
            while self._observed[side] and self._observed[side][0][0] < oldest:
                self._observed[side].popleft()

    def restart(self) -> None:
        """Nothing of a swing is kept between swings but the measured centres."""

    def swap_sides(self) -> None:
        """Rename left and right."""
        self._observed = {"left": self._observed["right"], "right": self._observed["left"]}

    def _footprint(
        self, swing: Swing, direction: np.ndarray
    ) -> tuple[float, np.ndarray, bool] | None:
        """(landing time, footprint centre, moved) once the idling leg's measurements settled.

        The footprint is the mean of the measured centres since the last one at least
        :attr:`StageParameters.footprint_s` old (at any scan rate), all within
        :attr:`StageParameters.footprint_m` of it. The landing is dated to the earliest
        measurement since lift-off from which on none was behind the footprint by more than
        that radius: the heel strike, before the centroid's overshoot settles back. ``moved``
        is whether the leg was seen off its footprint: a measurement since lift-off behind it,
        or none in the first 50 ms (or 1.5 scans) after the lift-off (hidden at first, it may
        have swung unseen). If it was not, the leg never left its footprint and the lift-off
        was noise.
        """
        p = self.parameters
        seen = [(t, q) for t, q in self._observed[swing.side] if t > swing.liftoff_s]
        if len(seen) < 2:
            return None
        now = seen[-1][0]
        old = [k for k, (t, _) in enumerate(seen) if t <= now - p.footprint_s + 1e-6]
        if not old:
            return None
        start = old[-1]
        if len(seen) - start < 3:
            return None
        points = np.array([q for _, q in seen[start:]])
        centre = points.mean(axis=0)
        if float(np.max(np.hypot(*(points - centre).T))) > p.footprint_m:
            return None
        level = float(np.dot(centre, direction))
        landed_at = seen[start][0]
        for t, q in reversed(seen[:start]):
            if float(np.dot(q, direction)) < level - p.footprint_m:
                return landed_at, centre, True
            landed_at = t
        unseen = max(UNSEEN_LIFTOFF_S, 1.5 * self._scan_s)
        return landed_at, centre, seen[0][0] - swing.liftoff_s > unseen

    def decide(
        self,
        swing: Swing,
        time_s: float,
        positions: dict[str, np.ndarray],
        speed: dict[str, float],
        v_min: float,
        direction: np.ndarray,
    ) -> LandingDecision | None:
        """The decision for the idling leg at this scan.

        - A leg that has stood on the footprint it lifted off from ever since was noise on a
          standing leg, once the longest swing has passed (no landing). Until then it idles:
          a real swing that follows such a false lift-off is timed from it (moving the
          lift-off up, or ending the noise sooner, lost more real landings than it saved on
          the accuracy report).
        - A footprint lands the leg at its date, where it is; one younger than the shortest
          swing is a pause mid-swing, unless the longest swing has passed (then it lands, and
          its idle time is not learned).
        - With no footprint once the longest swing has passed (hidden all along), the leg
          lands now, where it is estimated.
        """
        p = self.parameters
        shortest, longest = p.idle_time_range_s
        overdue = time_s - swing.liftoff_s > longest
        footprint = self._footprint(swing, direction)
        if footprint is not None and not footprint[2] and overdue:
            return LandingDecision(None, noise=True)
        if footprint is None:
            if not overdue:
                return None
            where = np.asarray(positions[swing.side], dtype=float).copy()
            return LandingDecision(Landing(time_s, swing.side, where))
        landed_at, where, _ = footprint
        duration = landed_at - swing.liftoff_s
        if duration < shortest and not overdue:
            return None
        learned = duration if shortest <= duration <= longest else None
        return LandingDecision(Landing(landed_at, swing.side, where), learned)

    def settling(self, swing: Swing | None, time_s: float) -> bool:
        """Whether the idling leg has stood still for ``settle_scans`` measured centres.

        All of them since its lift-off, within :attr:`StageParameters.footprint_m` of their
        mean, the last one measured at this scan.
        """
        p = self.parameters
        if swing is None:
            return False
        recent = list(self._observed[swing.side])[-p.settle_scans :]
        if (
            len(recent) < p.settle_scans
            or recent[0][0] <= swing.liftoff_s
            or recent[-1][0] != time_s  # measured at this scan, not stale
        ):
            return False
        points = np.array([q for _, q in recent])
        spread = float(np.max(np.hypot(*(points - points.mean(axis=0)).T)))
        return spread <= p.footprint_m


def landing_detector(parameters: StageParameters) -> LandingDetector:
    """The detector of ``parameters.landing_rule``."""
    if parameters.landing_rule is LandingRule.FOOTPRINT:
        return FootprintLandingDetector(parameters)
    return SpeedLandingDetector(parameters)
