"""A person: the seed's two legs, each with its Kalman filter, and the gait stage machine.

Per scan the tracker calls, in order:

1. :meth:`Person.predict` — both legs with the seed's stage-dependent acceleration input
   (eqs. 9-13) from the last stage estimate (the supporting leg with a smaller process noise);
2. :meth:`Person.costs` — the d² of every candidate for each leg, for the global assignment
   (:mod:`estimation.association`): candidates beyond the search radius of the body or beside
   its walking line, or farther from where a leg was last measured than a foot can move since,
   are not its legs; a swinging leg may take one as having stopped (its heel strike), and the
   leg behind a walking person one ahead of it as having begun its swing (its toe-off); a
   candidate on background goes only to a leg that stood there before (:mod:`.background`);
3. :meth:`Person.correct` — the legs that got a candidate are updated (the others stay
   predicted: hidden); a hidden leg impossibly far from the seen one restarts there; the legs'
   names are swapped when the left one has stayed right of the walking line (for a time, at
   any scan rate); the supporting leg gets the zero-velocity update; then the stage, the
   landings and the learned T_i and d (:mod:`estimation.stage`), and a leg found standing
   at this scan (a landing with a confidence) gets its zero-velocity update at once. It
   returns the person's :class:`PedestrianEstimate`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from biped.gait import SIDE_PAIRS, other
from estimation.association import AssociationParameters, leg_costs
from estimation.kalman import FilterParameters, LegFilter, seed_acceleration_input
from estimation.landing import Landing
from estimation.legs import LegCandidate
from estimation.stage import SIDES, StageEstimator, StageParameters, StageState

if TYPE_CHECKING:
    from estimation.cut import CutModel

__all__ = [
    "MOVING",
    "STARTED",
    "STOPPED",
    "LegEstimate",
    "PedestrianEstimate",
    "Person",
    "PersonParameters",
]

MOVING, STOPPED, STARTED = 0, 1, 2
"""How a leg takes a candidate (:meth:`Person.costs`): as predicted, as having stopped where it
was last measured, or as having begun its swing from there."""

T = TypeVar("T")

_SWAP_S = 0.26  # how long the left leg must stay right of the walking line before a rename [s]
# (twenty scans at 75 Hz, as it was counted before; three at 10 Hz, two at 7.5 Hz)
_DIRECTION_TAU_S = 0.3  # time constant of the body velocity the walking direction follows
_OWN_BACKGROUND_M = 0.2  # a background this near where the person's leg was measured ...
_OWN_BACKGROUND_S = 0.5  # ... this close in time to when it began is the person's own
_TRAIL_S = 30.0  # how far back the person's trail of measured leg centres reaches
_TRAIL_STEP_S = 0.05  # a leg centre joins the trail at most this often, unless it moved
_SIDE_MARGIN_M = 0.04  # how far across the walking line a leg must be to count as on a side
_WALKING_MPS = 0.4  # faster than this the walking direction bounds the legs laterally
_BORN_WALKING_S = 1.0  # a person born walking counts as walking this long


@dataclass(frozen=True)
class PersonParameters:
    """The two-leg model of one person.

    Attributes:
        filter: Noise levels of each leg's filter.
        stage: Thresholds, priors and the A_ave form.
        use_stage_input: The seed's acceleration input (``True``) or the constant-velocity
            baseline (``False``).
        decelerate_to_rest: The seed's decelerating input (Stages 2 and 4, -A_ave along the walking
            direction) brings a leg of a walking person (its smoothed speed), measured at the last
            scan, to rest and no further (``True``, the corrected form), or keeps pushing it as the
            seed writes it (``False``). At 10 Hz a foot that has landed but is still held in its
            swing's decelerating half (the stage machine dates landings a scan late) is otherwise
            driven backwards at up to 1 m/s from where it was just measured — a foot of a forward
            walker never moves backwards — and its person drifts off its walker to the one behind. A
            hidden leg keeps the input as written: the section the laser cuts steps back at the heel
            strike, and the written input follows it (cut, the one-walker report's hidden-leg error
            rose from 7.8 to 12.7 cm over 20 trials). A person that does not walk keeps it too: a
            person born on furniture would otherwise sit on the chair's legs it stopped on (a real
            office log) instead of drifting off them and being deleted.
        zero_velocity_sigma_mps: σ of the zero-velocity pseudo-measurement given to the
            supporting leg at each scan while the other one idles [m/s]. Loose: the stage
            machine's landing comes after the real one, and by then the supporting leg may be
            lifting off.
        max_leg_separation_m: Two feet of one walker are never farther apart than this [m]; a
            hidden leg that is, was lost (far away the legs merge into one cluster, and the
            other leg took it) and restarts where the seen leg is.
        stop_hypothesis: Let a leg take a candidate outside its gate as having stopped
            (:func:`~estimation.association.leg_costs`).
        stop_velocity_sigma_mps: σ of the velocity of a leg restarted at rest [m/s].
        start_hypothesis: Let the leg behind a walking person take a candidate ahead of it,
            outside its gate, as having begun its swing (:meth:`LegFilter.started_mahalanobis2`):
            a swing begins between two scans, while the stage machine still holds the foot at
            rest; at 10 Hz the foot is then 0.2-0.4 m on at the next scan, out of the gate of a
            leg at rest, and a neighbour's leg takes the place. Not the supporting leg in the
            first half of the other one's swing (one foot swings at a time).
        start_speed_sigma_mps: σ of the speed a started leg left at [m/s] (a swing peaks at
            about 2.5 times the walking speed).
        guessed_leg_sigma_m: σ of the legs' first positions when a person is born from one
            cluster [m]: the leg behind it is somewhere within a step, and its gate must reach
            the candidate it shows up as (often the standing foot, seen all along).
    """

    filter: FilterParameters = field(default_factory=FilterParameters)
    stage: StageParameters = field(default_factory=StageParameters)
    use_stage_input: bool = True
    decelerate_to_rest: bool = True
    zero_velocity_sigma_mps: float = 0.5
    max_leg_separation_m: float = 1.2
    stop_hypothesis: bool = True
    stop_velocity_sigma_mps: float = 0.3
    start_hypothesis: bool = True
    start_speed_sigma_mps: float = 3.0
    guessed_leg_sigma_m: float = 0.2

    def __post_init__(self) -> None:
        for name in ("zero_velocity_sigma_mps", "stop_velocity_sigma_mps", "start_speed_sigma_mps"):
            value = getattr(self, name)
            if not (0.0 < value <= 10.0):
                raise ValueError(f"{name} must be in (0, 10] m/s, got {value!r} m/s")
        if not (0.0 < self.guessed_leg_sigma_m <= 2.0):
            raise ValueError(
                f"guessed_leg_sigma_m must be in (0, 2] m, got {self.guessed_leg_sigma_m!r} m"
            )
        if not (0.1 <= self.max_leg_separation_m <= 5.0):
            raise ValueError(
                f"max_leg_separation_m must be in [0.1, 5] m, got {self.max_leg_separation_m!r} m"
            )


@dataclass(frozen=True)
class LegEstimate:
    """One leg at one scan.

    Attributes:
        position: (x, y) in the fixed frame [m], read-only.
        velocity: (v_x, v_y) [m/s], read-only.
        covariance: 4 × 4 state covariance, read-only.
        hidden: No measurement was associated at this scan (prediction only).
    """

    position: np.ndarray
    velocity: np.ndarray
    covariance: np.ndarray
    hidden: bool

    def __post_init__(self) -> None:
        for array in (self.position, self.velocity, self.covariance):
            array.setflags(write=False)


@dataclass(frozen=True)
class PedestrianEstimate:
    """The tracker's estimate of one person at one scan.

    Attributes:
        time_s: The scan's time [s].
        legs: ``{"left": LegEstimate, "right": LegEstimate}``.
        stage: Stage and landing state.
        body_position: Mean of the legs' positions [m].
        body_velocity: Mean of the legs' velocities [m/s].
        nis: The legs' normalised innovation squared at this scan (NaN when hidden).
        person_id: The person's id, kept for as long as the person is tracked (from 1).
        retrodicted: Estimated after the fact: the person was confirmed at a later scan and
            this one was replayed through its walking evidence
            (:attr:`~estimation.tracker.MultiPersonTracker.retrodicted`).
    """

    time_s: float
    legs: dict[str, LegEstimate]
    stage: StageState
    body_position: np.ndarray
    body_velocity: np.ndarray
    nis: dict[str, float]
    person_id: int = 1
    retrodicted: bool = False

    @property
    def last_landing(self) -> Landing | None:
        """The latest landing so far."""
        return self.stage.last_landing

    def ankles(
        self, model: CutModel | None = None, laser_height_m: float = 0.1
    ) -> dict[str, np.ndarray]:
        """The ankles (x, y) under the legs' centres, through the cut model.

        Args:
            model: The measured centre's offset from the ankle by phase (default: the
                shipped table, :meth:`estimation.cut.CutModel.load`).
            laser_height_m: The scan plane's height above the floor [m].

        Raises:
            ValueError: For a laser height the model was not learned for.
        """
        from estimation.cut import CutModel, ankle_from_centre, phase_of

        model = model if model is not None else CutModel.load()
        return {
            side: ankle_from_centre(
                leg.position,
                side,
                phase_of(self.stage, side, self.time_s),
                self.body_velocity,
                model,
                laser_height_m,
            )
            for side, leg in self.legs.items()
        }

    @property
    def seen(self) -> bool:
        """Whether a leg was measured at this scan (else both legs are predictions)."""
        return not all(leg.hidden for leg in self.legs.values())


class Person:
    """One tracked person (module docstring).

    Args:
        person_id: The id it is reported under.
        legs: (left, right) leg positions at birth [m].
        time_s: Birth time [s].
        parameters: The two-leg model.
        association: The gates this person's legs take candidates by.
        direction: The walking direction at birth (default: 90° clockwise from right to left).
        speed_mps: The walking speed at birth [m/s] (default 0: unknown until it walks); faster
            than 0.4 m/s, the person counts as walking for its first second.
        sides_known: ``False`` when the legs' names are a guess (born from one cluster): they
            are then named by the walking direction at the first scan both legs are measured
            apart, instead of after the left one stayed right of the walking line for a while.
    """

    def __init__(
        self,
        person_id: int,
        legs: tuple[np.ndarray, np.ndarray],
        time_s: float,
        parameters: PersonParameters | None = None,
        association: AssociationParameters | None = None,
        *,
        direction: np.ndarray | None = None,
        speed_mps: float = 0.0,
        sides_known: bool = True,
    ) -> None:
        self.person_id = person_id
        self.parameters = parameters if parameters is not None else PersonParameters()
        sigma = None if sides_known else self.parameters.guessed_leg_sigma_m
        self.legs = {
            side: LegFilter(position, time_s, self.parameters.filter, position_sigma_m=sigma)
            for side, position in zip(SIDES, legs, strict=True)
        }
        self.started_s = float(time_s)  # its filters' first time
        self.born_s = float(time_s)  # when it was confirmed (the tracker may replay before)
        self.birth_position = 0.5 * (np.asarray(legs[0]) + np.asarray(legs[1]))
        self.birth_legs = tuple(np.asarray(leg, dtype=float).copy() for leg in legs)
        self.established = False  # kept walking through its probation (estimation.deletion)
        self._stage = StageEstimator(self.parameters.stage)
        self.direction = (
            _unit(np.asarray(direction, dtype=float))
            if direction is not None
            else _unit(np.asarray(legs[0]) - np.asarray(legs[1]), rotate=True)
        )
        self.sides_known = sides_known
        self._smoothed_velocity = np.zeros(2)
        # Born walking (its evidence travelled), it is taken as walking for a while, before
        # its own legs' velocities show it: the gates that need a walking direction hold at
        # once. Its direction still comes from its legs (a single cluster's travel can be 25°
        # off, and its legs named wrong by it).
        self._walking_until_s = (
            float(time_s) + _BORN_WALKING_S if speed_mps > _WALKING_MPS else -np.inf
        )
        self._smoothed_s = float(time_s)
        self._wrong_since_s = float(time_s)  # the last scan its left leg was not right of it
        self._previous: StageState | None = None
        self._stoppable: set[str] = set()
        self._startable: set[str] = set()
        self.estimate: PedestrianEstimate | None = None
        # Per leg: where it has stood since when (its measurements within hold_m of there).
        self._anchors = {
            side: (np.asarray(position, dtype=float).copy(), float(time_s))
            for side, position in zip(SIDES, legs, strict=True)
        }
        self.on_background = dict.fromkeys(SIDES, False)  # each leg's last candidate was
        # Per leg: its last measured centre and when (a first position counts as one unless
        # it is a guess: then the leg may be anywhere its gate reaches).
        self._measured = {
            side: (
                np.asarray(position, dtype=float).copy(),
                float(time_s) if sides_known else -np.inf,
            )
            for side, position in zip(SIDES, legs, strict=True)
        }
        self.association = association if association is not None else AssociationParameters()
        self._body = self.body_position  # as predicted, for the search radius
        self._trail: deque[tuple[float, np.ndarray]] = deque()  # measured leg centres

    def _note_measured(self, side: str, where: np.ndarray, time_s: float) -> None:
        """A leg measured at ``where``: its last measurement, the trail, where it stands."""
        self._measured[side] = (where.copy(), time_s)
        self._remember(where, time_s)
        if float(np.hypot(*(where - self._anchors[side][0]))) > self.association.hold_m:
            self._anchors[side] = (where.copy(), time_s)

    def _remember(self, where: np.ndarray, time_s: float) -> None:
        """Add a measured leg centre to the trail (one per leg per 50 ms, the last 30 s)."""
        trail = self._trail
        last = [trail[k] for k in range(-min(2, len(trail)), 0)]  # O(1): no copy of the trail
        recent = [w for t, w in last if time_s - t < _TRAIL_STEP_S]
        if not any(float(np.hypot(*(w - where))) <= _OWN_BACKGROUND_M / 2 for w in recent):
            trail.append((time_s, where.copy()))
        while trail and trail[0][0] < time_s - _TRAIL_S:
            trail.popleft()

    @property
    def body_position(self) -> np.ndarray:
        """Mean of the legs' estimated positions [m]."""
        return 0.5 * (self.legs["left"].position + self.legs["right"].position)

    @property
    def last_measured_s(self) -> float:
        """When either leg last had a measurement [s]."""
        return max(leg.updated_s for leg in self.legs.values())

    @property
    def stoppable(self) -> set[str]:
        """The legs that may take a candidate as having stopped at this scan."""
        return set(self._stoppable)

    def predict(self, time_s: float) -> None:
        """Predict both legs to ``time_s`` (step 1 of the module docstring)."""
        p = self.parameters
        previous = self._stage.current(time_s)
        walking = float(np.hypot(*self._smoothed_velocity)) > _WALKING_MPS  # as its legs say
        for side, leg in self.legs.items():
            phase = previous.phase(side, time_s)
            u = (
                seed_acceleration_input(self.direction, phase, previous.a_ave_mps2)
                if p.use_stage_input
                else np.zeros(2)
            )
            if p.decelerate_to_rest and walking and leg.updated_s >= leg.time_s:  # just measured
                u = _to_rest(u, leg.velocity, self.direction, time_s - leg.time_s)
            density = (
                p.filter.supporting_density_m2ps3
                if previous.idling is not None and previous.idling != side
                else p.filter.acceleration_density_m2ps3
            )
            leg.predict(time_s, u, density)
        self._previous = previous
        self._body = self.body_position
        # A foot lands ahead of the other one: only a leg last seen there may stop.
        ahead = {
            side
            for side, other in SIDE_PAIRS
            if float(np.dot(self.legs[side].x_post[:2] - self.legs[other].position, self.direction))
            > 0.0
        }
        self._stoppable = ahead if p.stop_hypothesis else set()
        # The leg behind a walking person is the next to swing.
        walking = self._walking(time_s)
        self._startable = set(SIDES) - ahead if p.start_hypothesis and walking else set()
        if (
            previous.idling is not None
            and previous.liftoff_s is not None
            and time_s - previous.liftoff_s < 0.5 * previous.idle_time_s
        ):
            # One foot swings at a time: the supporting foot stands at least until the
            # swinging one has passed it, half its swing time T_i after its lift-off. At 10 Hz
            # a supporting leg "starting" took the swinging foot's candidate as it passed
            # (the two legs one cluster the scan before) and the names swapped mid-swing.
            self._startable.discard(other(previous.idling))

    def _walking(self, time_s: float) -> bool:
        """Whether the person walks: its smoothed velocity, or just born walking."""
        return (
            float(np.hypot(*self._smoothed_velocity)) > _WALKING_MPS
            or time_s <= self._walking_until_s
        )

    def may_take(self, side: str, candidate: LegCandidate, background_since_s: float) -> bool:
        """Whether a leg may take a candidate at all (search radius, background hold).

        A candidate on background (``background_since_s`` finite: when its background began)
        goes only to a leg last measured within :attr:`AssociationParameters.hold_m` of it,
        at most :attr:`AssociationParameters.hold_s` ago, that stood there since before the
        background began, or whose person had a leg there when it began (its own background:
        a person who steps about one spot for seconds): a person who stopped, not furniture.
        The search radius and the lateral limit are from the body as predicted at this scan.
        """
        association = self.association
        offset = candidate.position - self._body
        if float(np.hypot(*offset)) > association.search_radius_m:
            return False
        if self._walking(self.legs[side].time_s):
            lateral = abs(self.direction[0] * offset[1] - self.direction[1] * offset[0])
            if lateral > association.max_lateral_m:
                return False
        leg = self.legs[side]
        where, when = self._measured[side]
        reach = association.max_leg_speed_mps * (leg.time_s - when) + association.jump_slack_m
        if float(np.hypot(*(candidate.position - where))) > reach:
            return False
        if not np.isfinite(background_since_s):
            return True
        held = leg.time_s - leg.updated_s <= association.hold_s
        anchor, since = self._anchors[side]
        return (
            held
            and float(np.hypot(*(candidate.position - anchor))) <= association.hold_m
            and (
                background_since_s >= since - association.hold_margin_s
                or self._was_at(candidate.position, background_since_s)
            )
        )

    def _was_at(self, point: np.ndarray, time_s: float) -> bool:
        """Whether a leg of this person was measured near ``point`` when ``time_s`` came.

        A background that began where this person then stood is its own: a person who steps
        about one spot for seconds makes it background before either foot has stood still.
        """
        if not self._trail:
            return False
        times = np.fromiter((t for t, _ in self._trail), dtype=float, count=len(self._trail))
        near_then = np.abs(times - time_s) <= _OWN_BACKGROUND_S
        if not near_then.any():
            return False
        where = np.array([w for (t, w), k in zip(self._trail, near_then, strict=True) if k])
        return bool((np.hypot(*(where - point).T) <= _OWN_BACKGROUND_M).any())

    def costs(
        self, candidates: list[LegCandidate], background: list[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """d² of each candidate for the left and the right leg (step 2), and how it came.

        ``background`` gives, per candidate, when its background began (``inf``: none).

        Returns:
            (cost, mode), each of shape (2, len(candidates)); a candidate the leg may not
            take costs ``inf``; ``mode`` is :data:`MOVING`, :data:`STOPPED` (the leg takes it
            as having stopped) or :data:`STARTED` (as having begun its swing).
        """
        gate = self.association.gate
        cost = np.full((2, len(candidates)), np.inf)
        mode = np.full((2, len(candidates)), MOVING, dtype=np.int8)
        # The search radius first, for all at once: in a furnished room most candidates are
        # far from this person (may_take asks it again, the same way, of the few left).
        if candidates:
            offsets = np.array([c.position for c in candidates]) - self._body
            within = np.hypot(offsets[:, 0], offsets[:, 1]) <= self.association.search_radius_m
            near = [j for j in range(len(candidates)) if within[j]]
        else:
            near = []
        for row, side in enumerate(SIDES):
            allowed = [j for j in near if self.may_take(side, candidates[j], background[j])]
            if not allowed:
                continue
            leg = self.legs[side]
            c, h = leg_costs(leg, [candidates[j] for j in allowed], gate, side in self._stoppable)
            cost[row, allowed] = c
            mode[row, allowed] = np.where(h, STOPPED, MOVING)
            if side not in self._startable:
                continue
            for j, value in zip(allowed, c, strict=True):
                if value > gate:
                    started = leg.started_mahalanobis2(
                        candidates[j].position,
                        self.direction,
                        self.parameters.start_speed_sigma_mps,
                    )
                    if started < value:
                        cost[row, j], mode[row, j] = started, STARTED
        return cost, mode

    def correct(
        self,
        time_s: float,
        candidates: list[LegCandidate],
        assignment: dict[str, int | None],
        stopped: set[str],
        background: list[bool] | None = None,
        started: set[str] | frozenset[str] = frozenset(),
    ) -> PedestrianEstimate:
        """Update with the assigned candidates (step 3) and return the estimate.

        ``stopped`` and ``started`` name the legs that take theirs as having stopped or begun
        a swing; ``background`` says which candidates lie on background (default: none).
        """
        p = self.parameters
        legs = self.legs
        previous = self._previous if self._previous is not None else self._stage.current(time_s)
        hidden: dict[str, bool] = {}
        nis: dict[str, float] = {}
        observed: dict[str, np.ndarray | None] = dict.fromkeys(SIDES)
        for side, index in assignment.items():
            hidden[side] = index is None
            if index is None:
                nis[side] = float("nan")
                continue
            if not candidates[index].merged:
                observed[side] = candidates[index].position
            if side in stopped:
                legs[side].stop(p.stop_velocity_sigma_mps)
            elif side in started:
                legs[side].start(self.direction, p.start_speed_sigma_mps, p.stop_velocity_sigma_mps)
            where = candidates[index].position
            self.on_background[side] = bool(background[index]) if background else False
            legs[side].update(where)
            self._note_measured(side, where, time_s)
            nis[side] = legs[side].nis
        self._rejoin(hidden, time_s)
        idling = previous.idling
        if self._check_sides(hidden, observed, time_s):  # rename everything that is kept by side
            idling = other(idling) if idling is not None else None
            hidden, nis, observed = _swapped(hidden), _swapped(nis), _swapped(observed)
            self._stage.swap_sides()
        # The supporting foot is at rest (the seed's model: its velocity is zero since landing)
        # — as far as anyone knows: not after a whole swing's time unseen.
        longest_swing = p.stage.idle_time_range_s[1]
        for side, leg in legs.items():
            if idling is not None and idling != side and time_s - leg.updated_s <= longest_swing:
                leg.update_zero_velocity(p.zero_velocity_sigma_mps)
        velocity = 0.5 * (legs["left"].velocity + legs["right"].velocity)
        # The walking direction from the body's velocity smoothed over a step: neither a
        # heel strike's step back of the measured centre nor a fresh leg's noise turns it.
        weight = min(1.0, max(0.0, time_s - self._smoothed_s) / _DIRECTION_TAU_S)
        self._smoothed_velocity = self._smoothed_velocity + weight * (
            velocity - self._smoothed_velocity
        )
        self._smoothed_s = time_s
        if float(np.hypot(*self._smoothed_velocity)) > 0.2:
            self.direction = self._smoothed_velocity / np.hypot(*self._smoothed_velocity)
        stage = self._stage.update(
            time_s,
            {side: leg.position for side, leg in legs.items()},
            {side: leg.velocity for side, leg in legs.items()},
            self.direction,
            {side: not hidden[side] for side in legs},
            observed,
        )
        if stage.landing is not None and stage.landing.confidence is not None:
            # A foot found standing is at rest from its landing on, not from the next scan's
            # update: at 10 Hz a filter still moving back at 2.6 m/s (the heel strike's step
            # back of the centre) predicted the landed foot 0.26 m behind, and the other leg
            # took it. Only a landing tested against the swing going on (the change rule's,
            # with its confidence): the seed's speed rule lands a leg whose filtered speed
            # dipped, which at 7.5 Hz is often a swing's pause as the cut passes from foot to
            # shank, and stopping it there lost a walker 4 m away in a real log.
            legs[stage.landing.side].update_zero_velocity(p.zero_velocity_sigma_mps)
        self.estimate = PedestrianEstimate(
            time_s=time_s,
            legs={
                side: LegEstimate(leg.position, leg.velocity, leg.P.copy(), hidden[side])
                for side, leg in legs.items()
            },
            stage=stage,
            body_position=self.body_position,
            body_velocity=velocity,
            nis=nis,
            person_id=self.person_id,
        )
        self.estimate.body_position.setflags(write=False)
        self.estimate.body_velocity.setflags(write=False)
        return self.estimate

    def _check_sides(
        self, hidden: dict[str, bool], observed: dict[str, np.ndarray | None], time_s: float
    ) -> bool:
        """Swap the legs' names when the left one is right of the walking line.

        A person born from one cluster (far away, or one leg behind the other) has names that
        are a guess: the first scan that measures both legs apart names them. After that the
        left one must stay right of the line for :data:`_SWAP_S` (since the last scan it was
        not): a time, not a number of scans, so that a scanner at 10 Hz renames a swapped
        pair within three scans as one at 75 Hz does within twenty — counted in scans, a pair
        swapped by the association at 10 Hz stayed swapped for seconds, any scan with the legs
        side by side starting the count again.
        """
        legs = self.legs
        offset = legs["left"].position - legs["right"].position
        lateral = self.direction[0] * offset[1] - self.direction[1] * offset[0]
        apart = all(not hidden[s] and observed[s] is not None for s in SIDES)
        if not self.sides_known and apart and abs(lateral) > _SIDE_MARGIN_M:
            self.sides_known = True
            self._wrong_since_s = time_s  # named now: right (or made so) at this scan
            if lateral < 0.0:
                self._swap_names()
                return True
            return False
        if lateral >= -_SIDE_MARGIN_M:
            self._wrong_since_s = time_s  # the last scan not on the wrong side
            return False
        if time_s - self._wrong_since_s >= _SWAP_S - 1e-9:
            self._swap_names()
            self._wrong_since_s = time_s
            return True
        return False

    def _swap_names(self) -> None:
        legs = self.legs  # in place: callers hold this dict
        legs["left"], legs["right"] = legs["right"], legs["left"]
        self._anchors = _swapped(self._anchors)
        self._measured = _swapped(self._measured)
        self.on_background = _swapped(self.on_background)

    def _rejoin(self, hidden: dict[str, bool], time_s: float) -> None:
        """Restart a hidden leg at the seen one when the two are impossibly far apart."""
        legs = self.legs
        left, right = legs["left"], legs["right"]
        if float(np.hypot(*(left.position - right.position))) <= (
            self.parameters.max_leg_separation_m
        ):
            return
        for lost, seen in SIDE_PAIRS:
            if hidden[lost] and not hidden[seen]:
                legs[lost] = LegFilter(legs[seen].position, time_s, legs[lost].parameters)
                self._measured[lost] = (legs[seen].position, -np.inf)  # a guess, as at birth
                legs[lost].hidden_steps = 1
                return


def _to_rest(u: np.ndarray, velocity: np.ndarray, direction: np.ndarray, dt_s: float) -> np.ndarray:
    """A decelerating input ``u`` (against ``direction``) cut to bring the leg to rest.

    Over ``dt_s`` it slows the leg's velocity along ``u`` to zero at most and never reverses
    it; an accelerating input, or none, is unchanged.
    """
    if float(np.dot(u, direction)) >= 0.0 or dt_s <= 0.0:
        return u
    opposing = -float(np.dot(velocity, u))  # > 0 while the leg still moves forward
    if opposing <= 0.0:
        return np.zeros(2)
    return u * min(1.0, opposing / (float(np.dot(u, u)) * dt_s))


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
