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
  centres settle into a footprint, and the landing is dated back to the heel strike;
- :class:`ChangeLandingDetector` (:attr:`LandingRule.CHANGE`): a quickest change detector
  (a generalised likelihood ratio test, Willsky & Jones 1976; Basseville & Nikiforov 1993,
  ch. 2.4) for the switch from a moving to a standing leg in the measured centres, with its
  parameters in metres and seconds and the walker's own swing speed.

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

import math
from collections import deque
from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING, Protocol

import numpy as np

from biped.gait import SIDES, other

if TYPE_CHECKING:
    from estimation.stage import StageParameters

__all__ = [
    "ChangeLandingDetector",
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
    CHANGE = "change"
    """A generalised likelihood ratio test of "standing since a scan" against "still moving at
    the swing's own speed" on the idling leg's measured centres
    (:class:`ChangeLandingDetector`)."""


@dataclass(frozen=True)
class Landing:
    """A detected landing of the idling leg (the seed's avoidance starting point t_avo).

    Attributes:
        time_s: When the leg landed: the start of its footprint (footprint rule) or when its
            speed fell below v_min (the seed's rule) [s]. It may be earlier than the scan that
            reports it.
        side: Which leg landed.
        position: Where (x, y) [m].
        confidence: The probability that the leg has landed, given the measured centres
            (the change detector's; ``None`` from rules that give none).
    """

    time_s: float
    side: str
    position: np.ndarray
    confidence: float | None = None


@dataclass(frozen=True)
class Swing:
    """The swing a detector judges: which leg idles, since when, and what is expected of it.

    Attributes:
        side: The idling leg.
        liftoff_s: When it lifted off [s].
        idle_time_s: The walker's swing time T_i, learned or prior [s].
        stride_m: The walker's stride d, learned or prior [m].
        step_m: The step expected now: the walking speed times half the gait cycle [m].
    """

    side: str
    liftoff_s: float
    idle_time_s: float | None = None
    stride_m: float | None = None
    step_m: float | None = None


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


def _median(values: list[float]) -> float:
    """The median of a short list (numpy's costs more than the sort for a few dozen)."""
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """The least-squares line y = slope x + offset through two points or more: (slope, offset)."""
    mx, my = float(np.mean(x)), float(np.mean(y))
    dx = x - mx
    slope = float(dx @ (y - my)) / float(dx @ dx)
    return slope, my - slope * mx


class _CentresKept:
    """The measured centres of both legs, kept for the longest swing and 0.5 s more."""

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

    def swap_sides(self) -> None:
        """Rename left and right."""
        self._observed = {"left": self._observed["right"], "right": self._observed["left"]}


class FootprintLandingDetector(_CentresKept):
    """The footprint rule (module docstring).

    Args:
        parameters: The stage parameters it reads.
    """

    def restart(self) -> None:
        """Nothing of a swing is kept between swings but the measured centres."""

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


CHANGE_WINDOW_S = 0.4
"""Stance hypotheses are tried for the centres of this long before the scan [s]: an older
change would have been found at an earlier scan."""
CHANGE_SPEED_WINDOW_S = 0.1
"""The swing's speed before a change is the slope of its centres over this long [s]."""
SLOWEST_SWING = 0.25
"""A leg moving at less than this share of the walker's mean swing speed d / T_i before a
change is not swinging: no landing is made of its stopping."""
CREEP_MPS = 0.3
"""A landed foot may creep forward this fast as it rolls flat [m/s]; a stalled swing goes on
faster."""
SUPPORT_WINDOW_S = 0.3
"""The supporting foot's place is its measured centres' over this long [s]."""
NOISE_TRAVEL_M = 0.06
"""A "swing" whose centres stay within this of where it lifted off from, along the walk, for
the shortest swing is noise [m]: a real one has gone 0.1 m by then at the slowest (the seed's
0.4 m stride)."""
SETTLE_S = 0.08
"""How long after a heel strike its centres may run ahead of the footprint [s]."""
INLIER_SHARE = 2.0 / 3.0
"""At least this share of the standing centres lie within ``ROBUST_CAP`` σ of their median."""
ROBUST_CAP = 3.0
"""In the likelihood ratio a centre's residual counts at most this many σ: one stray centre
(a share of the other leg, a beam past the edge) does not make a landing on its own."""
Z_99 = 2.3263478740408408
"""The standard normal's 0.99 quantile."""


class ChangeLandingDetector(_CentresKept):
    """A quickest change detector for the landing: the generalised likelihood ratio test.

    The idling leg's measured centres since its lift-off (with the last one before it, the
    footprint it left) are projected on the walking direction, u, and across it, w. For each
    recent centre j, the hypothesis "standing since j" puts the centres from j on at one
    point p̂ (their median) with noise σ (:attr:`StageParameters.change_sigma_m`); the
    alternative "still swinging" continues them along the swing's line before j: the least
    squares line of its centres over the last 0.1 s, speed v̂ and value û at t_{j−1} (with
    fewer than two, the centre before j at the walker's mean swing speed d / T_i). Before j
    the leg must have moved at a quarter of that mean speed at least. The log-likelihood ratio
    of the two, each squared residual capped at (3σ)² (ρ),

        Λ_j = Σ_{k ≥ j} [ρ(u_k − û − v̂ (t_k − t_{j−1})) − ρ(u_k − p̂)] / (2σ²),

    grows with every centre that stays put where the swing would have gone on. The leg lands
    at the scan where the largest Λ_j passes :attr:`StageParameters.change_threshold` [nats],
    among the j whose centres

    - span :attr:`StageParameters.change_span_s` (two centres at least: one cannot stand
      still);
    - fit one point: the first and two thirds of them at least within 3σ of their median in
      both axes — the detector's centres of a standing leg scatter by σ ≈ 7 mm (robust SD)
      with a tail of strays at several centimetres (5 cm is its 95th percentile on the
      accuracy report's walkers) — and those do not creep forward (the slope of u over them
      not above zero at the 0.99 level, one-sided: a settling foot steps back, a stalled
      swing moves on);
    - stand ahead of the supporting leg by :attr:`StageParameters.change_ahead` of a step
      (the walking speed times half the gait cycle). This is what keeps the section's
      stalls from landing a leg: its centroid stops for 40-130 ms as the cut passes from foot
      to shank, once as the feet pass each other and once in terminal swing about half a
      step short of the landing.

    The landing is dated where the swing's line before j reaches p̂ (within the scans
    j − 1 and j), is placed at p̂, and has the confidence 1 / (1 + e^{−Λ}) (the posterior
    of the two hypotheses at even prior odds). Everything is in metres and seconds, so one
    setting serves 7.5-75 Hz: at 75 Hz three centres standing still 2.7, 5.3 and 8 cm short
    of a 2 m/s swing's line give Λ = 13.5 (σ = 8 mm, each term capped at 3σ, so that one
    stray centre cannot make a landing: at most 4.5 nats each), at 10 Hz two centres as
    many. A leg whose centres have not left the footprint it lifted off from for the shortest
    swing is noise on a standing leg (a swing that follows is timed from its own lift-off);
    a leg without a landing once the longest swing has passed lands where it is estimated.

    Args:
        parameters: The stage parameters it reads.
    """

    def __init__(self, parameters: StageParameters) -> None:
        super().__init__(parameters)
        self._best: tuple[float, float] | None = None  # (Λ, time) of the last scan's best

    def restart(self) -> None:
        """A swing began or ended."""
        self._best = None

    def settling(self, swing: Swing | None, time_s: float) -> bool:
        """Whether a stance hypothesis has half the evidence a landing needs at this scan."""
        return (
            swing is not None
            and self._best is not None
            and self._best[1] == time_s
            and self._best[0] >= 0.5 * self.parameters.change_threshold
        )

    def _centres(self, swing: Swing) -> tuple[np.ndarray, np.ndarray] | None:
        """(times, centres) since the lift-off, led by the last one before it (if any)."""
        kept = self._observed[swing.side]
        before = [(t, q) for t, q in kept if t <= swing.liftoff_s]
        since = [(t, q) for t, q in kept if t > swing.liftoff_s]
        if not since:
            return None
        rows = before[-1:] + since
        return np.array([t for t, _ in rows]), np.array([q for _, q in rows])

    def test(
        self, swing: Swing, supporting: np.ndarray, direction: np.ndarray
    ) -> tuple[float, int, float, np.ndarray] | None:
        """The best stance hypothesis: (Λ, its first centre j, landing time, footprint).

        ``None`` when no centre since the lift-off may start one (see the class docstring).
        """
        p = self.parameters
        centres = self._centres(swing)
        if centres is None:
            return None
        times, points = centres
        if len(times) < 3:
            return None
        normal = np.array([-direction[1], direction[0]])
        u, w = points @ direction, points @ normal
        sigma = p.change_sigma_m
        step = swing.step_m if swing.step_m is not None else 0.5 * p.prior.stride_m
        level_of_support = self._support_level(swing, supporting, direction)
        idle = swing.idle_time_s if swing.idle_time_s is not None else p.prior.swing_time_s
        stride = swing.stride_m if swing.stride_m is not None else p.prior.stride_m
        mean_speed = stride / idle  # the foot covers the stride in the swing time
        cap = (ROBUST_CAP * sigma) ** 2
        u_list, w_list = u.tolist(), w.tolist()
        best: tuple[float, int, float, np.ndarray] | None = None
        for k in range(1, len(times)):
            if (
                times[-1] - times[k] < p.change_span_s - 1e-9
                or len(times) - k < 2
                or times[k] < times[-1] - CHANGE_WINDOW_S
                or times[k] <= swing.liftoff_s
            ):
                continue
            # A heel strike's first centres may run ahead of the footprint (the plane cuts the
            # dorsiflexed forefoot, which then rolls down): a leading run of them, within
            # SETTLE_S of the change, belongs to the landing but not to the footprint.
            level = _median(u_list[k:])
            lead = 0
            while (
                k + lead < len(times) - 2
                and u[k + lead] - level > ROBUST_CAP * sigma
                and times[k + lead] < times[k] + SETTLE_S
            ):
                lead += 1
            f = k + lead
            level = _median(u_list[f:]) if lead else level
            if level - level_of_support < p.change_ahead * step:
                continue
            across = _median(w_list[f:])
            inlier = (u[f:] - level) ** 2 + (w[f:] - across) ** 2 <= cap
            kept = times[f:][inlier]
            if (
                not inlier[0]  # the footprint starts with a centre on it
                or len(kept) < max(2, math.ceil(INLIER_SHARE * (len(times) - f)))
                or kept[-1] - kept[0] < p.change_span_s - 1e-9
            ):
                continue
            spread = kept - float(np.mean(kept))
            drift = float(spread @ (u[f:][inlier] - level)) / float(spread @ spread)
            if drift > max(Z_99 * sigma / math.sqrt(float(spread @ spread)), CREEP_MPS):
                continue  # still creeping forward (a settling foot steps back, if anything)
            before = (times <= times[k - 1]) & (times >= times[k - 1] - CHANGE_SPEED_WINDOW_S)
            before &= times > swing.liftoff_s - CHANGE_SPEED_WINDOW_S
            speed, start = mean_speed, float(u[k - 1])
            if np.count_nonzero(before) >= 2:
                speed, start = _line(times[before] - times[k - 1], u[before])
            if speed < SLOWEST_SWING * mean_speed:
                continue  # not swinging before j: nothing to change from
            line = start + speed * (times[f:] - times[k - 1])
            moving = np.minimum((u[f:] - line) ** 2, cap)
            standing = np.minimum((u[f:] - level) ** 2, cap)
            ratio = float(np.sum(moving - standing)) / (2.0 * sigma**2)
            if best is None or ratio > best[0]:
                gap = level - start
                reach = gap / speed if speed > 0.0 and gap > 0.0 else times[k] - times[k - 1]
                landed_at = float(min(times[k], times[k - 1] + reach))
                footprint = level * direction + across * normal
                best = (ratio, k, landed_at, footprint)
        return best

    def _support_level(self, swing: Swing, supporting: np.ndarray, direction: np.ndarray) -> float:
        """Where the supporting foot stands along the walk.

        The median of its measured centres since the swing's lift-off, over the last
        ``SUPPORT_WINDOW_S`` before the idling leg's latest centre, or its filtered position
        if that is farther back (or there are not two such centres): at a few scans a second
        its own lift-off may come before the swinging leg's landing is confirmed, and its
        filtered position then runs ahead.
        """
        kept = self._observed[other(swing.side)]
        latest = self._observed[swing.side][-1][0] if self._observed[swing.side] else np.inf
        recent = [
            float(q @ direction)
            for t, q in kept
            if latest - SUPPORT_WINDOW_S <= t < latest and t >= swing.liftoff_s
        ]
        if len(recent) >= 2:
            return min(float(np.median(recent)), float(supporting @ direction))
        return float(supporting @ direction)

    def _never_moved(self, swing: Swing, direction: np.ndarray) -> bool:
        """Whether the leg was measured since its lift-off, always where it lifted off from.

        Along the walk: across it, a standing leg's measured centre may jump by 4 cm (the
        detector's circle fitted to another arc of it).
        """
        centres = self._centres(swing)
        if centres is None:
            return False
        times, points = centres
        interval = float(np.median(np.diff(times))) if len(times) > 1 else 0.0
        if times[0] - swing.liftoff_s > max(UNSEEN_LIFTOFF_S, 1.5 * interval):
            return False  # unseen at first: it may have swung
        travel = (points - points[0]) @ direction
        return bool(np.max(np.abs(travel)) < NOISE_TRAVEL_M)

    def decide(
        self,
        swing: Swing,
        time_s: float,
        positions: dict[str, np.ndarray],
        speed: dict[str, float],
        v_min: float,
        direction: np.ndarray,
    ) -> LandingDecision | None:
        """The decision for the idling leg at this scan (see the class docstring)."""
        p = self.parameters
        shortest, longest = p.idle_time_range_s
        overdue = time_s - swing.liftoff_s > longest
        supporting = np.asarray(positions[other(swing.side)], dtype=float)
        best = self.test(swing, supporting, np.asarray(direction, dtype=float))
        self._best = (best[0], time_s) if best is not None else None
        if best is not None and best[0] >= p.change_threshold:
            ratio, _, landed_at, footprint = best
            duration = landed_at - swing.liftoff_s
            # The lift-off is known to a scan: at 7.5 Hz a 0.45 s swing is found 0.13 s late.
            seen = self._observed[swing.side]
            interval = (seen[-1][0] - seen[0][0]) / (len(seen) - 1) if len(seen) > 1 else 0.0
            if duration >= shortest - interval or overdue:
                learned = duration if shortest <= duration <= longest else None
                confidence = 1.0 / (1.0 + math.exp(-min(ratio, 700.0)))
                return LandingDecision(
                    Landing(landed_at, swing.side, footprint, confidence), learned
                )
        if time_s - swing.liftoff_s > shortest and self._never_moved(
            swing, np.asarray(direction, dtype=float)
        ):
            return LandingDecision(None, noise=True)
        if not overdue:
            return None
        where = np.asarray(positions[swing.side], dtype=float).copy()
        return LandingDecision(Landing(time_s, swing.side, where))


def landing_detector(parameters: StageParameters) -> LandingDetector:
    """The detector of ``parameters.landing_rule``."""
    if parameters.landing_rule is LandingRule.FOOTPRINT:
        return FootprintLandingDetector(parameters)
    if parameters.landing_rule is LandingRule.CHANGE:
        return ChangeLandingDetector(parameters)
    return SpeedLandingDetector(parameters)
