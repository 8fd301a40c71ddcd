"""Deletion: a person whose legs never moved after its birth goes, a walker stays."""

from __future__ import annotations

import numpy as np
import pytest

from estimation.deletion import DeletionParameters, PersonDeleter
from estimation.legs import LegCandidate
from estimation.person import Person

RATE_HZ = 7.5


def _candidate(x: float, y: float) -> LegCandidate:
    return LegCandidate(np.array([x, y]), 0.1, np.array([[x, y]]), False, 0)


def _kept(person: Person, positions, deleter: PersonDeleter) -> list[float]:  # type: ignore[no-untyped-def]
    """Feed the person its two legs' positions scan by scan; the times it was still kept."""
    kept = []
    for k, (left, right) in enumerate(positions, start=1):
        t = k / RATE_HZ
        person.predict(t)
        candidates = [_candidate(*left), _candidate(*right)]
        person.correct(t, candidates, {"left": 0, "right": 1}, set())
        if not deleter.survivors([person], t):
            break
        kept.append(t)
    return kept


def test_legs_that_never_move_after_the_birth_are_deleted_and_a_walker_is_not() -> None:
    deleter = PersonDeleter()
    still = Person(1, (np.array([0.0, 0.2]), np.array([0.0, -0.2])), 0.0)
    kept = _kept(still, [((0.0, 0.2), (0.0, -0.2))] * 20, deleter)
    # Deleted at the first scan 0.8 s after the birth, long before the 2 s probation.
    assert kept[-1] == pytest.approx(0.8 - 1 / RATE_HZ)
    # A slow walker (0.3 m/s, a step every 0.6 s) moves a foot within that time and stays.
    walker = Person(2, (np.array([0.0, 0.1]), np.array([0.0, -0.1])), 0.0)
    steps = []
    for k in range(1, 21):
        n = int(k / RATE_HZ // 0.6)  # steps taken: the feet leapfrog 0.36 m at a time
        steps.append(((0.36 * ((n + 1) // 2), 0.1), (0.36 * (n // 2) + 0.18, -0.1)))
    assert len(_kept(walker, steps, deleter)) == 20
    # 0 s asks nothing: the still pair then lives to its probation.
    patient = PersonDeleter(DeletionParameters(still_legs_s=0.0))
    again = Person(3, (np.array([0.0, 0.2]), np.array([0.0, -0.2])), 0.0)
    assert _kept(again, [((0.0, 0.2), (0.0, -0.2))] * 20, patient)[-1] > 1.8
