"""Leg candidates to a pedestrian's two legs: track birth, and global nearest neighbour.

- **Birth** (:class:`TrackInitiator`): a pedestrian is a pair of candidates 0.05-0.8 m apart
  (or one cluster: far away, the beams are too sparse to part the legs) whose midpoint keeps
  moving: followed from scan to scan by nearest
  neighbour, it must travel at least :attr:`AssociationParameters.birth_travel_m` within
  :attr:`AssociationParameters.birth_window_s`. Static clutter — poles, table legs, even two of
  them side by side — never moves, so never becomes a pedestrian. The legs are named by the
  walking direction: the one on its left is the left leg.
- **Association** (:func:`associate`): each predicted leg may take one candidate whose squared
  Mahalanobis distance d² = νᵀ S⁻¹ ν is within the χ² gate (2 dof: 5.99 at 95 %, 9.21 at 99 %);
  the assignment minimising the total d² wins, a leg left unassigned costing the gate. A merged
  cluster (legs overlapping) is one measurement: it goes to one leg, the other predicts —
  as the seed's hidden leg does. Identity is kept by the filters through occlusion.
- **Stopped legs** (:func:`associate_with_stops`): a swinging foot stops within a scan or two at
  its heel strike, and its section's centroid even steps back a few centimetres as the foot
  flattens, while its filter still predicts it at 2-4 m/s. A candidate outside a leg's gate is
  then tried against the hypothesis that the leg stopped where it was last measured (the
  seed's own model: a landed leg's velocity is zero); if that explains it better, the leg
  takes it and its filter restarts at rest. Without this the landed foot's measurements fall
  outside the gate, the prediction runs on, and the other leg's filter takes the footprint: on
  the accuracy report (50 walkers, seed 0, the seed's landing rule) the hidden-leg RMSE is
  28 cm without it and 17 cm with it, the left/right swaps 0.34 and 0.09 per 100 scans,
  landing recall 0.44 and 0.63 (with the footprint rule: 42 and 17 cm, 0.72 and 0.15, 0.73
  and 0.92).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from itertools import product

import numpy as np

from biped.checks import check_in_range
from estimation.kalman import LegFilter
from estimation.legs import LegCandidate

__all__ = [
    "CHI2_2DOF_95",
    "CHI2_2DOF_99",
    "AssociationParameters",
    "TrackInitiator",
    "associate",
    "associate_with_stops",
]

CHI2_2DOF_95 = 5.991
"""χ² quantile, 2 degrees of freedom, 95 %."""
CHI2_2DOF_99 = 9.210
"""χ² quantile, 2 degrees of freedom, 99 %."""


@dataclass(frozen=True)
class AssociationParameters:
    """Gates and birth rules.

    Attributes:
        gate: χ² gate on d² (2 dof) [-].
        birth_travel_m: How far a candidate pair must move to start a track [m].
        birth_window_s: Within this time [s].
        pair_distance_m: (closest, farthest) two legs of one pedestrian [m].
        death_sigma_m: A leg whose position σ exceeds this is lost; both lost ends the track
            [m].
        search_radius_m: Candidates farther than this from the pedestrian are ignored [m].
        reacquire_m: A leg hidden for 3 scans or more takes the nearest free candidate within
            this distance even outside the gate [m].
    """

    gate: float = CHI2_2DOF_99
    birth_travel_m: float = 0.25
    birth_window_s: float = 0.6
    pair_distance_m: tuple[float, float] = (0.05, 0.8)
    death_sigma_m: float = 0.9
    search_radius_m: float = 1.5
    reacquire_m: float = 0.3

    def __post_init__(self) -> None:
        check_in_range("gate", self.gate, 0.0, 100.0, open_low=True)
        check_in_range("birth_travel_m", self.birth_travel_m, 0.0, 5.0, "m", open_low=True)
        check_in_range("birth_window_s", self.birth_window_s, 0.0, 10.0, "s", open_low=True)


def associate(
    legs: dict[str, LegFilter], candidates: list[LegCandidate], gate: float
) -> dict[str, int | None]:
    """The gated assignment of candidates to legs with the least total d².

    Returns:
        For each leg, the index of its candidate, or ``None``.
    """
    return associate_with_stops(legs, candidates, gate, set())[0]


def associate_with_stops(
    legs: dict[str, LegFilter],
    candidates: list[LegCandidate],
    gate: float,
    stoppable: set[str],
) -> tuple[dict[str, int | None], set[str]]:
    """:func:`associate`, where a leg may also take a candidate as having stopped.

    For the legs in ``stoppable``, a candidate outside the gate costs the smaller d² of the
    moving prediction and of the stopped hypothesis (:meth:`LegFilter.stopped_mahalanobis2`).

    Returns:
        The assignment, and the legs whose candidate came by the stopped hypothesis.
    """
    names = list(legs)
    cost: dict[tuple[str, int], float] = {}
    halted: set[tuple[str, int]] = set()
    for name in names:
        for j, candidate in enumerate(candidates):
            moving = legs[name].mahalanobis2(candidate.position)
            if moving > gate and name in stoppable:
                stopped = legs[name].stopped_mahalanobis2(candidate.position)
                if stopped < moving:
                    moving = stopped
                    halted.add((name, j))
            cost[(name, j)] = moving
    best = _assign(names, len(candidates), cost, gate)
    return best, {name for name, j in best.items() if (name, j) in halted}


def _assign(
    names: list[str], count: int, cost: dict[tuple[str, int], float], gate: float
) -> dict[str, int | None]:
    """The assignment of ``count`` candidates to ``names`` with the least total cost."""
    best: dict[str, int | None] = dict.fromkeys(names)
    best_cost = gate * len(names)
    options: list[int | None] = [None, *range(count)]
    for choice in product(options, repeat=len(names)):
        taken = [j for j in choice if j is not None]
        if len(taken) != len(set(taken)):
            continue
        total = 0.0
        for name, j in zip(names, choice, strict=True):
            d2 = gate if j is None else cost[(name, j)]
            if d2 > gate:
                break
            total += d2
        else:
            if total < best_cost - 1e-12:
                best_cost = total
                best = dict(zip(names, choice, strict=True))
    return best


@dataclass
class _Hypothesis:
    times: deque[float]
    midpoints: deque[np.ndarray]
    pair: tuple[np.ndarray, np.ndarray]
    single: bool  # one cluster standing for both legs


class TrackInitiator:
    """Finds a walking pedestrian among candidates that have no track.

    Args:
        parameters: Birth rules.
    """

    def __init__(self, parameters: AssociationParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else AssociationParameters()
        self._hypotheses: list[_Hypothesis] = []

    def reset(self) -> None:
        """Forget every hypothesis."""
        self._hypotheses = []

    def _pairs(self, candidates: list[LegCandidate]) -> list[tuple[np.ndarray, np.ndarray, bool]]:
        low, high = self.parameters.pair_distance_m
        pairs = []
        for i, a in enumerate(candidates):
            for b in candidates[i + 1 :]:
                if low <= float(np.hypot(*(a.position - b.position))) <= high:
                    pairs.append((a.position, b.position, False))
        for a in candidates:
            # One cluster may be both legs: far away the beams are too sparse to part them.
            offset = np.array([0.0, 0.05])
            pairs.append((a.position + offset, a.position - offset, True))
        return pairs

    def update(
        self, time_s: float, candidates: list[LegCandidate]
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Feed one scan's candidates; returns (left, right) leg positions at a birth."""
        p = self.parameters
        pairs = self._pairs(candidates)
        kept: list[_Hypothesis] = []
        used: set[int] = set()
        for hypothesis in self._hypotheses:
            last = hypothesis.midpoints[-1]
            distances = [
                float(np.hypot(*((a + b) / 2 - last)))
                if k not in used and single == hypothesis.single
                else np.inf
                for k, (a, b, single) in enumerate(pairs)
            ]
            if not distances or min(distances) > 0.3:
                continue  # the pair vanished or jumped: drop the hypothesis
            k = int(np.argmin(distances))
            used.add(k)
            a, b, _ = pairs[k]
            hypothesis.times.append(time_s)
            hypothesis.midpoints.append((a + b) / 2)
            hypothesis.pair = (a, b)
            while hypothesis.times and time_s - hypothesis.times[0] > p.birth_window_s:
                hypothesis.times.popleft()
                hypothesis.midpoints.popleft()
            kept.append(hypothesis)
        for k, (a, b, single) in enumerate(pairs):
            if k not in used:
                kept.append(_Hypothesis(deque([time_s]), deque([(a + b) / 2]), (a, b), single))
        self._hypotheses = kept
        # Two clusters moving together start a track before one cluster does.
        for hypothesis in sorted(kept, key=lambda h: h.single):
            travel = hypothesis.midpoints[-1] - hypothesis.midpoints[0]
            if float(np.hypot(*travel)) >= p.birth_travel_m:
                direction = travel / np.hypot(*travel)
                a, b = hypothesis.pair
                middle = (a + b) / 2
                a_is_left = direction[0] * (a - middle)[1] - direction[1] * (a - middle)[0] > 0
                self.reset()
                return (a, b) if a_is_left else (b, a)
        return None
