"""Deletion: when a tracked person is no longer there.

A person is deleted when

- both legs' position σ exceed :attr:`DeletionParameters.death_sigma_m` (predicted so long that
  the estimate says nothing), or
- no leg has had a measurement for :attr:`DeletionParameters.max_unseen_s` (walked out of view,
  or a ghost), or
- none of its legs moved in the first :attr:`DeletionParameters.still_legs_s` after its birth
  (a walker moves a foot within a stance; furniture does not), or
- it did not keep walking through its probation: :attr:`DeletionParameters.probation_s` after
  its birth its body must be
  :attr:`DeletionParameters.probation_travel_m` from where it was born (walking evidence can be
  fooled at the start of a log, before the background is learned; furniture then stands still),
  or
- it stands on one leg: one leg unseen for :attr:`DeletionParameters.one_leg_s` while the
  other stands on background (a person who stops shows both legs; a track on a chair leg has
  lost its other leg), or
- it duplicates an older person: both its legs within :attr:`DeletionParameters.duplicate_m` of
  the other's (two births on one walker; the older keeps its id).

A person who stops walking is not deleted for stopping: its legs keep their candidates, even once
the background map has learned them (:mod:`estimation.background`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from biped.gait import SIDE_PAIRS, SIDES
from common.checks import check_in_range
from estimation.person import Person

__all__ = ["DeletionParameters", "PersonDeleter"]


@dataclass(frozen=True)
class DeletionParameters:
    """When a person is deleted.

    Attributes:
        death_sigma_m: Both legs' position σ above this [m], in (0, 10].
        max_unseen_s: No leg measured for this long [s], in (0, 60].
        duplicate_m: Both legs this near an older person's [m], in [0, 1].
        one_leg_s: How long one leg may be unseen while the other stands on background [s],
            in (0, 60].
        probation_s: How long after its birth a person must show it keeps walking [s], in
            [0, 60].
        probation_travel_m: How far from its birth position its body must be by then [m], in
            [0, 10].
        still_legs_s: A person none of whose legs (nor its body) has moved
            :attr:`still_legs_m` from where they were at its birth this long after it is
            deleted [s], in [0, 60] (0: not asked). A walker moves a foot within a stance;
            chair legs that flickered into walking evidence before the map knew them do not.
        still_legs_m: How far a leg must have moved by then [m], in [0, 1].
    """

    death_sigma_m: float = 0.9
    max_unseen_s: float = 1.0
    duplicate_m: float = 0.15
    one_leg_s: float = 1.0
    probation_s: float = 2.0
    probation_travel_m: float = 0.3
    still_legs_s: float = 0.8
    still_legs_m: float = 0.05

    def __post_init__(self) -> None:
        check_in_range("death_sigma_m", self.death_sigma_m, 0.0, 10.0, "m", open_low=True)
        check_in_range("max_unseen_s", self.max_unseen_s, 0.0, 60.0, "s", open_low=True)
        check_in_range("duplicate_m", self.duplicate_m, 0.0, 1.0, "m")
        check_in_range("one_leg_s", self.one_leg_s, 0.0, 60.0, "s", open_low=True)
        check_in_range("probation_s", self.probation_s, 0.0, 60.0, "s")
        check_in_range("probation_travel_m", self.probation_travel_m, 0.0, 10.0, "m")
        check_in_range("still_legs_s", self.still_legs_s, 0.0, 60.0, "s")
        check_in_range("still_legs_m", self.still_legs_m, 0.0, 1.0, "m")


class PersonDeleter:
    """Decides which persons to delete (module docstring).

    Args:
        parameters: The rules' thresholds.
    """

    def __init__(self, parameters: DeletionParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else DeletionParameters()

    def survivors(self, persons: list[Person], time_s: float) -> list[Person]:
        """The persons that remain after this scan, in the order given."""
        p = self.parameters
        alive = [
            person
            for person in persons
            if not all(leg.position_sigma_m > p.death_sigma_m for leg in person.legs.values())
            and time_s - person.last_measured_s <= p.max_unseen_s
            and not self._failed_probation(person, time_s)
            and not self._legs_never_moved(person, time_s)
            and not self._on_one_leg(person, time_s)
        ]
        kept: list[Person] = []
        for person in sorted(alive, key=lambda q: (q.born_s, q.person_id)):
            if not any(self._duplicates(person, older) for older in kept):
                kept.append(person)
        ids = {q.person_id for q in kept}
        return [q for q in persons if q.person_id in ids]

    def _legs_never_moved(self, person: Person, time_s: float) -> bool:
        p = self.parameters
        if p.still_legs_s == 0.0 or person.established or time_s - person.born_s < p.still_legs_s:
            return False
        m = p.still_legs_m
        return (
            all(
                min(float(np.hypot(*(leg.position - b))) for b in person.birth_legs) <= m
                for leg in person.legs.values()
            )
            and float(np.hypot(*(person.body_position - person.birth_position))) <= m
        )

    def _on_one_leg(self, person: Person, time_s: float) -> bool:
        legs = person.legs
        for side, other in SIDE_PAIRS:
            unseen = time_s - legs[other].updated_s
            if person.on_background[side] and unseen >= self.parameters.one_leg_s:
                return True
        return False

    def _failed_probation(self, person: Person, time_s: float) -> bool:
        p = self.parameters
        if time_s - person.born_s < p.probation_s or person.established:
            return False
        travel = float(np.hypot(*(person.body_position - person.birth_position)))
        if travel >= p.probation_travel_m:
            person.established = True
            return False
        return True

    def _duplicates(self, person: Person, older: Person) -> bool:
        limit = self.parameters.duplicate_m
        a = [person.legs[s].position for s in SIDES]
        b = [older.legs[s].position for s in SIDES]
        straight = max(np.hypot(*(a[0] - b[0])), np.hypot(*(a[1] - b[1])))
        crossed = max(np.hypot(*(a[0] - b[1])), np.hypot(*(a[1] - b[0])))
        return bool(min(straight, crossed) <= limit)
