"""Crowds: the routes' geometry, and the CLEAR-MOT score against hand-made tracks."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from robot.base import BaseState
from robot.laser import LaserScanner, LaserSpec
from robot.log import LoggedScan
from robot.survey import CrowdScan
from validation.compare.crowd import score_crowd
from validation.run.crowd import ROUTES, Route
from world import Pole, Scene

SPEC = LaserSpec.preset("sick-lms200-1deg")


def _scans(centres: np.ndarray, present: np.ndarray | None = None) -> list[CrowdScan]:
    """Scans at 10 Hz of walkers at ``centres`` (time, walker, 2), every walker seen."""
    scanner = LaserScanner(SPEC)
    out = []
    for k, at in enumerate(centres):
        ranges = np.full(SPEC.beams, np.inf)
        scan = scanner.scan_from_ranges((0.0, 0.0, 0.0), ranges, stamp_s=0.1 * k)
        there = np.ones(len(at), bool) if present is None else present[k]
        nothing = np.full(SPEC.beams, -1)
        seen = np.ones((len(at), 2), np.int64)
        base = BaseState()
        logged = LoggedScan(scan, base)
        out.append(CrowdScan(logged, base, at, there, seen, nothing, nothing, nothing))
    return out


def _tracked(person_id: int, xy: np.ndarray) -> SimpleNamespace:
    return SimpleNamespace(person_id=person_id, body_position=np.asarray(xy, dtype=float))


def _two_walkers(scans: int = 40) -> np.ndarray:
    t = 0.1 * np.arange(scans)[:, None]
    first = np.column_stack([1.0 + 1.2 * t[:, 0], np.full(scans, 1.0)])
    second = np.column_stack([5.0 - 1.0 * t[:, 0], np.full(scans, -1.0)])
    return np.stack([first, second], axis=1)


def test_perfect_tracks_score_one() -> None:
    centres = _two_walkers()
    scans = _scans(centres)
    estimates = [[_tracked(1, c[0] + (0.05, 0.0)), _tracked(2, c[1])] for c in centres]
    score = score_crowd(scans, estimates, SPEC, [(0.0, 10.0)] * 2)  # type: ignore[arg-type]
    assert score.mota == pytest.approx(1.0)
    assert score.motp_m == pytest.approx(0.025)  # half its scans at 5 cm, half at 0
    assert (score.id_switches, score.false_persons, score.truths) == (0, 0, 80)


def test_swaps_misses_and_false_persons_are_counted() -> None:
    centres = _two_walkers()
    scans = _scans(centres)
    scene = Scene("s", (Pole((3.0, 3.0), 0.05),))
    estimates = []
    for k, c in enumerate(centres):
        ids = (1, 2) if k < 20 else (2, 1)  # the ids swap once, half way
        tracked = [_tracked(ids[0], c[0]), _tracked(ids[1], c[1])] if k >= 5 else []
        tracked.append(_tracked(9, (3.05, 3.0)))  # a person standing on the pole
        estimates.append(tracked)
    score = score_crowd(scans, estimates, SPEC, [(0.0, 10.0)] * 2, scene=scene)  # type: ignore[arg-type]
    assert score.misses == 10  # both walkers over the first five scans
    assert score.id_switches == 2
    assert score.false_positives == 40
    assert (score.false_persons, score.false_persons_on_furniture) == (1, 1)
    assert score.mota == pytest.approx(1 - (10 + 40 + 2) / 80)


def test_walkers_not_in_view_are_neither_matched_nor_missed() -> None:
    centres = _two_walkers()
    present = np.ones((len(centres), 2), bool)
    scans = _scans(centres, present)
    # The second walker is standing until 1 s: tracking it then is not a false positive.
    estimates = [[_tracked(1, c[0]), _tracked(2, c[1])] for c in centres]
    score = score_crowd(scans, estimates, SPEC, [(0.0, 10.0), (1.0, 10.0)])  # type: ignore[arg-type]
    assert score.mota == pytest.approx(1.0)
    assert score.truths == 80 - 10


@pytest.mark.parametrize("scene", sorted(ROUTES))
def test_routes_keep_walkers_apart_and_clear_of_the_robot(scene: str) -> None:
    """Straight lines at each route's speed (the walks follow them to a few cm)."""
    routes: tuple[Route, ...] = ROUTES[scene]
    times = np.arange(0.0, 12.0, 0.05)
    paths = []
    for route in routes:
        length = route.steps * 0.7 * route.speed_mps / 1.3
        along = np.clip((times - route.delay_s) * route.speed_mps, 0.0, length)
        heading = np.array([math.cos(route.heading_rad), math.sin(route.heading_rad)])
        path = np.array(route.start) + along[:, None] * heading
        gone = (times - route.delay_s) * route.speed_mps > length + 0.5  # it leaves the scene
        path[gone | (times < route.delay_s)] = np.nan  # not there yet
        paths.append(path)
    paths_array = np.stack(paths, axis=1)
    gaps = np.hypot(*(paths_array[:, :, None] - paths_array[:, None]).transpose(3, 0, 1, 2))
    gaps[:, np.arange(len(routes)), np.arange(len(routes))] = np.inf
    assert np.nanmin(gaps) >= 0.6
    footprint = (np.abs(paths_array[..., 0] - (-0.09)) < 0.46 + 0.3) & (
        np.abs(paths_array[..., 1]) < 0.34 + 0.3
    )
    assert not footprint.any()
    there = [p[~np.isnan(p[:, 0])] for p in paths]
    clearance = [Scene.preset(scene).distance(p).min() for p in there]
    assert min(clearance) > 0.25
    if scene == "office":
        assert min(clearance) < 0.5  # some walk past furniture
