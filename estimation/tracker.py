"""The pedestrian tracker: scans in, one :class:`PedestrianEstimate` per scan out.

Per scan: detect leg candidates (:mod:`estimation.legs`); without a track, look for a walking
pair (:class:`~estimation.association.TrackInitiator`); with one, predict both legs with the
seed's stage-dependent acceleration input (eqs. 9-13) from the last stage estimate, associate
candidates near the pedestrian within the χ² gate — a leg that was swinging may also take one
as having stopped, its heel strike (:func:`~estimation.association.associate_with_stops`) —,
update the legs that got one (the others stay predicted: hidden), then update the stage, the
landings (from the legs' measured centres settling into footprints) and the learned T_i and d
(:mod:`estimation.stage`). A track whose legs' position σ both exceed 0.9 m is dropped.

With ``use_stage_input=False`` the same tracker runs the constant-velocity baseline (u = 0).
The tracker sees scans and the sensor pose only, never ground truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

from estimation.association import AssociationParameters, TrackInitiator, associate_with_stops
from estimation.errors import EstimationError
from estimation.kalman import FilterParameters, LegFilter, seed_acceleration_input
from estimation.legs import DetectorParameters, LegCandidate, detect_legs
from estimation.stage import SIDES, Landing, StageEstimator, StageParameters, StageState
from robot.laser import Scan

__all__ = [
    "LegEstimate",
    "PedestrianEstimate",
    "PedestrianTracker",
    "TimestampError",
    "TrackerParameters",
]


T = TypeVar("T")


class TimestampError(EstimationError, ValueError):
    """A scan older than the one before it."""


@dataclass(frozen=True)
class TrackerParameters:
    """Everything the tracker can be tuned by.

    Attributes:
        detector: Segmentation and width gates.
        association: Gates, birth and death.
        filter: Noise levels of each leg's filter.
        stage: Thresholds, priors and the A_ave form.
        use_stage_input: The seed's acceleration input (``True``) or the constant-velocity
            baseline (``False``).
        zero_velocity_sigma_mps: σ of the zero-velocity pseudo-measurement given to the
            supporting leg at each scan while the other one idles [m/s]. Loose: the stage
            machine's landing comes a footprint's time after the real one, and by then the
            supporting leg may be lifting off (with the footprint rule, 0.1 m/s held it back
            and lost it: on the accuracy report, hidden-leg RMSE 29 cm against 17 cm, landing
            recall 0.85 against 0.92; with the seed's rule the two are alike).
        max_leg_separation_m: Two feet of one walker are never farther apart than this [m]; a
            hidden leg that is, was lost (far away the legs merge into one cluster, and the
            other leg took it) and restarts where the seen leg is.
        stop_hypothesis: Let a leg take a candidate outside its gate as having stopped
            (:func:`~estimation.association.associate_with_stops`).
        stop_velocity_sigma_mps: σ of the velocity of a leg restarted at rest [m/s].
    """

    detector: DetectorParameters = field(default_factory=DetectorParameters)
    association: AssociationParameters = field(default_factory=AssociationParameters)
    filter: FilterParameters = field(default_factory=FilterParameters)
    stage: StageParameters = field(default_factory=StageParameters)
    use_stage_input: bool = True
    zero_velocity_sigma_mps: float = 0.5
    max_leg_separation_m: float = 1.2
    stop_hypothesis: bool = True
    stop_velocity_sigma_mps: float = 0.3


@dataclass(frozen=True)
class LegEstimate:
    """One leg at one scan.

    Attributes:
        position: (x, y) in the world [m].
        velocity: (v_x, v_y) [m/s].
        covariance: 4 × 4 state covariance.
        hidden: No measurement was associated at this scan (prediction only).
    """

    position: np.ndarray
    velocity: np.ndarray
    covariance: np.ndarray
    hidden: bool


@dataclass(frozen=True)
class PedestrianEstimate:
    """The tracker's estimate at one scan.

    Attributes:
        time_s: The scan's time [s].
        legs: ``{"left": LegEstimate, "right": LegEstimate}``.
        stage: Stage and landing state.
        body_position: Mean of the legs' positions [m].
        body_velocity: Mean of the legs' velocities [m/s].
        nis: The legs' normalised innovation squared at this scan (NaN when hidden).
    """

    time_s: float
    legs: dict[str, LegEstimate]
    stage: StageState
    body_position: np.ndarray
    body_velocity: np.ndarray
    nis: dict[str, float]

    @property
    def last_landing(self) -> Landing | None:
        """The latest landing so far."""
        return self.stage.last_landing


class PedestrianTracker:
    """Tracks one pedestrian's legs from a stream of scans.

    Args:
        parameters: Tuning; the defaults are the seed's filter with A_ave as eq. 13 writes it.
    """

    def __init__(self, parameters: TrackerParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else TrackerParameters()
        self._initiator = TrackInitiator(self.parameters.association)
        self._legs: dict[str, LegFilter] | None = None
        self._stage = StageEstimator(self.parameters.stage)
        self._direction = np.array([1.0, 0.0])
        self._last_time: float | None = None
        self._wrong_side = 0
        self.candidates: list[LegCandidate] = []

    def _check_sides(self, legs: dict[str, LegFilter]) -> bool:
        """Swap the legs' names when the left one has stayed right of the walking line.

        A track born from one cluster (far away, or legs together) names its legs at random;
        once they part, the walking direction tells which is which.
        """
        offset = legs["left"].position - legs["right"].position
        lateral = self._direction[0] * offset[1] - self._direction[1] * offset[0]
        self._wrong_side = self._wrong_side + 1 if lateral < -0.04 else 0
        if self._wrong_side >= 20:
            legs["left"], legs["right"] = legs["right"], legs["left"]
            self._wrong_side = 0
            return True
        return False

    @property
    def tracking(self) -> bool:
        """Whether a pedestrian is being tracked."""
        return self._legs is not None

    def step(self, scan: Scan) -> PedestrianEstimate | None:
        """Process one scan; returns the estimate, or ``None`` while there is no track.

        Raises:
            TimestampError: If the scan is older than the previous one.
        """
        t = float(scan.stamp_s)
        if self._last_time is not None and t < self._last_time:
            raise TimestampError(
                f"scan stamp {t!r} s is before the previous scan's {self._last_time!r} s; "
                "scans must come in time order"
            )
        self._last_time = t
        self.candidates = detect_legs(scan, self.parameters.detector)
        if self._legs is None:
            born = self._initiator.update(t, self.candidates)
            if born is None:
                return None
            self._legs = {
                side: LegFilter(position, t, self.parameters.filter)
                for side, position in zip(SIDES, born, strict=True)
            }
            self._stage = StageEstimator(self.parameters.stage)
            self._direction = _unit(np.asarray(born[0]) - np.asarray(born[1]), rotate=True)
        legs = self._legs
        previous = self._stage.current(t)
        for side, leg in legs.items():
            phase = previous.phase(side, t)
            u = (
                seed_acceleration_input(self._direction, phase, previous.a_ave_mps2)
                if self.parameters.use_stage_input
                else np.zeros(2)
            )
            filters = self.parameters.filter
            density = (
                filters.supporting_density_m2ps3
                if previous.idling is not None and previous.idling != side
                else filters.acceleration_density_m2ps3
            )
            leg.predict(t, u, density)
        body = 0.5 * (legs["left"].position + legs["right"].position)
        radius = self.parameters.association.search_radius_m
        nearby = [c for c in self.candidates if float(np.hypot(*(c.position - body))) <= radius]
        # A foot lands ahead of the other one: only a leg last seen there may stop.
        stoppable = {
            side
            for side, other in (("left", "right"), ("right", "left"))
            if self.parameters.stop_hypothesis
            and float(np.dot(legs[side].x_post[:2] - legs[other].position, self._direction)) > 0.0
        }
        assignment, stopped = associate_with_stops(
            legs, nearby, self.parameters.association.gate, stoppable
        )
        halted = _reacquire(legs, nearby, assignment, self.parameters.association.reacquire_m)
        stopped |= halted & stoppable
        hidden = {}
        nis = {}
        observed: dict[str, np.ndarray | None] = dict.fromkeys(SIDES)
        for side, index in assignment.items():
            if index is not None and not nearby[index].merged:
                observed[side] = nearby[index].position
            hidden[side] = index is None
            if index is not None:
                if side in stopped:
                    legs[side].stop(self.parameters.stop_velocity_sigma_mps)
                legs[side].update(nearby[index].position)
                nis[side] = legs[side].nis
            else:
                nis[side] = float("nan")
        _rejoin(legs, hidden, self.parameters.max_leg_separation_m, t)
        idling = previous.idling
        if self._check_sides(legs):  # rename everything that is kept by side
            idling = {"left": "right", "right": "left", None: None}[idling]
            hidden, nis, observed = _swapped(hidden), _swapped(nis), _swapped(observed)
            self._stage.swap_sides()
        # The supporting foot is at rest (the seed's model: its velocity is zero since landing)
        # — as far as anyone knows: not after a whole swing's time unseen.
        longest_swing = self.parameters.stage.idle_time_range_s[1]
        for side, leg in legs.items():
            if idling is not None and idling != side and t - leg.updated_s <= longest_swing:
                leg.update_zero_velocity(self.parameters.zero_velocity_sigma_mps)
        velocity = 0.5 * (legs["left"].velocity + legs["right"].velocity)
        if float(np.hypot(*velocity)) > 0.2:
            self._direction = velocity / np.hypot(*velocity)
        stage = self._stage.update(
            t,
            {side: leg.position for side, leg in legs.items()},
            {side: leg.velocity for side, leg in legs.items()},
            self._direction,
            {side: not hidden[side] for side in legs},
            observed,
        )
        estimate = PedestrianEstimate(
            time_s=t,
            legs={
                side: LegEstimate(leg.position, leg.velocity, leg.P.copy(), hidden[side])
                for side, leg in legs.items()
            },
            stage=stage,
            body_position=0.5 * (legs["left"].position + legs["right"].position),
            body_velocity=velocity,
            nis=nis,
        )
        death = self.parameters.association.death_sigma_m
        if all(leg.position_sigma_m > death for leg in legs.values()):
            self._legs = None
            self._initiator.reset()
        return estimate


def _rejoin(
    legs: dict[str, LegFilter], hidden: dict[str, bool], limit_m: float, time_s: float
) -> None:
    """Restart a hidden leg at the seen one when the two are impossibly far apart."""
    left, right = legs["left"], legs["right"]
    if float(np.hypot(*(left.position - right.position))) <= limit_m:
        return
    for lost, seen in (("left", "right"), ("right", "left")):
        if hidden[lost] and not hidden[seen]:
            legs[lost] = LegFilter(legs[seen].position, time_s, legs[lost].parameters)
            legs[lost].hidden_steps = 1
            return


def _reacquire(
    legs: dict[str, LegFilter],
    candidates: list[LegCandidate],
    assignment: dict[str, int | None],
    radius_m: float,
) -> set[str]:
    """Give a leg lost for a few scans the nearest free candidate within ``radius_m``.

    A foot that lands stops within a scan or two; its prediction can overshoot the χ² gate
    while its position σ is still small. The candidate where it landed is then the nearest.

    Returns:
        The legs that took theirs as having stopped: nearer where they were last measured
        than where they are predicted.
    """
    stopped = set()
    taken = {j for j in assignment.values() if j is not None}
    for side, index in assignment.items():
        if index is not None or legs[side].hidden_steps < 3:
            continue
        distances = [
            (float(np.hypot(*(c.position - legs[side].position))), j)
            for j, c in enumerate(candidates)
            if j not in taken
        ]
        if distances and min(distances)[0] <= radius_m:
            nearest = min(distances)[1]
            assignment[side] = nearest
            taken.add(nearest)
            leg, where = legs[side], candidates[nearest].position
            if leg.stopped_mahalanobis2(where) < leg.mahalanobis2(where):
                stopped.add(side)
    return stopped


def _swapped(by_side: dict[str, T]) -> dict[str, T]:
    """The same values under the other side's name."""
    return {"left": by_side["right"], "right": by_side["left"]}


def _unit(vector: np.ndarray, *, rotate: bool = False) -> np.ndarray:
    """Unit vector; ``rotate`` turns it -90° (left-minus-right to the walking direction)."""
    norm = float(np.hypot(*vector))
    if norm == 0.0:
        return np.array([1.0, 0.0])
    unit = vector / norm
    return np.array([unit[1], -unit[0]]) if rotate else unit
