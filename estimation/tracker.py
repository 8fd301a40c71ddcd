"""The tracker: scans in, one :class:`PedestrianEstimate` per person per scan out.

The data path visits each part once per scan, in this order (Stone Soup's split of a tracker):

1. **detection** — leg candidates from range jumps and width gates (:mod:`estimation.legs`);
2. **background** — which candidates lie on the static world learned so far
   (:mod:`estimation.background`);
3. **prediction** — every person's two legs (:meth:`Person.predict`);
4. **association** — candidates to the legs of all persons at once, χ²-gated, least total d²
   (:func:`~estimation.association.assign`); then a leg hidden for 3 scans or more may take the
   nearest free candidate within :attr:`AssociationParameters.reacquire_m`; a swinging leg may
   take a candidate as having stopped (its heel strike), the standing leg behind one ahead of
   it as having begun its swing (its toe-off: :attr:`TrackerParameters.start_hypothesis`);
5. **update** — each person's filters, stage machine and landings (:meth:`Person.correct`);
6. **initiation** — new persons from walking evidence among the free foreground candidates
   (:mod:`estimation.initiation`; a single cluster must also stand where the world model saw
   empty space, :meth:`StaticWorldModel.seen_free`, and not where its beams had long been
   hitting, :meth:`StaticWorldModel.hit_since`); a new person born from two clusters
   starts where its evidence window started and is replayed through the window's candidates
   (its filters, stage and landings have seen the walk so far, as a batch initialisation
   would), then associated and updated at this scan; its estimates at the replayed scans
   are kept in :attr:`MultiPersonTracker.retrodicted`;
7. **mapping** — the scan teaches the background map;
8. **deletion** — persons lost, unseen too long or duplicated (:mod:`estimation.deletion`).

Offline (a log read whole, ``MultiPersonTracker(offline=True)``), :meth:`MultiPersonTracker.
offline_rows` adds what only the scans after can tell: each person carried back from its first
row through the scans before it (:mod:`estimation.backward`). It supersedes
:attr:`MultiPersonTracker.retrodicted` (the evidence window replayed through the hypothesis'
own candidates only: one cluster, for a hypothesis born of one, so both legs on it): on the
hand-labelled real logs, labels found 94 → 98 % (positive_1).

:class:`MultiPersonTracker` returns every person; :class:`PedestrianTracker` is the one-person
view for existing users (the person nearest the sensor). With ``use_stage_input=False`` the
same tracker runs the constant-velocity baseline (u = 0). The tracker sees scans and the sensor
pose only, never ground truth. :meth:`TrackerParameters.to_toml` and
:meth:`TrackerParameters.from_toml` write and read every parameter as TOML.
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from estimation.association import AssociationParameters, assign
from estimation.background import BackgroundParameters, LogFreeSpace, StaticWorldModel
from estimation.backward import BackwardExtension, BackwardParameters
from estimation.config import from_mapping, to_toml
from estimation.deletion import DeletionParameters, PersonDeleter
from estimation.errors import TimestampError
from estimation.initiation import Birth, InitiationParameters, PersonInitiator
from estimation.kalman import FilterParameters
from estimation.legs import DetectorParameters, LegCandidate, detect_legs
from estimation.person import (
    STARTED,
    STOPPED,
    LegEstimate,
    PedestrianEstimate,
    Person,
    PersonParameters,
)
from estimation.stage import SIDES, StageParameters
from robot.laser import Scan

__all__ = [
    "LegEstimate",
    "MultiPersonTracker",
    "PedestrianEstimate",
    "PedestrianTracker",
    "TimestampError",
    "TrackerParameters",
    "nearest_person",
]


@dataclass(frozen=True)
class TrackerParameters:
    """Everything the tracker can be tuned by.

    Attributes:
        detector: Segmentation and width gates.
        background: How the static world is learned.
        association: Gates.
        initiation: Walking evidence that starts a person.
        deletion: When a person is deleted.
        backward: How far back :meth:`MultiPersonTracker.offline_rows` carries a person.
        filter: Noise levels of each leg's filter.
        stage: Thresholds, priors and the A_ave form.
        use_stage_input: The seed's acceleration input (``True``) or the constant-velocity
            baseline (``False``).
        decelerate_to_rest: The seed's decelerating input stops a walking person's leg,
            just measured, at rest (``True``, the corrected form) or drives it on backwards as
            written (``False``; :class:`~estimation.person.PersonParameters`).
        zero_velocity_sigma_mps: σ of the supporting leg's zero-velocity update [m/s]
            (:class:`~estimation.person.PersonParameters`).
        max_leg_separation_m: Two feet of one walker are never farther apart [m].
        stop_hypothesis: Let a leg take a candidate outside its gate as having stopped.
        stop_velocity_sigma_mps: σ of the velocity of a leg restarted at rest [m/s].
        start_hypothesis: Let the leg behind a walking person take a candidate ahead of it
            as having begun its swing.
        start_speed_sigma_mps: σ of the speed a started leg left at [m/s].
        guessed_leg_sigma_m: σ of the first leg positions of a person born from one cluster
            [m].
    """

    detector: DetectorParameters = field(default_factory=DetectorParameters)
    background: BackgroundParameters = field(default_factory=BackgroundParameters)
    association: AssociationParameters = field(default_factory=AssociationParameters)
    initiation: InitiationParameters = field(default_factory=InitiationParameters)
    deletion: DeletionParameters = field(default_factory=DeletionParameters)
    backward: BackwardParameters = field(default_factory=BackwardParameters)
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
        self.person  # noqa: B018 — validates the person-level fields

    @property
    def person(self) -> PersonParameters:
        """The two-leg model's parameters."""
        return PersonParameters(
            filter=self.filter,
            stage=self.stage,
            use_stage_input=self.use_stage_input,
            decelerate_to_rest=self.decelerate_to_rest,
            zero_velocity_sigma_mps=self.zero_velocity_sigma_mps,
            max_leg_separation_m=self.max_leg_separation_m,
            stop_hypothesis=self.stop_hypothesis,
            stop_velocity_sigma_mps=self.stop_velocity_sigma_mps,
            start_hypothesis=self.start_hypothesis,
            start_speed_sigma_mps=self.start_speed_sigma_mps,
            guessed_leg_sigma_m=self.guessed_leg_sigma_m,
        )

    def to_toml(self) -> str:
        """Every parameter as a TOML document (:meth:`from_toml` reads it back)."""
        return to_toml(self, "pedlab tracker parameters (pedlab track --params FILE.toml)")

    @classmethod
    def from_toml(cls, text: str) -> TrackerParameters:
        """Parameters from a TOML document; fields it leaves out keep their defaults.

        Raises:
            ValueError: If the text is not TOML, names an unknown field (the message lists
                the valid ones) or gives a value out of its range.
        """
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"not valid TOML: {err}") from err
        return from_mapping(cls, data)


class MultiPersonTracker:
    """Tracks every walking person in a stream of scans (module docstring).

    Args:
        parameters: Tuning; the defaults are the seed's filter with A_ave as eq. 13 writes it.
        offline: Keep every scan's candidates and rows, for :meth:`offline_rows`.
    """

    def __init__(
        self, parameters: TrackerParameters | None = None, *, offline: bool = False
    ) -> None:
        self.parameters = parameters if parameters is not None else TrackerParameters()
        p = self.parameters
        self._person_parameters = p.person
        self.world = StaticWorldModel(p.background)
        self._initiator = PersonInitiator(p.initiation)
        self._deleter = PersonDeleter(p.deletion)
        self.persons: list[Person] = []
        self._next_id = 1
        self._last_time: float | None = None
        self._scan_times: deque[float] = deque()  # for the retrodiction's coasting rows
        self.candidates: list[LegCandidate] = []
        self.background: list[bool] = []
        self.retrodicted: list[PedestrianEstimate] = []
        """The persons confirmed at the last scan, at the earlier scans of their evidence
        (oldest first, flagged ``retrodicted``): what an offline user of a log may add to the
        scans before, and an online one ignores."""
        self._log: list[tuple[Scan, list[LegCandidate], list[PedestrianEstimate]]] | None = (
            [] if offline else None
        )

    def step(self, scan: Scan) -> list[PedestrianEstimate]:
        """Process one scan; returns the estimate of each person tracked at it, by id.

        Raises:
            TimestampError: If the scan is older than the previous one.
        """
        p = self.parameters
        t = float(scan.stamp_s)
        if self._last_time is not None and t < self._last_time:
            raise TimestampError(
                f"scan stamp {t!r} s is before the previous scan's {self._last_time!r} s; "
                "scans must come in time order"
            )
        self._last_time = t
        self._scan_times.append(t)
        horizon = p.initiation.replay_s + p.initiation.window_s + 1.0
        while self._scan_times[0] < t - horizon:
            self._scan_times.popleft()
        self.retrodicted = []
        candidates = detect_legs(scan, p.detector)
        background = self.world.occupied_since(candidates)
        self.candidates = candidates
        self.background = [bool(np.isfinite(t)) for t in background]
        for person in self.persons:
            person.predict(t)
        taken: set[int] = set()
        estimates = self._associate_and_correct(
            self.persons, t, candidates, background, self.background, taken
        )
        free = [
            j
            for j, c in enumerate(candidates)
            if j not in taken and not self.background[j] and not self._near_a_person(c)
        ]
        births = self._initiator.update(
            t, [candidates[j] for j in free], self.world.seen_free, self.world.hit_since
        )
        for birth in births:
            person = self._born(birth, t)
            person.predict(t)
            estimates += self._associate_and_correct(
                [person], t, candidates, background, self.background, taken
            )
            self.persons.append(person)
        self.world.update(scan)
        self.persons = self._deleter.survivors(self.persons, t)
        estimates.sort(key=lambda e: e.person_id)
        if self._log is not None:
            self._log.append((scan, candidates, list(estimates)))
        return estimates

    def offline_rows(self) -> list[list[PedestrianEstimate]]:
        """Per scan fed, every person's rows known after the last scan (module docstring).

        The online rows and the backward extension's (flagged ``retrodicted``), each scan's
        sorted by person id; rows where no leg was measured included
        (:attr:`PedestrianEstimate.seen`).

        Raises:
            RuntimeError: If the tracker was not made with ``offline=True``.
        """
        if self._log is None:
            raise RuntimeError("offline_rows needs MultiPersonTracker(offline=True)")
        p = self.parameters
        extension = BackwardExtension(
            [(float(scan.stamp_s), candidates) for scan, candidates, _ in self._log],
            LogFreeSpace([scan for scan, _, _ in self._log], p.background),
            self.world,
            self._associate_and_correct,
            self._person_parameters,
            p.association,
            exclusion_m=p.initiation.exclusion_m,
            max_unseen_s=p.deletion.max_unseen_s,
            death_sigma_m=p.deletion.death_sigma_m,
            parameters=p.backward,
        )
        return extension.rows([rows for _, _, rows in self._log])

    def _born(self, birth: Birth, time_s: float) -> Person:
        """A new person, started at its evidence window's first scan.

        It is replayed through the window's candidates up to, not including, this scan;
        :attr:`retrodicted` gets its rows from the hypothesis' oldest kept scan on.
        """
        history = birth.history
        start_s = history[0][0] if history else time_s
        person_id, self._next_id = self._next_id, self._next_id + 1
        person = self._person(birth, (birth.left, birth.right), start_s, person_id)
        self._replay(person, history[1:-1])
        # The rows: a person of their own, from the hypothesis' oldest scan, through every scan
        # since (coasting where the hypothesis was not matched, as a tracked person would);
        # the live person keeps the window's replay, so what the tracker reports online is
        # what it was without the older scans.
        legs, scans = (birth.left, birth.right), history[:-1]
        if birth.earlier and birth.earlier_legs is not None:
            legs, scans = birth.earlier_legs, birth.earlier + history[:-1]
        if scans:
            found = dict(scans)
            times = [s for s in self._scan_times if scans[0][0] < s < time_s]
            rows = self._person(birth, legs, scans[0][0], person_id)  # no row at its start
            self.retrodicted += self._replay(rows, tuple((s, found.get(s, ())) for s in times))
        if birth.current is not None:  # the replay only dated the rows: start afresh
            person = self._person(birth, birth.current, time_s, person_id)
        # Its probation (estimation.deletion) runs from now: the window already showed travel.
        person.born_s, person.birth_position = time_s, person.body_position
        person.birth_legs = tuple(leg.position.copy() for leg in person.legs.values())
        return person

    def _replay(
        self, person: Person, scans: tuple[tuple[float, tuple[LegCandidate, ...]], ...]
    ) -> list[PedestrianEstimate]:
        """Run a new person through its birth's scans; its estimates there, retrodicted."""
        rows = []
        for past_s, found in scans:
            person.predict(past_s)
            free = [float("inf")] * len(found)  # the initiator is fed free foreground only
            (past,) = self._associate_and_correct(
                [person], past_s, list(found), free, [False] * len(found), set()
            )
            rows.append(dataclasses.replace(past, retrodicted=True))
        return rows

    def _person(
        self, birth: Birth, legs: tuple[np.ndarray, np.ndarray], start_s: float, person_id: int
    ) -> Person:
        """A person of a birth, started from ``legs`` at ``start_s``."""
        return Person(
            person_id,
            legs,
            start_s,
            self._person_parameters,
            self.parameters.association,
            direction=birth.direction,
            speed_mps=birth.speed_mps,
            sides_known=birth.sides_known,
        )

    def _near_a_person(self, candidate: LegCandidate) -> bool:
        limit = self.parameters.initiation.exclusion_m
        return any(
            float(np.hypot(*(candidate.position - leg.position))) <= limit
            for person in self.persons
            for leg in person.legs.values()
        )

    def _associate_and_correct(
        self,
        persons: list[Person],
        time_s: float,
        candidates: list[LegCandidate],
        background: list[float],
        on_background: list[bool],
        taken: set[int],
    ) -> list[PedestrianEstimate]:
        """Assign the candidates not yet ``taken`` to the persons' legs, then update them.

        ``background`` gives per candidate when its background began (``inf``: none), and
        ``on_background`` whether it is background now.
        """
        association = self.parameters.association
        if not persons:
            return []
        rows = [person.costs(candidates, background) for person in persons]
        cost = np.vstack([c for c, _ in rows]).reshape(2 * len(persons), len(candidates))
        mode = np.vstack([m for _, m in rows]).reshape(cost.shape)
        if taken:
            cost[:, sorted(taken)] = np.inf
        best = assign(cost, association.gate)
        taken |= {j for j in best if j is not None}
        estimates = []
        for k, person in enumerate(persons):
            assignment = {side: best[2 * k + r] for r, side in enumerate(SIDES)}
            how = {
                side: int(mode[2 * k + r, assignment[side]])
                for r, side in enumerate(SIDES)
                if assignment[side] is not None
            }
            stopped = {side for side, m in how.items() if m == STOPPED}
            started = {side for side, m in how.items() if m == STARTED}
            stopped |= self._reacquire(person, candidates, background, assignment, taken)
            estimates.append(
                person.correct(time_s, candidates, assignment, stopped, on_background, started)
            )
        return estimates

    def _reacquire(
        self,
        person: Person,
        candidates: list[LegCandidate],
        background: list[float],
        assignment: dict[str, int | None],
        taken: set[int],
    ) -> set[str]:
        """Give a leg lost for a few scans the nearest free candidate within ``reacquire_m``.

        A foot that lands stops within a scan or two; its prediction can overshoot the χ² gate
        while its position σ is still small. The candidate where it landed is then the nearest.

        Returns:
            The stoppable legs that took theirs as having stopped: nearer where they were last
            measured than where they are predicted.
        """
        association = self.parameters.association
        stopped = set()
        stoppable = person.stoppable
        for side, index in assignment.items():
            leg = person.legs[side]
            if index is not None or leg.hidden_steps < 3:
                continue
            distances = [
                (float(np.hypot(*(c.position - leg.position))), j)
                for j, c in enumerate(candidates)
                if j not in taken and person.may_take(side, c, background[j])
            ]
            if distances and min(distances)[0] <= association.reacquire_m:
                nearest = min(distances)[1]
                assignment[side] = nearest
                taken.add(nearest)
                where = candidates[nearest].position
                if side in stoppable and leg.stopped_mahalanobis2(where) < leg.mahalanobis2(where):
                    stopped.add(side)
        return stopped


class PedestrianTracker:
    """The one-person view: the person nearest the sensor, from a :class:`MultiPersonTracker`.

    Args:
        parameters: Tuning; the defaults are the seed's filter with A_ave as eq. 13 writes it.
    """

    def __init__(self, parameters: TrackerParameters | None = None) -> None:
        self.tracker = MultiPersonTracker(parameters)

    @property
    def parameters(self) -> TrackerParameters:
        """The tracker's parameters."""
        return self.tracker.parameters

    @property
    def candidates(self) -> list[LegCandidate]:
        """The last scan's leg candidates."""
        return self.tracker.candidates

    @property
    def tracking(self) -> bool:
        """Whether a pedestrian is being tracked."""
        return bool(self.tracker.persons)

    def step(self, scan: Scan) -> PedestrianEstimate | None:
        """Process one scan; the nearest person's estimate, or ``None`` while there is none.

        Raises:
            TimestampError: If the scan is older than the previous one.
        """
        return nearest_person(self.tracker.step(scan), scan.sensor_pose[:2])


def nearest_person(
    estimates: list[PedestrianEstimate], xy: tuple[float, float] | np.ndarray
) -> PedestrianEstimate | None:
    """The person whose body is nearest ``xy`` (the lower id on a tie); ``None`` for nobody."""
    if not estimates:
        return None
    here = np.asarray(xy, dtype=float)
    return min(estimates, key=lambda e: (float(np.hypot(*(e.body_position - here))), e.person_id))
