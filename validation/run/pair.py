"""Two walkers who see each other: the walker–walker encounters the pedestrian studies used.

The studies behind the targets V1-V3 (Olivier et al. 2012, 2013; Knorr et al. 2016) measured
two people crossing each other's way. :func:`run_pair` walks two of the lab's pedestrians
(any decision model, :func:`~biped.pedestrian.make_pedestrian`) toward each other, each
perceiving the other as it perceives the robot (:class:`~biped.pedestrian.RobotSighting`,
after its latency): where the other is (its pelvis) and how it walks — its heading and its
pace (the step it is taking over its gait's, at the gait's speed), not the sway of its
pelvis within a stride; a walker does not turn as a robot turns, so it shows no turning.
No robot, no laser, no tracker: the encounter of the two alone.

:class:`PairRecord` keeps both walkers' paths, walking velocities and decisions; the
measures (:func:`measure_pair`) are the MPD between them over time and at the crossing, who
passed on which side and first, the reversals, and each walker's share of the MPD's change
(Olivier et al. 2013: the one who gives way — passes second — contributes more).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from biped import SwingCache
from biped.pedestrian import (
    Pedestrian,
    PedestrianDecision,
    RobotSighting,
    make_pedestrian,
    minimal_predicted_distance,
)
from biped.walk import Walker
from common.checks import check_in_range
from validation.run.outcome import mpd_shares
from validation.run.scenario import Scenario
from validation.run.simulation import subject

__all__ = ["CONTACT_M", "START_SPREAD_S", "PairRecord", "measure_pair", "run_pair"]

CONTACT_M = 0.45
"""Two walkers whose pelvises come closer than this touch [m] (two shoulder half-widths)."""

MIN_RISE_M = 0.2
"""The shares of the MPD's change are taken where it rose at least this much from the onset to
the crossing [m] (Olivier et al. 2013 split an avoidance's rise; a small change, up or down,
makes the ratio meaningless)."""

START_SPREAD_S = 0.5
"""The pair runs' walkers set off after a delay drawn uniformly below this [s] (about a
step's time: any phase of their strides; :func:`run_pair`'s ``start_delays_s``)."""

PATH_STEP_S = 0.2
"""The paths are kept every this long, for the plots [s]."""


@dataclass(frozen=True)
class PairRecord:
    """Two walkers' encounter (:func:`run_pair`).

    Attributes:
        time_s: Sample times, (n,) [s].
        xy: Each walker's pelvis in the world, (2, n, 2) [m].
        velocity: Each walker's walking velocity as the other perceives it, (2, n, 2) [m/s].
        decisions: Each walker's decisions.
        walkers: Each walker's set-up (its gait and pedestrian parameters are read).
        starts: Each walker's start (x, y, heading) [m, m, rad].
        start_delays_s: How long each walker stood before it set off [s].
    """

    time_s: np.ndarray
    xy: np.ndarray
    velocity: np.ndarray
    decisions: tuple[list[PedestrianDecision], list[PedestrianDecision]]
    walkers: tuple[Scenario, Scenario]
    starts: tuple[tuple[float, float, float], tuple[float, float, float]]
    start_delays_s: tuple[float, float] = (0.0, 0.0)


def _walking_velocity(pedestrian: Pedestrian) -> np.ndarray:
    """How it walks, as another person reads it: its heading, at the pace of its step."""
    gait = pedestrian.walk.walker.gait
    step = pedestrian.walk.steps[-1].length_m
    speed = 0.0 if pedestrian.walk.stopped else step / gait.step_length_m * gait.speed_mps
    heading = pedestrian.walk.walking_heading_rad
    return speed * np.array([math.cos(heading), math.sin(heading)])


def run_pair(
    walkers: tuple[Scenario, Scenario],
    starts: tuple[tuple[float, float, float], tuple[float, float, float]],
    *,
    seed: int = 0,
    duration_s: float = 10.0,
    rate_hz: float = 75.0,
    cache: SwingCache | None = None,
    start_delays_s: tuple[float, float] = (0.0, 0.0),
) -> PairRecord:
    """Walk two pedestrians that see each other (see the module's docstring).

    Args:
        walkers: Each walker's subject, gait and pedestrian (its height, mass, speed, stride
            and ``pedestrian`` are read; its geometry is not).
        starts: Each walker's start in the world: (x, y, heading) [m, m, rad].
        seed: Seeds both walkers' choices (two independent streams).
        duration_s: How long [s], in [0.1, 120].
        rate_hz: Samples a second, in [10, 1000].
        cache: Swing solutions.
        start_delays_s: How long each walker stands at its start before it sets off [s], each
            in [0, 5]: two people who set off at a signal do not take their first steps in
            step with each other (their reaction times differ), and walkers who meet in the
            street are at any phase of their strides — with equal delays, two walkers of
            similar cadence decide at the same instants, neither seeing the other's choice
            (hesitations rise with gait synchrony: Honma, Koyama, Kawamura 2015).
            Each walker's clock starts when it sets off; standing, it sees nothing.
    """
    check_in_range("duration_s", duration_s, 0.1, 120.0, "s")
    check_in_range("rate_hz", rate_hz, 10.0, 1000.0, "Hz")
    for delay in start_delays_s:
        check_in_range("start_delays_s", delay, 0.0, 5.0, "s")
    streams = np.random.SeedSequence(seed).spawn(2)
    pedestrians = []
    for setup, (x, y, heading), stream in zip(walkers, starts, streams, strict=True):
        human, _ = subject(setup.height_m, setup.mass_kg)
        walker = Walker(human, setup.gait(), cache=cache, rate_hz=100.0)
        pedestrians.append(
            make_pedestrian(
                walker,
                setup.pedestrian,
                np.random.default_rng(stream),
                origin_xy=(x, y),
                heading_rad=heading,
            )
        )
    samples = round(duration_s * rate_hz) + 1
    time = np.arange(samples) / rate_hz
    xy = np.zeros((2, samples, 2))
    velocity = np.zeros((2, samples, 2))
    for k, t in enumerate(time):
        if k > 0:  # each sees the other as it was at the sample before, once it walks
            for me, other in ((0, 1), (1, 0)):
                seen_at = float(time[k - 1]) - start_delays_s[me]
                if seen_at >= 0.0:
                    pedestrians[me].see(
                        RobotSighting(
                            seen_at, xy[other, k - 1], velocity[other, k - 1], person=True
                        )
                    )
        for i, pedestrian in enumerate(pedestrians):
            local = float(t) - start_delays_s[i]
            xy[i, k] = pedestrian.configuration(max(0.0, local))[:2]
            velocity[i, k] = _walking_velocity(pedestrian) if local >= 0.0 else 0.0
    first, second = pedestrians
    return PairRecord(
        time,
        xy,
        velocity,
        (list(first.decisions), list(second.decisions)),
        walkers,
        starts,
        (float(start_delays_s[0]), float(start_delays_s[1])),
    )


def measure_pair(record: PairRecord) -> dict[str, object]:
    """What a pair's encounter shows (JSON-ready): walker 0's view first, then each's.

    ``mpd_*``: the MPD between them (their walking velocities) at the first adaptation of
    either, 1 s before the crossing and at it (the closest approach); ``min_distance_m``
    between the pelvises, ``contact`` below :data:`CONTACT_M`, ``crossing_xy`` the point
    midway between them then; ``passed_right``: walker 0 had
    the other on its left at the crossing; ``first_passer``: the walker that reached the
    crossing point of their paths first (0 or 1; −1 head-on); per walker ``reversals_<i>``,
    ``adapted_<i>`` and ``mpd_share_<i>``, its part of the MPD's change from the onset to the
    crossing (where it rose :data:`MIN_RISE_M` at least; else NaN), and ``path_<i>``, its
    pelvis every :data:`PATH_STEP_S`.
    """
    time, xy, velocity = record.time_s, record.xy, record.velocity
    relative = xy[1] - xy[0]
    distance = np.hypot(*relative.T)
    crossing = int(np.argmin(distance))
    mpd, _ = minimal_predicted_distance(relative, velocity[1] - velocity[0])
    reacted = [
        [
            d
            for d in decisions
            if d.reason != "stop"
            and (
                abs(d.heading_change_rad) > 0.02 or abs(d.shift_m) >= 0.005 or d.speed_factor < 0.97
            )
        ]
        for decisions in record.decisions
    ]
    # (a walker's decisions are on its own clock, which starts when it sets off)
    delays = record.start_delays_s
    onsets = [r[0].time_s + delay for r, delay in zip(reacted, delays, strict=True) if r]
    onset = min(onsets) if onsets else math.nan
    row: dict[str, object] = {}
    at = int(np.searchsorted(time, onset)) if math.isfinite(onset) else None
    before = float(time[crossing]) - 1.0
    row["mpd_onset_m"] = float(mpd[at]) if at is not None and at < len(mpd) else math.nan
    row["mpd_before_m"] = float(np.interp(before, time, mpd)) if before >= time[0] else math.nan
    row["mpd_cross_m"] = float(mpd[crossing])
    row["min_distance_m"] = float(distance[crossing])
    row["contact"] = bool(distance[crossing] < CONTACT_M)
    row["crossing_xy"] = np.round((xy[0][crossing] + xy[1][crossing]) / 2, 4).tolist()
    heading = record.starts[0][2]
    left = np.array([-math.sin(heading), math.cos(heading)])
    row["passed_right"] = bool(relative[crossing] @ left > 0.0)
    row["first_passer"] = _first_passer(record)
    share = [math.nan, math.nan]
    if at is not None and at < crossing and mpd[crossing] - mpd[at] >= MIN_RISE_M:
        span = slice(at, crossing + 1)
        own, other = mpd_shares(relative[span], velocity[0][span], velocity[1][span])
        if abs(own + other) >= 0.01:  # else the rise was the paths' parting, not a change
            share = [own / (own + other), other / (own + other)]
    every = max(1, round(PATH_STEP_S / float(np.median(np.diff(time)))))
    for i, decisions in enumerate(record.decisions):
        row[f"path_{i}"] = np.round(xy[i][::every], 4).tolist()
        sides = [d.side for d in decisions if d.side != 0]
        row[f"reversals_{i}"] = sum(1 for a, b in itertools.pairwise(sides) if a != b)
        row[f"adapted_{i}"] = bool(reacted[i])
        row[f"mpd_share_{i}"] = share[i]
    return row


def _first_passer(record: PairRecord) -> int:
    """Which walker reached the crossing point of their start lines first (−1: parallel)."""
    (x0, y0, h0), (x1, y1, h1) = record.starts
    d0 = np.array([math.cos(h0), math.sin(h0)])
    d1 = np.array([math.cos(h1), math.sin(h1)])
    cross = d0[0] * d1[1] - d0[1] * d1[0]
    if abs(cross) < 0.2:  # within ~11° of parallel: head-on or overtaking
        return -1
    # p0 + s d0 = p1 + u d1
    delta = np.array([x1 - x0, y1 - y0])
    s = (delta[0] * d1[1] - delta[1] * d1[0]) / cross
    point = np.array([x0, y0]) + s * d0
    times = []
    for i in (0, 1):
        along = np.hypot(*(record.xy[i] - point).T)
        times.append(float(record.time_s[int(np.argmin(along))]))
    return int(times[1] < times[0])
