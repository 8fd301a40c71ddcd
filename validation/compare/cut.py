"""Learning the cut model: where the detector's leg centre sits relative to the ankle.

Each walker of the ``report`` population walks towards a standing PowerBot (5 m ahead, facing
it, as in the estimator report) and is scanned once per laser height, the scanner's plane
moved to that height; the detector (:func:`~estimation.legs.detect_legs`) runs on each scan,
and each candidate it keeps is given to the leg its first beam hit (the simulator labels every
beam). Its offset from that leg's ankle (pinocchio's forward kinematics on the walk's q(t), at
the scan's time) is taken in the walking frame — along the walk, and across it outward — and
binned by the leg's true phase: its stance fraction (heel strike → toe-off) or swing fraction
(toe-off → heel strike) from the walk's gait events. A bin's offset is the median of its
samples and its spread the scaled median absolute deviation (1.4826 MAD, the SD of a normal),
so the few candidates that merge both legs do not drag the table; a bin without samples
takes its neighbours' values. The result is an :class:`estimation.cut.CutModel`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from biped.gait import SIDES, GaitEvent, GaitParameters
from biped.model import HumanModel
from biped.population import Population
from biped.swing import SwingCache
from biped.walk import Walker
from common.checks import check_in_range, check_integer
from common.files import pedlab_version
from estimation.cut import CutModel
from estimation.legs import DetectorParameters, detect_legs
from robot.base import BaseState
from robot.laser import LaserSpec
from robot.model import PowerBot
from robot.survey import scan_walk

__all__ = ["LASER_HEIGHTS_M", "CutSamples", "learn_cut_model", "leg_phase"]

LASER_HEIGHTS_M = (0.06, 0.1, 0.15, 0.2, 0.25, 0.3)
"""The scan plane heights learned by default [m]: the seed's 0.1 m and the heights other
robots' scanners sit at (most below knee height)."""

ROBOT_AHEAD_M = 5.0
"""The robot stands this far ahead of the walker's start, facing it [m]."""


def leg_phase(time_s: float, events: Sequence[GaitEvent]) -> tuple[bool, float] | None:
    """A leg's phase at ``time_s`` from its own gait events: (stance?, fraction in [0, 1]).

    ``None`` before its first event or after its last (the phase's length is unknown).
    """
    previous = [e for e in events if e.time_s <= time_s]
    following = [e for e in events if e.time_s > time_s]
    if not previous or not following:
        return None
    start, end = previous[-1], following[0]
    if start.kind == end.kind:  # a missing event: no phase to tell
        return None
    fraction = (time_s - start.time_s) / (end.time_s - start.time_s)
    return start.kind == "heel_strike", fraction


@dataclass(frozen=True)
class CutSamples:
    """The learning samples, one per detected leg candidate.

    Attributes:
        laser_height_m: The scan plane's height of each [m].
        stance: Whether its leg supported.
        fraction: How far through its phase.
        along_m: Offset from the ankle along the walk [m].
        across_m: Offset across the walk, outward positive [m].
        height_m: The walker's height [m].
    """

    laser_height_m: np.ndarray
    stance: np.ndarray
    fraction: np.ndarray
    along_m: np.ndarray
    across_m: np.ndarray
    height_m: np.ndarray


def learn_cut_model(
    walkers: int = 8,
    *,
    laser_heights_m: Sequence[float] = LASER_HEIGHTS_M,
    bins: int = 20,
    seed: int = 0,
    spec: str = "sick-lms200-1deg",
    noise_sigma_m: float = 0.005,
    steps: int = 10,
    cache: SwingCache | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> tuple[CutModel, CutSamples]:
    """Learn the table from simulated walkers (see the module's docstring).

    Args:
        walkers: Walkers drawn from the ``report`` population, in [1, 200].
        laser_heights_m: Scan plane heights, each in [0.03, 0.5] m.
        bins: Bins per phase, in [4, 100].
        seed: Seeds the walkers' draw and the sensor noise.
        spec: Laser preset.
        noise_sigma_m: Range noise σ [m].
        steps: Steps per walk, in [4, 40].
        cache: Swing solutions.
        progress: Called with ("walker", done, total).

    Returns:
        The model and the samples it was learned from.

    Raises:
        ValueError: For a value out of its range (before any walk is made).
    """
    check_integer("walkers", walkers, 1, 200)
    check_integer("bins", bins, 4, 100)
    check_integer("steps", steps, 4, 40)
    heights = sorted(float(h) for h in laser_heights_m)
    if not heights or len(set(heights)) != len(heights):
        raise ValueError(f"laser heights must be distinct, got {list(laser_heights_m)}")
    for h in heights:
        check_in_range("laser height", h, 0.03, 0.5, "m")
    laser = LaserSpec.preset(spec, noise_sigma_m=noise_sigma_m)
    rng = np.random.default_rng(seed)
    population = Population.preset("report")
    draws = [population.draw(rng) for _ in range(walkers)]
    bot = PowerBot.load()
    columns: dict[str, list[float]] = {
        k: [] for k in ("laser_height_m", "stance", "fraction", "along_m", "across_m", "height_m")
    }
    detector = DetectorParameters()
    for n, (height, mass, speed) in enumerate(draws):
        if progress is not None:
            progress("walker", n, walkers)
        human = HumanModel.for_subject(height, mass)
        gait = GaitParameters.normal(height_m=height, speed_mps=speed)
        walk = Walker(human, gait, cache=cache).walk(steps)
        events = {side: [e for e in walk.events if e.side == side] for side in SIDES}
        for h in heights:
            transform = bot.transform_laser_to_base.copy()
            transform[2, 3] = h
            robot = dataclasses.replace(bot, transform_laser_to_base=transform)
            start = BaseState(ROBOT_AHEAD_M, 0.0, math.pi)
            noise = np.random.default_rng([seed, n, round(h * 1000)])
            for walk_scan in scan_walk(walk, laser, start, noise, robot=robot):
                labels = walk_scan.beam_label
                if labels is None:
                    continue
                t = walk_scan.logged.scan.stamp_s
                for candidate in detect_legs(walk_scan.logged.scan, detector):
                    code = int(labels[candidate.first_beam])
                    if code not in (0, 1):
                        continue
                    side = SIDES[code]
                    phase = leg_phase(t, events[side])
                    if phase is None:
                        continue
                    ankle = [np.interp(t, walk.time_s, walk.ankle_m[side][:, k]) for k in (0, 1)]
                    offset = np.asarray(candidate.position) - np.asarray(ankle)
                    outward = 1.0 if side == "left" else -1.0  # the walk goes along +x
                    columns["laser_height_m"].append(h)
                    columns["stance"].append(float(phase[0]))
                    columns["fraction"].append(phase[1])
                    columns["along_m"].append(float(offset[0]))
                    columns["across_m"].append(float(offset[1]) * outward)
                    columns["height_m"].append(height)
    if progress is not None:
        progress("walker", walkers, walkers)
    samples = CutSamples(
        **{k: np.asarray(v, dtype=bool if k == "stance" else float) for k, v in columns.items()}
    )
    tables = {
        name: np.stack([_binned(samples, h, name == "stance", bins) for h in heights])
        for name in ("stance", "swing")
    }
    source = (
        f"pedlab {pedlab_version()} learn cut-model: {walkers} walkers of the report "
        f"population (seed {seed}), {steps} steps each, {spec} with {noise_sigma_m * 1000:g} mm "
        f"noise from {ROBOT_AHEAD_M:g} m ahead, {len(samples.along_m)} leg candidates"
    )
    return CutModel(tuple(heights), bins, tables["stance"], tables["swing"], source), samples


def _binned(samples: CutSamples, laser_height_m: float, stance: bool, bins: int) -> np.ndarray:
    """(bins, 4): median along, across, and their 1.4826 MAD, per phase bin."""
    mine = (samples.laser_height_m == laser_height_m) & (samples.stance == stance)
    index = np.minimum((samples.fraction[mine] * bins).astype(int), bins - 1)
    along, across = samples.along_m[mine], samples.across_m[mine]
    table = np.full((bins, 4), np.nan)
    for k in range(bins):
        here = index == k
        if np.count_nonzero(here) < 3:
            continue
        for j, values in enumerate((along[here], across[here])):
            centre = float(np.median(values))
            table[k, j] = centre
            table[k, 2 + j] = 1.4826 * float(np.median(np.abs(values - centre)))
    if np.all(np.isnan(table[:, 0])):
        raise ValueError(
            f"no leg was detected in {'stance' if stance else 'swing'} at a laser height of "
            f"{laser_height_m:g} m: nothing to learn there"
        )
    filled = np.arange(bins)
    for j in range(4):
        known = ~np.isnan(table[:, j])
        table[:, j] = np.interp(filled, filled[known], table[known, j])
    return table
