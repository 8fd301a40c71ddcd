"""The backward extension: offline, each person carried back through the scans before its first.

Online a person is confirmed only from walking evidence (:mod:`estimation.initiation`), so the
scans before it walked — standing at a log's start, shuffling about one spot, the evidence
window itself — have no row. A log read whole knows more: from its first online row each
person is run back through the earlier scans **in reversed time** (τ = −t), by the same
person model (:class:`~estimation.person.Person`) and the same association, over all of each
scan's candidates. A walk reversed is a walk the other way: the person starts with its legs'
velocities and its direction negated and its legs' names swapped (its left leg is right of
the reversed walking line); each estimate is turned back (:func:`forward`): names and
velocities back, a swing's halves swapped (its acceleration is its deceleration reversed).
Its landings are lift-offs forward and are dropped; its lift-offs are landings forward, each
put on the row nearest its time (offline, a landing is known at once). Rows are flagged
``retrodicted``.

What the log as a whole shows decides what is furniture
(:class:`~estimation.background.LogFreeSpace`): a candidate is background when its place was
hit in a share :attr:`BackwardParameters.furniture_share` of the scans that saw it and for
:attr:`BackwardParameters.furniture_min_s` in all — a chair, a table's edge the beams graze now
and then, a chair that stood for a third of a log before it was pushed (positive_5) — or when
the map learned by the end of the log holds it
(:meth:`~estimation.background.StaticWorldModel.occupied_since`) and its place was never
**vacated**, seen free for :attr:`BackwardParameters.vacated_s` on end: the place a person
stood in and left is, a chair's leg is not. The pass stops

- when no leg was measured for :attr:`~estimation.deletion.DeletionParameters.max_unseen_s`,
  or both legs' σ exceeds ``death_sigma_m`` (as the online deletion);
- when the person meets another one (a predicted leg within
  :attr:`~estimation.initiation.InitiationParameters.exclusion_m` of another person's measured
  leg): the scans before are that person's — an id the tracker switched, or two people apart;
  candidates that near another person are not taken either;
- when a measured leg (either: one cluster seen takes the two names in turn) has stood within
  :attr:`BackwardParameters.still_m` of one spot for :attr:`BackwardParameters.max_still_s`:
  a walker's foot stands for a stance, a shuffler's for a second or so, and a person who walks
  off after a pause keeps the pause; but a thing that stood for long before it moved cannot be
  told by its returns from a chair that was pushed (on positive_5 a walker pushes a chair
  15 cm, and the chair's old place is vacated), and walking is the evidence of a person.

On the shared real logs this finds the person who shuffles about one spot for 3 s at the start
of positive_1 before walking off (hand-labelled legs found 88 → 98 %).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from biped.gait import SIDES, Stage, other
from common.checks import check_in_range
from estimation.association import AssociationParameters
from estimation.background import LogFreeSpace, StaticWorldModel
from estimation.landing import Landing
from estimation.legs import LegCandidate
from estimation.person import LegEstimate, PedestrianEstimate, Person, PersonParameters
from estimation.stage import StageState

__all__ = ["BackwardExtension", "BackwardParameters", "forward"]

Associate = Callable[
    [list[Person], float, list[LegCandidate], list[float], list[bool], set[int]],
    list[PedestrianEstimate],
]
"""The tracker's association and update: (persons, time, candidates, background since,
on background, taken) → one estimate per person."""


@dataclass(frozen=True)
class BackwardParameters:
    """How far back the backward extension carries a person.

    Attributes:
        enabled: Run it (off: the offline rows are the online ones).
        vacated_s: A place seen free this long on end was not furniture [s], in (0, 60].
        furniture_share: A place hit in this share of the scans that saw it, and for
            ``furniture_min_s`` in all, is furniture [-], in (0, 1]: a chair, a table's edge the
            beams graze now and then, a chair that stood for a third of a log before it was
            pushed.
        furniture_min_s: ... for this long in all [s], in [0, 600]: longer than a foot
            stands, so that in a short log the spot a walker started from is not furniture.
        max_still_s: Stop where a measured leg has stood on one spot this long [s], in
            (0, 60].
        still_m: A leg within this of a spot stands on it [m], in (0, 1].
        still_gap_s: A spot no leg was measured on for this long is left [s], in (0, 10].
    """

    enabled: bool = True
    vacated_s: float = 1.0
    furniture_share: float = 0.2
    furniture_min_s: float = 4.0
    max_still_s: float = 2.0
    still_m: float = 0.1
    still_gap_s: float = 0.5

    def __post_init__(self) -> None:
        check_in_range("vacated_s", self.vacated_s, 0.0, 60.0, "s", open_low=True)
        check_in_range("furniture_share", self.furniture_share, 0.0, 1.0, open_low=True)
        check_in_range("furniture_min_s", self.furniture_min_s, 0.0, 600.0, "s")
        check_in_range("max_still_s", self.max_still_s, 0.0, 60.0, "s", open_low=True)
        check_in_range("still_m", self.still_m, 0.0, 1.0, "m", open_low=True)
        check_in_range("still_gap_s", self.still_gap_s, 0.0, 10.0, "s", open_low=True)


_MIN_STEP_S = 0.25  # two landings of a walker are at least this far apart (a brisk 2 steps/s)

_REVERSED_STAGE = {
    Stage.DOUBLE_SUPPORT: Stage.DOUBLE_SUPPORT,
    Stage.RIGHT_SWING_ACCELERATING: Stage.LEFT_SWING_DECELERATING,
    Stage.RIGHT_SWING_DECELERATING: Stage.LEFT_SWING_ACCELERATING,
    Stage.LEFT_SWING_ACCELERATING: Stage.RIGHT_SWING_DECELERATING,
    Stage.LEFT_SWING_DECELERATING: Stage.RIGHT_SWING_ACCELERATING,
}
"""A stage in reversed time, named forward: the names swap (the reversed person's left leg is
the right one) and so do a swing's halves."""


class BackwardExtension:
    """Carries persons back through a log's earlier scans (module docstring).

    Args:
        log: Per scan, in time order: its time [s] and its leg candidates.
        free: The log's free space.
        world: The background map as the whole log taught it.
        associate: The tracker's association and update.
        person: The person model.
        association: Its gates.
        exclusion_m: Another person's leg this near stops the pass [m].
        max_unseen_s: No leg measured this long stops it [s].
        death_sigma_m: Both legs' σ above this stops it [m].
        parameters: Its own limits.
    """

    def __init__(
        self,
        log: list[tuple[float, list[LegCandidate]]],
        free: LogFreeSpace,
        world: StaticWorldModel,
        associate: Associate,
        person: PersonParameters,
        association: AssociationParameters,
        *,
        exclusion_m: float,
        max_unseen_s: float,
        death_sigma_m: float,
        parameters: BackwardParameters | None = None,
    ) -> None:
        self.parameters = parameters if parameters is not None else BackwardParameters()
        self._log = log
        self._free = free
        self._world = world
        self._associate = associate
        self._person = person
        self._association = association
        self._exclusion_m = exclusion_m
        self._max_unseen_s = max_unseen_s
        self._death_sigma_m = death_sigma_m
        self._background: dict[int, list[float]] = {}  # per scan, once for every person

    def rows(self, per_scan: list[list[PedestrianEstimate]]) -> list[list[PedestrianEstimate]]:
        """Per scan, the rows given with each person's backward rows added, by person id."""
        rows = [list(scan_rows) for scan_rows in per_scan]
        if not self.parameters.enabled:
            return rows
        first: dict[int, int] = {}
        for k, scan_rows in enumerate(rows):
            for estimate in scan_rows:
                if estimate.seen:
                    first.setdefault(estimate.person_id, k)
        for person_id in sorted(first):
            k0 = first[person_id]
            start = next(e for e in rows[k0] if e.person_id == person_id and e.seen)
            after = next(
                (
                    e.stage.landing.side
                    for scan_rows in rows[k0:]
                    for e in scan_rows
                    if e.person_id == person_id and e.stage.landing is not None
                ),
                None,
            )
            for k, estimate in self.extend(start, k0, rows, after):
                rows[k].append(estimate)
        for scan_rows in rows:
            scan_rows.sort(key=lambda e: e.person_id)
        return rows

    def _background_of(self, k: int) -> list[float]:
        """Per candidate of scan ``k``, when its background began, in reversed time.

        ``inf`` for none. Background as the whole log shows it (module docstring) has been
        there since the reversed stream began, −t of the log's last scan: no leg of a person
        carried back stood there before, so none takes it (the person model's hold rule,
        :meth:`~estimation.person.Person.may_take`, compares times of its own stream).
        """
        if k not in self._background:
            candidates = self._log[k][1]
            furniture = [np.isfinite(b) for b in self._world.occupied_since(candidates)]
            if candidates:
                p = self.parameters
                middles = np.array([c.points[len(c.points) // 2] for c in candidates])
                run, share, held = self._free.summary(middles, at=k)
                furniture = [
                    bool(
                        (h >= p.furniture_share and s >= p.furniture_min_s)
                        or (f and r < p.vacated_s - 1e-9)
                    )
                    for f, r, h, s in zip(furniture, run, share, held, strict=True)
                ]
            always = -self._log[-1][0]
            self._background[k] = [always if f else np.inf for f in furniture]
        return self._background[k]

    def extend(
        self,
        start: PedestrianEstimate,
        k0: int,
        rows: list[list[PedestrianEstimate]],
        next_landing_side: str | None = None,
    ) -> list[tuple[int, PedestrianEstimate]]:
        """The person of row ``start`` (at scan ``k0``) carried back: (scan index, row) pairs.

        ``rows`` holds every person's rows per scan (the others' bound this one's pass); the
        pairs run back to the earliest scan a leg was measured at. ``next_landing_side``: the
        side of the person's first landing from ``start`` on, if any: the feet alternate, so
        the landings carried back must too (a supporting foot's jitter lifts it off in reversed
        time now and then; on the simulator's first step from standing at 75 Hz, three times).
        """
        p = self.parameters
        reach = self._exclusion_m
        legs = start.legs
        speed = float(np.hypot(*start.body_velocity))
        person = Person(
            start.person_id,
            (legs["right"].position, legs["left"].position),
            -start.time_s,
            self._person,
            self._association,
            direction=-start.body_velocity / speed if speed > 1e-9 else None,
            speed_mps=speed,
        )
        for reversed_side, side in (("left", "right"), ("right", "left")):
            person.legs[reversed_side].x[2:] = -legs[side].velocity
        out: list[tuple[int, PedestrianEstimate]] = []
        kept = 0  # rows up to the earliest seen one
        last_seen = -start.time_s
        spots = _Spots(p.still_m, p.still_gap_s, p.max_still_s)
        spots.stood(last_seen, [leg.position for leg in legs.values() if not leg.hidden])
        landings: list[Landing] = []
        lifted: float | None = None
        for k in range(k0 - 1, -1, -1):
            t, candidates = self._log[k]
            others = [
                leg.position
                for e in rows[k]
                if e.person_id != start.person_id
                for leg in e.legs.values()
                if not leg.hidden
            ]
            person.predict(-t)
            if any(
                float(np.hypot(*(leg.position - o))) <= reach
                for leg in person.legs.values()
                for o in others
            ):
                break  # it meets another person: the scans before are that person's
            taken = {
                j
                for j, c in enumerate(candidates)
                if any(float(np.hypot(*(c.position - o))) <= reach for o in others)
            }
            background = self._background_of(k)
            flags = [bool(np.isfinite(b)) for b in background]
            (estimate,) = self._associate([person], -t, candidates, background, flags, taken)
            row = forward(estimate, t)
            out.append((k, row))
            liftoff = estimate.stage.liftoff_s
            if liftoff is not None and estimate.stage.idling is not None and liftoff != lifted:
                lifted = liftoff  # a lift-off in reversed time is a landing forward
                side = other(estimate.stage.idling)
                landings.append(Landing(-liftoff, side, row.legs[side].position.copy()))
            if not estimate.seen:
                if (
                    -t - last_seen > self._max_unseen_s
                    or min(leg.position_sigma_m for leg in person.legs.values())
                    > self._death_sigma_m
                ):
                    break
                continue
            last_seen, kept = -t, len(out)
            if spots.stood(-t, [leg.position for leg in row.legs.values() if not leg.hidden]):
                break  # a foot stood here for long before: not a walker's pause
        out = out[:kept]
        # Each landing at the row nearest its time (offline, it is known at once); latest first,
        # the sides alternating, a step apart.
        expected, later = next_landing_side, start.time_s + _MIN_STEP_S
        for landing in sorted(landings, key=lambda landing: -landing.time_s):
            if not out or not (out[-1][1].time_s <= landing.time_s <= start.time_s):
                continue
            if landing.side == expected or later - landing.time_s < _MIN_STEP_S:
                continue
            expected, later = landing.side, landing.time_s
            n = min(range(len(out)), key=lambda i: abs(out[i][1].time_s - landing.time_s))
            k, row = out[n]
            stage = dataclasses.replace(row.stage, landing=landing, last_landing=landing)
            out[n] = (k, dataclasses.replace(row, stage=stage))
        return out


class _Spots:
    """The spots the measured legs stood on, and for how long (either leg, any name)."""

    def __init__(self, radius_m: float, gap_s: float, longest_s: float) -> None:
        self._radius_m, self._gap_s, self._longest_s = radius_m, gap_s, longest_s
        self._spots: list[tuple[np.ndarray, float, float]] = []  # (where, first, last time)

    def stood(self, time_s: float, measured: list[np.ndarray]) -> bool:
        """Note the legs measured at ``time_s``; whether one stood on a spot too long.

        Times may run either way (the backward pass feeds reversed time).
        """
        spots = [s for s in self._spots if abs(time_s - s[2]) <= self._gap_s]
        for where in measured:
            near = [
                k
                for k, (spot, _, _) in enumerate(spots)
                if float(np.hypot(*(where - spot))) <= self._radius_m
            ]
            if near:
                spot, first, _ = spots[near[0]]
                spots[near[0]] = (spot, first, time_s)
            else:
                spots.append((where, time_s, time_s))
        self._spots = spots
        return any(abs(last - first) > self._longest_s for _, first, last in spots)


def forward(estimate: PedestrianEstimate, time_s: float) -> PedestrianEstimate:
    """A reversed-time estimate, at ``time_s``, as the forward row it stands for.

    Its legs' names and velocities turned back, its stage as :data:`_REVERSED_STAGE` names it;
    its landings are lift-offs forward and are dropped, its next landing unknown.
    """
    legs = {
        side: LegEstimate(leg.position.copy(), -leg.velocity, leg.covariance.copy(), leg.hidden)
        for side, leg in zip(SIDES, (estimate.legs["right"], estimate.legs["left"]), strict=True)
    }
    s = estimate.stage
    stage = StageState(
        idling=None if s.idling is None else other(s.idling),
        stage=_REVERSED_STAGE[Stage(s.stage)],
        seed_stage=_REVERSED_STAGE[Stage(s.seed_stage)],
        landing=None,
        last_landing=None,
        next_landing_s=float("nan"),
        idle_time_s=s.idle_time_s,
        stride_m=s.stride_m,
        cycle_s=s.cycle_s,
        a_ave_mps2=s.a_ave_mps2,
        liftoff_s=None,
    )
    velocity = -estimate.body_velocity
    velocity.setflags(write=False)
    return PedestrianEstimate(
        time_s=time_s,
        legs=legs,
        stage=stage,
        body_position=estimate.body_position,
        body_velocity=velocity,
        nis={"left": estimate.nis["right"], "right": estimate.nis["left"]},
        person_id=estimate.person_id,
        retrodicted=True,
    )
