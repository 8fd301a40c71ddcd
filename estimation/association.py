"""Association: leg candidates to the legs of every person at once, gated by χ².

- **Global nearest neighbour** (:func:`assign`): each predicted leg may take one candidate whose
  squared Mahalanobis distance d² = νᵀ S⁻¹ ν is within the χ² gate (2 dof: 5.99 at 95 %, 9.21
  at 99 %); the assignment minimising the total d² over all legs of all persons wins, a leg left
  unassigned costing the gate (scipy's ``linear_sum_assignment`` on the cost matrix with one
  "no candidate" column per leg). A merged cluster (legs overlapping) is one measurement: it
  goes to one leg, the other predicts — as the seed's hidden leg does. Identity is kept by the
  filters through occlusion.
- **Stopped legs** (:func:`leg_costs` with ``stoppable``): a swinging foot stops within a scan or
  two at its heel strike, and its section's centroid even steps back a few centimetres as the
  foot flattens, while its filter still predicts it at 2-4 m/s. A candidate outside a leg's gate
  is then tried against the hypothesis that the leg stopped where it was last measured (the
  seed's own model: a landed leg's velocity is zero); if that explains it better, the leg takes
  it and its filter restarts at rest. Without this the landed foot's measurements fall outside
  the gate, the prediction runs on, and the other leg's filter takes the footprint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from common.checks import check_in_range
from estimation.kalman import LegFilter
from estimation.legs import LegCandidate

__all__ = [
    "CHI2_2DOF_95",
    "CHI2_2DOF_99",
    "AssociationParameters",
    "assign",
    "associate",
    "associate_with_stops",
    "leg_costs",
]

CHI2_2DOF_95 = 5.991
"""χ² quantile, 2 degrees of freedom, 95 %."""
CHI2_2DOF_99 = 9.210
"""χ² quantile, 2 degrees of freedom, 99 %."""


@dataclass(frozen=True)
class AssociationParameters:
    """Gates.

    Attributes:
        gate: χ² gate on d² (2 dof) [-], in (0, 100].
        search_radius_m: Candidates farther than this from a person's body are not its legs
            [m], in (0, 10].
        reacquire_m: A leg hidden for 3 scans or more takes the nearest free candidate within
            this distance even outside the gate [m], in [0, 2].
        hold_m: A candidate on background goes only to a leg last measured within this
            distance of it (a person who stands still stays; no leg moves onto furniture) [m],
            in [0, 1].
        hold_s: ... and within this time [s], in [0, 10].
        hold_margin_s: ... who stood there since before its background began, or at most this
            much after (the background's first hit is the foot arriving) [s], in [0, 10]; or
            whose person had a leg there when its background began (its own background).
        max_leg_speed_mps: No foot moves faster (a swing peaks at about 2.5 times the walking
            speed): a candidate farther from where a leg was last measured than this speed
            times the time since, plus :attr:`jump_slack_m`, is not that leg [m/s], in
            (0, 50].
        jump_slack_m: Added to that reach for the measured centre's own jumps (a section
            passing from foot to shank, a cluster split) [m], in [0, 2].
        max_lateral_m: A walking person's legs lie within this of its walking line (half a
            step width and a leg's radius, with room for a side step); a candidate farther
            to the side is another's — two people overtaking 0.65 m apart have feet 0.45 m
            apart [m], in (0, 10] (10: not asked).
    """

    gate: float = CHI2_2DOF_99
    search_radius_m: float = 1.5
    reacquire_m: float = 0.3
    hold_m: float = 0.1
    hold_s: float = 1.0
    hold_margin_s: float = 0.3
    max_leg_speed_mps: float = 6.0
    jump_slack_m: float = 0.15
    max_lateral_m: float = 0.35

    def __post_init__(self) -> None:
        check_in_range("gate", self.gate, 0.0, 100.0, open_low=True)
        check_in_range("search_radius_m", self.search_radius_m, 0.0, 10.0, "m", open_low=True)
        check_in_range("reacquire_m", self.reacquire_m, 0.0, 2.0, "m")
        check_in_range("hold_m", self.hold_m, 0.0, 1.0, "m")
        check_in_range("hold_s", self.hold_s, 0.0, 10.0, "s")
        check_in_range("hold_margin_s", self.hold_margin_s, 0.0, 10.0, "s")
        check_in_range("max_leg_speed_mps", self.max_leg_speed_mps, 0.0, 50.0, "m/s", open_low=True)
        check_in_range("jump_slack_m", self.jump_slack_m, 0.0, 2.0, "m")
        check_in_range("max_lateral_m", self.max_lateral_m, 0.0, 10.0, "m", open_low=True)


def leg_costs(
    leg: LegFilter, candidates: list[LegCandidate], gate: float, stoppable: bool
) -> tuple[np.ndarray, np.ndarray]:
    """d² of each candidate for one leg, and whether it came by the stopped hypothesis.

    For a ``stoppable`` leg, a candidate outside the gate costs the smaller d² of the moving
    prediction and of the stopped hypothesis (:meth:`LegFilter.stopped_mahalanobis2`).

    Returns:
        (cost, halted), each of shape (len(candidates),).
    """
    cost = np.empty(len(candidates))
    halted = np.zeros(len(candidates), dtype=bool)
    for j, candidate in enumerate(candidates):
        moving = leg.mahalanobis2(candidate.position)
        if moving > gate and stoppable:
            stopped = leg.stopped_mahalanobis2(candidate.position)
            if stopped < moving:
                moving = stopped
                halted[j] = True
        cost[j] = moving
    return cost, halted


def assign(cost: np.ndarray, gate: float) -> list[int | None]:
    """The gated assignment of candidates (columns) to legs (rows) with the least total cost.

    A cost above the gate (or not finite) is not allowed; a leg with no candidate costs the
    gate.

    Returns:
        For each row, the column it takes, or ``None``.
    """
    cost = np.asarray(cost, dtype=float)
    rows, columns = cost.shape
    if rows == 0:
        return []
    if columns == 0:
        return [None] * rows
    forbidden = gate * (rows + 1) + 1.0  # dearer than leaving every leg unassigned
    allowed = np.isfinite(cost) & (cost <= gate)
    dummy = np.full((rows, rows), forbidden)
    np.fill_diagonal(dummy, gate)
    matrix = np.hstack([np.where(allowed, cost, forbidden), dummy])
    taken_rows, taken_columns = linear_sum_assignment(matrix)
    out: list[int | None] = [None] * rows
    for r, c in zip(taken_rows, taken_columns, strict=True):
        if c < columns and allowed[r, c]:
            out[int(r)] = int(c)
    return out


def associate(
    legs: dict[str, LegFilter], candidates: list[LegCandidate], gate: float
) -> dict[str, int | None]:
    """The gated assignment of candidates to one person's legs with the least total d².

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
    """:func:`associate`, where the legs in ``stoppable`` may take a candidate as stopped.

    Returns:
        The assignment, and the legs whose candidate came by the stopped hypothesis.
    """
    names = list(legs)
    rows = [leg_costs(legs[n], candidates, gate, n in stoppable) for n in names]
    cost = np.array([c for c, _ in rows]).reshape(len(names), len(candidates))
    best = assign(cost, gate)
    chosen = dict(zip(names, best, strict=True))
    halted = {
        n for (n, j), (_, h) in zip(chosen.items(), rows, strict=True) if j is not None and h[j]
    }
    return chosen, halted
