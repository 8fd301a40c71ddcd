"""Gait stage from two leg filters: idling or supporting, right or left, Stage 1-4, landings.

The seed's rules (§3.4):

- a leg is **idling** while its speed v(k) > v_min, **supporting** otherwise;
- **right or left** by eq. 19: θ(k) = atan2(p_idl,y - p_sup,y, p_idl,x - p_sup,x), the angle of
  the segment from the supporting leg's last point to the idling leg, measured from the
  robot's direction of movement; θ > 0 is the right leg, θ < 0 the left. That holds for a
  pedestrian facing the robot (the seed: "effective under the collision possibility condition
  eq. 18"), whose right is the robot's left. :func:`side_by_eq19` is that rule as written;
  :func:`side_by_walking_direction` is the form that holds for any heading (the side of the
  pedestrian's own walking direction the idling leg is on). The tracker keeps each leg's
  identity in its own filter and uses these rules as checks;
- the **Stage**: the idling leg behind the supporting one (along the walking direction) is
  accelerating, Stage 1 (right) or 3 (left); past it, decelerating, Stage 2 or 4; no idling leg
  is double support, which the seed's model does not have (0 here);
- a **landing** (the seed's t_avo) ends the swing; :mod:`estimation.landing` decides it, by
  the seed's rule (the idling leg's speed falling below v_min, the default) or by the idling
  leg's measured centres settling into a footprint;
- T_i (the mean idling time) and d (the mean stride: landing to landing of the same foot) are
  learned from successive landings, with general averages until then, giving A_ave (eq. 13,
  as written or in the consistent form) and the time of the next landing.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from biped.gait import (
    SIDES,
    AccelerationForm,
    GaitParameters,
    Stage,
    other,
    seed_acceleration_magnitude,
)
from common.checks import check_in_range, check_integer, check_interval
from estimation.kalman import LegPhase
from estimation.landing import (
    Landing,
    LandingDecision,
    LandingDetector,
    LandingRule,
    Swing,
    landing_detector,
)

__all__ = [
    "Landing",  # from estimation.landing, where it lives
    "LandingRule",
    "StageEstimator",
    "StageParameters",
    "StageState",
    "side_by_eq19",
    "side_by_walking_direction",
]


def side_by_eq19(idling: np.ndarray, supporting: np.ndarray, robot_yaw_rad: float) -> str:
    """Seed eq. 19 as written: θ > 0 is the right leg, measured from the robot's heading.

    Valid for a pedestrian facing the robot (head-on), as the seed states.
    """
    delta = np.asarray(idling, dtype=float) - np.asarray(supporting, dtype=float)
    c, s = math.cos(robot_yaw_rad), math.sin(robot_yaw_rad)
    x_r, y_r = c * delta[0] + s * delta[1], -s * delta[0] + c * delta[1]
    theta = math.atan2(y_r, x_r)
    return "right" if theta > 0.0 else "left"


def side_by_walking_direction(
    idling: np.ndarray, supporting: np.ndarray, walking_direction: np.ndarray
) -> str:
    """The general form: the idling leg is the left one when it is left of the walking line."""
    delta = np.asarray(idling, dtype=float) - np.asarray(supporting, dtype=float)
    cross = walking_direction[0] * delta[1] - walking_direction[1] * delta[0]
    return "left" if cross > 0.0 else "right"


@dataclass(frozen=True)
class StageParameters:
    """Thresholds and priors.

    Attributes:
        v_min_mps: Speed above which a leg is idling [m/s].
        form: Which A_ave of eq. 13 to use. The default is the seed's as written: its
            triangular speed profile then peaks at d / T_i, the swing's mean speed, close to a
            real foot's bell-shaped peak; the consistent form (which covers d) peaks at twice
            that and overshoots mid-swing (pedlab's accuracy report compares both).
        prior: General averages until the walk has been measured (T_i is its swing time, d its
            stride).
        history: Landings kept to learn T_i and d.
        idle_time_range_s: By the speed rule, a swing shorter than the low end is noise (no
            landing is reported). By the footprint rule, a footprint that young is a pause
            mid-swing, and a leg that never left its footprint is noise once the high end has
            passed. A swing longer than the high end lands then; idle times outside the range
            are not learned [s].
        stride_range_m: Strides outside this range are not learned [m].
        still_m: By the speed rule, a measured leg that moves less than this over
            ``still_scans`` scans stands still [m].
        still_scans: By the speed rule, scans of stillness that make a landing.
        slow_scans: By the speed rule, consecutive scans the idling leg's speed must stay
            below v_min for a landing (1, the default: the seed's rule, at the first such
            scan); the landing is dated to the first of them. More scans find more landings
            and fewer real ones among them, and leave the swing's input on longer (see
            CHANGELOG.md for what it measured).
        v_min_floor_mps: The seed's fixed v_min suits a brisk walk; a slow walker's foot may
            never reach it. The threshold used is min(v_min, max(floor, walking speed)), the
            walking speed smoothed with a weight of 0.03 per scan (about 0.45 s at 75 Hz)
            [m/s].
        landing_rule: The seed's speed rule (the default: it reports landings soonest), the
            footprint rule (it finds more of them, later) or the change rule (a likelihood
            ratio test, :class:`~estimation.landing.ChangeLandingDetector`).
        footprint_s: How long the measured centres must stay put to make a footprint [s]
            (at 75 Hz, 0.065 s is 6 centres spanning 67 ms; at least 3 at any rate): the
            detection waits this long after the foot has settled (the landing itself is dated
            back). It must outlast the mid-swing pauses of the section's centroid (2-4 scans
            at 75 Hz) and no more.
        footprint_m: Radius within which they stay [m]. A standing leg's measured centre
            wanders by a few millimetres with the LMS200's 5 mm range noise, more as the foot
            settles and the section changes, so a tighter radius misses landings.
        settle_scans: By the footprint rule, after this many scans of stillness the idling leg
            counts as supporting for its filter's input while the footprint is confirmed. A
            swing's slow start (up to 2 cm a scan, 1.5 m/s at 75 Hz) counts as
            settling too: its prediction is then at constant velocity.
        change_sigma_m: By the change rule (:class:`~estimation.landing.ChangeLandingDetector`),
            the scatter σ of a standing leg's measured centre about its footprint [m]: 7 mm
            (robust SD, along the walk) from 60 to 200 ms after the heel strike on the accuracy
            report's walkers with the LMS200 at 5 mm noise.
        change_threshold: By the change rule, the log-likelihood ratio of "standing" against
            "still swinging" that lands the leg [nats].
        change_span_s: By the change rule, how long the standing centres must span (two of
            them at least) [s].
        change_ahead: By the change rule, how far ahead of the supporting leg a landing must
            be, in steps (the walking speed times half the gait cycle T).
    """

    v_min_mps: float = 0.6
    form: AccelerationForm = AccelerationForm.SEED
    prior: GaitParameters = field(default_factory=GaitParameters.normal)
    history: int = 6
    idle_time_range_s: tuple[float, float] = (0.2, 1.0)
    stride_range_m: tuple[float, float] = (0.2, 3.0)
    still_m: float = 0.02
    still_scans: int = 3
    slow_scans: int = 1
    v_min_floor_mps: float = 0.2
    landing_rule: LandingRule = LandingRule.SPEED
    footprint_s: float = 0.065
    footprint_m: float = 0.02
    settle_scans: int = 3
    change_sigma_m: float = 0.008
    change_threshold: float = 8.0
    change_span_s: float = 0.03
    change_ahead: float = 0.7

    def __post_init__(self) -> None:
        check_in_range("v_min_mps", self.v_min_mps, 0.0, 3.0, "m/s", open_low=True)
        check_integer("history", self.history, 2, 100)
        check_integer("still_scans", self.still_scans, 2, 50)
        check_integer("slow_scans", self.slow_scans, 1, 50)
        check_in_range("still_m", self.still_m, 0.0, 0.5, "m", open_low=True)
        check_in_range("v_min_floor_mps", self.v_min_floor_mps, 0.0, self.v_min_mps, "m/s")
        check_in_range("footprint_s", self.footprint_s, 0.0, 0.5, "s", open_low=True)
        check_in_range("footprint_m", self.footprint_m, 0.0, 0.5, "m", open_low=True)
        check_integer("settle_scans", self.settle_scans, 2, 50)
        check_in_range("change_sigma_m", self.change_sigma_m, 0.0, 0.5, "m", open_low=True)
        check_in_range("change_threshold", self.change_threshold, 0.0, 100.0, "nats", open_low=True)
        check_in_range("change_span_s", self.change_span_s, 0.0, 0.5, "s")
        check_in_range("change_ahead", self.change_ahead, -1.0, 1.0, "steps")
        check_interval("idle_time_range_s", self.idle_time_range_s, 0.0, 10.0, "s", open_low=True)
        check_interval("stride_range_m", self.stride_range_m, 0.0, 5.0, "m", open_low=True)
        if not isinstance(self.form, AccelerationForm):
            raise ValueError(f"form must be an AccelerationForm, got {self.form!r}")
        if not isinstance(self.landing_rule, LandingRule):
            raise ValueError(f"landing_rule must be a LandingRule, got {self.landing_rule!r}")


@dataclass(frozen=True)
class StageState:
    """The stage estimate at one scan.

    Attributes:
        idling: The idling leg (``"left"``, ``"right"``) or ``None`` in double support.
        stage: The :class:`~biped.gait.Stage` (0 double support, 1-4 as the seed numbers them).
        seed_stage: The seed's Stage 1-4 (in double support, the one that follows).
        landing: The landing detected at this scan, if any.
        last_landing: The latest landing so far.
        next_landing_s: Predicted time of the next landing [s].
        idle_time_s: T_i, learned or prior [s].
        stride_m: d, learned or prior [m].
        cycle_s: T, learned or prior [s].
        a_ave_mps2: A_ave for the chosen form [m/s²].
        liftoff_s: When the idling leg left the floor [s], ``None`` in double support.
        settling: The idling leg's measured centres have stood still for
            :attr:`StageParameters.settle_scans` scans: it is landing, though its footprint
            is not confirmed yet; its acceleration input stops.
    """

    idling: str | None
    stage: Stage
    seed_stage: Stage
    landing: Landing | None
    last_landing: Landing | None
    next_landing_s: float
    idle_time_s: float
    stride_m: float
    cycle_s: float
    a_ave_mps2: float
    liftoff_s: float | None
    settling: bool = False

    def phase(self, side: str, time_s: float) -> LegPhase:
        """The leg's phase for the filter's acceleration input (eqs. 9-12) at ``time_s``.

        By time since lift-off, as eqs. 1-4 cut the swing: accelerating for T_i/2,
        decelerating for the next T_i/2, and supporting once a whole T_i has passed (the
        landing is due, the foot has stopped) or once the leg is settling.
        """
        if self.idling != side or self.liftoff_s is None or self.settling:
            return LegPhase.SUPPORTING
        elapsed = time_s - self.liftoff_s
        if elapsed < self.idle_time_s / 2:
            return LegPhase.ACCELERATING
        if elapsed < self.idle_time_s:
            return LegPhase.DECELERATING
        return LegPhase.SUPPORTING


class StageEstimator:
    """Follows both legs' speeds and positions scan by scan.

    Its landing detector (:mod:`estimation.landing`) ends each swing.

    Args:
        parameters: Thresholds and priors.
    """

    def __init__(self, parameters: StageParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else StageParameters()
        self._idling: str | None = None
        self._liftoff_s: float | None = None
        self._landings: deque[Landing] = deque(maxlen=self.parameters.history)
        self._idle_times: deque[float] = deque(maxlen=self.parameters.history)
        self._upcoming = Stage.RIGHT_SWING_ACCELERATING
        self._stage_now = Stage.DOUBLE_SUPPORT
        self._learned: tuple[float, float, float] | None = None
        self._body_speed = self.parameters.prior.speed_mps
        self._walking_speed = self.parameters.prior.speed_mps
        self._walking_time_s: float | None = None
        self._settling_now = False
        self.detector: LandingDetector = landing_detector(self.parameters)

    def swap_sides(self) -> None:
        """Rename left and right in the state."""
        if self._idling is not None:
            self._idling = other(self._idling)
        self.detector.swap_sides()
        self._landings = deque(
            (Landing(x.time_s, other(x.side), x.position) for x in self._landings),
            maxlen=self.parameters.history,
        )
        self._learned = None

    def learned(self) -> tuple[float, float, float]:
        """(T_i, d, T) from the landings so far, priors where there are too few.

        Kept until the next landing: it is asked for twice a scan and changes only then.
        """
        if self._learned is None:
            self._learned = self._learn()
        return self._learned

    def _learn(self) -> tuple[float, float, float]:
        prior = self.parameters.prior
        idle = float(np.mean(self._idle_times)) if self._idle_times else prior.swing_time_s
        strides, cycles = [], []
        landings = list(self._landings)
        low, high = self.parameters.stride_range_m
        for side in SIDES:
            own = [landing for landing in landings if landing.side == side]
            for a, b in pairwise(own):
                stride = float(np.hypot(*(b.position - a.position)))
                cycle = b.time_s - a.time_s
                if low <= stride <= high and 0.6 <= cycle <= 3.0:
                    strides.append(stride)
                    cycles.append(cycle)
        stride = float(np.mean(strides)) if strides else prior.stride_m
        cycle = float(np.mean(cycles)) if cycles else prior.period_s
        return idle, stride, cycle

    def _apply(self, decision: LandingDecision) -> Landing | None:
        """End the swing as the detector decided.

        A landing is recorded (its idle time learned when given); noise leaves the leg
        supporting again.
        """
        landing = decision.landing
        if landing is not None:
            self._landings.append(landing)
            self._learned = None
            if decision.idle_time_s is not None:
                self._idle_times.append(decision.idle_time_s)
            self._upcoming = (
                Stage.LEFT_SWING_ACCELERATING
                if landing.side == "right"
                else Stage.RIGHT_SWING_ACCELERATING
            )
        self._idling, self._liftoff_s = None, None
        self.detector.restart()
        return landing

    def _swing(self) -> Swing | None:
        if self._idling is None or self._liftoff_s is None:
            return None
        idle, stride, cycle = self.learned()
        step = self._walking_speed * cycle / 2
        return Swing(self._idling, self._liftoff_s, idle, stride, step)

    def current(self, time_s: float) -> StageState:
        """The state as of the last update, for the filters' inputs before this scan's."""
        return self._state(time_s, self._stage_now, None)

    def update(
        self,
        time_s: float,
        positions: dict[str, np.ndarray],
        velocities: dict[str, np.ndarray],
        walking_direction: np.ndarray,
        measured: dict[str, bool] | None = None,
        observed: dict[str, np.ndarray | None] | None = None,
    ) -> StageState:
        """Advance to a scan with both legs' estimated positions and velocities.

        Args:
            time_s: The scan's time [s].
            positions: Each leg's estimated position [m].
            velocities: Each leg's estimated velocity [m/s].
            walking_direction: Unit vector of the pedestrian's travel.
            measured: Whether each leg was measured at this scan (default: both).
            observed: Each leg's measured centre at this scan, ``None`` where it has none or
                only a share of a merged cluster (for the footprint rule; without them it
                never fires and only the longest swing lands a leg).

        A swing ends as the landing detector decides (:mod:`estimation.landing`). A lift-off
        needs the speed above v_min and the leg behind the other one — or, for the leg that
        did not land last, the leg ahead of the one that did, moving faster than it: it swung
        past that foot before its landing was known, and its lift-off is dated to the end of
        the double support after that landing (T/2 − T_i after it).
        """
        p = self.parameters
        measured = measured if measured is not None else dict.fromkeys(SIDES, True)
        # Slow walkers swing slowly: v_min is at most the walking speed (averaged over ~1 s).
        body = 0.5 * float(np.hypot(*(velocities["left"] + velocities["right"])))
        # The seed's v_min follows the walking speed smoothed by 0.03 a scan (0.44 s at 75 Hz,
        # 3 s at 10 Hz: kept so, the default's figures on the real logs were measured with
        # it); the change rule's expected step by the same time constant at any rate.
        self._body_speed += 0.03 * (body - self._body_speed)
        elapsed = time_s - self._walking_time_s if self._walking_time_s is not None else 1 / 75
        self._walking_time_s = time_s
        weight = 1.0 - 0.97 ** (max(elapsed, 0.0) * 75.0)
        self._walking_speed += weight * (body - self._walking_speed)
        v_min = min(p.v_min_mps, max(p.v_min_floor_mps, self._body_speed))
        speed = {side: float(np.hypot(*velocities[side])) for side in SIDES}
        self.detector.observe(time_s, positions, measured, observed)
        landing = None
        swing = self._swing()
        if swing is not None:
            decision = self.detector.decide(
                swing, time_s, positions, speed, v_min, walking_direction
            )
            if decision is not None:
                landing = self._apply(decision)
        if self._idling is None:
            behind = min(SIDES, key=lambda side: float(np.dot(positions[side], walking_direction)))
            front = other(behind)
            last = self._landings[-1] if self._landings else None
            if speed[behind] > v_min and (landing is None or landing.side != behind):
                self._idling = behind
                self._liftoff_s = time_s
                self.detector.restart()
            elif (
                landing is None
                and last is not None
                and last.side == behind
                and speed[front] > max(v_min, speed[behind])
            ):
                # The other leg swung past the foot that landed last before that landing was
                # known: at a few scans a second a landing is confirmed after the next toe-off.
                # Its swing began after the double support that followed the landing.
                idle, _, cycle = self.learned()
                self._idling = front
                self._liftoff_s = min(time_s, last.time_s + max(0.0, 0.5 * cycle - idle))
                self.detector.restart()
        if self._idling is None:
            stage = Stage.DOUBLE_SUPPORT
        else:
            supporting = positions[other(self._idling)]
            ahead = float(np.dot(positions[self._idling] - supporting, walking_direction))
            right = self._idling == "right"
            if ahead < 0.0:  # accelerating until it passes the supporting foot
                stage = Stage.RIGHT_SWING_ACCELERATING if right else Stage.LEFT_SWING_ACCELERATING
            else:
                stage = Stage.RIGHT_SWING_DECELERATING if right else Stage.LEFT_SWING_DECELERATING
        self._stage_now = stage
        self._settling_now = self.detector.settling(self._swing(), time_s)
        return self._state(time_s, stage, landing)

    def _state(self, time_s: float, stage: Stage, landing: Landing | None) -> StageState:
        idle, stride, cycle = self.learned()
        a_ave = seed_acceleration_magnitude(stride, idle, self.parameters.form)
        last = self._landings[-1] if self._landings else None
        if self._idling is not None and self._liftoff_s is not None:
            next_landing = self._liftoff_s + idle
        elif last is not None:
            next_landing = last.time_s + cycle / 2
        else:
            next_landing = time_s + cycle / 2
        seed_stage = stage if stage else self._upcoming
        return StageState(
            idling=self._idling,
            stage=stage,
            seed_stage=seed_stage,
            landing=landing,
            last_landing=last,
            next_landing_s=next_landing,
            idle_time_s=idle,
            stride_m=stride,
            cycle_s=cycle,
            a_ave_mps2=a_ave,
            liftoff_s=self._liftoff_s,
            settling=self._settling_now,
        )
