"""Estimator metrics against the ground truth (DESIGN.md, "Validation").

Everything here compares; nothing estimates. Definitions:

- **position / velocity RMSE** per leg, over all scans and over the scans in which the leg was
  hidden (prediction only): the truth is the centroid of the leg's cut at the laser height and
  its time derivative;
- **stage accuracy**: the fraction of single-support scans (true stage 1-4) whose estimated
  stage is the true one, and the 5 × 5 confusion matrix (rows true 0-4, columns estimated);
- **landings**: estimated landings are matched one to one to true heel strikes of the same foot
  within ± ``window_s``, minimising the total |time gap| (an optimal assignment); latency =
  estimated - true time; precision = matched / estimated, recall = matched / true;
- **swaps per 100 scans**: how often the estimate's left/right assignment flips from right to
  wrong (the estimated left leg nearer the true right leg and vice versa);
- **NEES** (4-dim, against the true position and velocity) and **NIS** (2-dim) means, to hold
  against the χ² bounds (for 50 runs: NEES in [3.25, 4.82], NIS in [1.48, 2.59]).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "EstimatorRun",
    "LandingScore",
    "landing_score",
    "rmse",
    "stage_confusion",
    "swaps_per_100_scans",
]


def rmse(errors: np.ndarray) -> float:
    """Root mean square of the norms of error vectors (shape (n, k)) or of scalars; NaN if empty."""
    errors = np.asarray(errors, dtype=float)
    if errors.size == 0:
        return float("nan")
    norms = np.linalg.norm(errors, axis=1) if errors.ndim == 2 else np.abs(errors)
    return float(np.sqrt(np.mean(norms**2)))


@dataclass
class EstimatorRun:
    """One tracker's output on one trial, scan by scan, beside the truth.

    Attributes:
        time_s: Scan times (only those with an estimate), shape (n,).
        position: Estimated leg positions, per side (n, 2) [m].
        velocity: Estimated leg velocities, per side (n, 2) [m/s].
        covariance: Estimated state covariances, per side (n, 4, 4).
        hidden: Whether each leg was hidden at each scan, per side (n,).
        nis: NIS per side (n,), NaN when hidden.
        stage: Estimated stage (n,).
        true_position: True leg positions (section centroids), per side (n, 2) [m].
        true_velocity: True leg velocities, per side (n, 2) [m/s].
        true_stage: True stage (n,).
        landings: Estimated landings (time [s], side).
        reported_s: When each estimated landing was reported: the scan that detected it,
            which may come after the time it is dated to [s].
        heel_strikes: True heel strikes (time [s], side) within the tracked time.
        scans: Scans processed in the trial (with or without an estimate).
        ankle: Estimated ankles (x, y) through the cut model
            (:meth:`~estimation.person.PedestrianEstimate.ankles`), per side (n, 2) [m]; empty
            when not scored.
        true_ankle: True ankles (x, y), per side (n, 2) [m]; empty when not scored.
        first_heel_strike_s: The walk's first heel strike, which ends its gait initiation
            from standing [s] (NaN: not known).
    """

    time_s: np.ndarray
    position: dict[str, np.ndarray]
    velocity: dict[str, np.ndarray]
    covariance: dict[str, np.ndarray]
    hidden: dict[str, np.ndarray]
    nis: dict[str, np.ndarray]
    stage: np.ndarray
    true_position: dict[str, np.ndarray]
    true_velocity: dict[str, np.ndarray]
    true_stage: np.ndarray
    landings: list[tuple[float, str]] = field(default_factory=list)
    reported_s: list[float] = field(default_factory=list)
    heel_strikes: list[tuple[float, str]] = field(default_factory=list)
    scans: int = 0
    ankle: dict[str, np.ndarray] = field(default_factory=dict)
    true_ankle: dict[str, np.ndarray] = field(default_factory=dict)
    first_heel_strike_s: float = float("nan")

    def ankle_errors(
        self, side: str, only: str | None = None, *, through_cut: bool = True
    ) -> np.ndarray:
        """Estimated minus true ankle, shape (k, 2) [m] (none when the ankles are not scored).

        Args:
            side: The leg.
            only: ``"hidden"`` or ``"visible"``: only the scans at which the leg was (not)
                measured; ``None``: all.
            through_cut: The ankle through the cut model; ``False`` scores the leg's centre
                estimate against the ankle (what the filter alone gives).
        """
        if side not in self.true_ankle:
            return np.zeros((0, 2))
        mask = np.all(np.isfinite(self.true_ankle[side]), axis=1)
        if only == "hidden":
            mask &= self.hidden[side]
        elif only == "visible":
            mask &= ~self.hidden[side]
        estimate = self.ankle[side] if through_cut else self.position[side]
        return estimate[mask] - self.true_ankle[side][mask]

    def position_errors(self, side: str, hidden_only: bool = False) -> np.ndarray:
        """Estimated minus true position where the truth exists, shape (k, 2) [m]."""
        mask = np.all(np.isfinite(self.true_position[side]), axis=1)
        if hidden_only:
            mask &= self.hidden[side]
        return self.position[side][mask] - self.true_position[side][mask]

    def velocity_errors(self, side: str, hidden_only: bool = False) -> np.ndarray:
        """Estimated minus true velocity where the truth exists, shape (k, 2) [m/s]."""
        mask = np.all(np.isfinite(self.true_velocity[side]), axis=1)
        if hidden_only:
            mask &= self.hidden[side]
        return self.velocity[side][mask] - self.true_velocity[side][mask]

    def nees(self, side: str) -> np.ndarray:
        """(x̂ - x)ᵀ P⁻¹ (x̂ - x) per scan where the truth exists."""
        truth = np.hstack([self.true_position[side], self.true_velocity[side]])
        estimate = np.hstack([self.position[side], self.velocity[side]])
        mask = np.all(np.isfinite(truth), axis=1)
        errors = (estimate - truth)[mask]
        covariances = self.covariance[side][mask]
        return np.einsum(
            "ni,ni->n", errors, np.linalg.solve(covariances, errors[..., None])[..., 0]
        )


def stage_confusion(true_stage: np.ndarray, estimated: np.ndarray) -> np.ndarray:
    """5 × 5 counts: rows the true stage 0-4, columns the estimated one."""
    matrix = np.zeros((5, 5), dtype=int)
    np.add.at(matrix, (np.asarray(true_stage, dtype=int), np.asarray(estimated, dtype=int)), 1)
    return matrix


@dataclass(frozen=True)
class LandingScore:
    """Landing detection against heel strikes.

    Attributes:
        latencies_s: Estimated minus true time of each matched landing [s].
        precision: Matched / estimated (NaN with no estimates).
        recall: Matched / true (NaN with no true landings).
        estimated: Number of estimated landings.
        true: Number of true landings.
        matches: (estimated index, true index) of each match, in the order of the latencies.
    """

    latencies_s: np.ndarray
    precision: float
    recall: float
    estimated: int
    true: int
    matches: list[tuple[int, int]] = field(default_factory=list)


def landing_score(
    estimated: list[tuple[float, str]], truth: list[tuple[float, str]], window_s: float = 0.1
) -> LandingScore:
    """Match estimated landings to true heel strikes of the same foot within ± ``window_s``."""
    latencies: list[float] = []
    matches: list[tuple[int, int]] = []
    if estimated and truth:
        from scipy.optimize import linear_sum_assignment

        big = 1e6
        cost = np.full((len(estimated), len(truth)), big)
        for i, (time, side) in enumerate(estimated):
            for k, (true_time, true_side) in enumerate(truth):
                if side == true_side and abs(time - true_time) <= window_s:
                    cost[i, k] = abs(time - true_time)
        rows, columns = linear_sum_assignment(cost)
        matches = [(int(i), int(k)) for i, k in zip(rows, columns, strict=True) if cost[i, k] < big]
        latencies = [estimated[i][0] - truth[k][0] for i, k in matches]
    matched = len(latencies)
    return LandingScore(
        latencies_s=np.array(latencies),
        precision=matched / len(estimated) if estimated else float("nan"),
        recall=matched / len(truth) if truth else float("nan"),
        estimated=len(estimated),
        true=len(truth),
        matches=matches,
    )


def swaps_per_100_scans(run: EstimatorRun) -> float:
    """Flips from a right to a wrong left/right assignment, per 100 scans with both truths."""
    left, right = run.position["left"], run.position["right"]
    true_left, true_right = run.true_position["left"], run.true_position["right"]
    valid = np.all(np.isfinite(true_left), axis=1) & np.all(np.isfinite(true_right), axis=1)
    if not valid.any():
        return float("nan")
    straight = np.linalg.norm(left - true_left, axis=1) + np.linalg.norm(right - true_right, axis=1)
    crossed = np.linalg.norm(left - true_right, axis=1) + np.linalg.norm(right - true_left, axis=1)
    swapped = (crossed < straight)[valid]
    flips = int(np.count_nonzero(swapped[1:] & ~swapped[:-1])) + int(swapped[0])
    return 100.0 * flips / int(valid.sum())
