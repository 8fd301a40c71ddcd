"""The walker's decision models against what studies of people measured (targets V1-V8).

Each decision model (:data:`~biped.pedestrian.DECISION_MODELS`) walks the same sampled
pedestrians through the scenarios the studies used, against a robot that does not react
(it drives to its goal, or stands): the closed loop of :func:`~validation.run.simulation.
run_encounter` with the oracle estimator (nothing here depends on the tracker). From each
run: the minimal predicted distance (MPD) over time, the walker's onset of adaptation, its
path deviation and speed drop, the side it passed on and how often it reversed, its first
reaction after the cue, its trims, the separation, collisions. :func:`pedestrian_targets`
turns the runs into the targets of DESIGN.md "Pedestrian realism":

- V1 adapt only when MPD < ~1 m (Olivier et al. 2012), the plateau reached before crossing;
- V2 the side settled early, reversals ≤ 10 % of passes (Knorr et al. 2016);
- V3 the side preference — an input (``p_right`` is sampled), reported, not counted;
- V4 head-on by path, not speed (Huber et al. 2014);
- V5 the first reaction ≥ τ after the cue, trims in the swing ≤ 5 cm (Zhang et al. 2020);
- V6 a non-reactive visible robot: the walker gives way, no collision (Vassallo et al. 2017);
- V7 clearance passing a still obstacle 0.3-0.7 m (Hackney et al. 2013);
- V8 more hesitation with the side undetermined than with a clear one (Honma et al. 2015): a
  run hesitates when the walker reverses its side or slows a step before taking one.

V1-V3 and V8 are measured against the robot, the role the studies' second walker played;
:func:`run_pair_validation` measures V1-V3, V6 and the roles of a crossing between two
walkers that see each other (:mod:`validation.run.pair`), as the studies did —
:func:`pair_targets`, not counted with V1-V8.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from biped import SwingCache
from biped.pedestrian import DECISION_MODELS
from biped.pedestrian.yielding import time_to_collision
from common.checks import check_in_range, check_integer
from control.controller import Command, Controller, Situation
from validation.parallel import map_jobs
from validation.run.outcome import clopper_pearson, walker_motion
from validation.run.pair import START_SPREAD_S
from validation.run.scenario import Scenario, sample_scenario, scenario

__all__ = [
    "MPD_GRID_S",
    "PAIR_SCENARIOS",
    "PEDESTRIAN_SCENARIOS",
    "Standing",
    "measure_run",
    "pair_targets",
    "pedestrian_targets",
    "run_pair_validation",
    "run_pedestrian_validation",
]


class Standing(Controller):
    """A robot that stands where it is: the static obstacle of V7."""

    name = "standing"

    def _command(self, situation: Situation) -> Command:
        return Command(0.0, 0.0)


@dataclass(frozen=True)
class ValidationScenario:
    """One scenario of the validation: the set-up the trials vary, and the robot's part.

    Attributes:
        base: The encounter (geometry; the walker is sampled per run).
        robot: ``"none"`` (drives to its goal, ignoring everyone) or ``"standing"``.
        offsets_m: The walker's lateral start offsets drawn from (uniform, either side).
        description: What it measures.
        along_m: The walker's start moved by up to this along the robot's path (uniform,
            either way) [m].
    """

    base: Scenario
    robot: str
    offsets_m: tuple[float, float]
    description: str
    along_m: float = 0.0


PEDESTRIAN_SCENARIOS: dict[str, ValidationScenario] = {
    "head-on": ValidationScenario(
        scenario("head-on", timeout_s=12.0),
        "none",
        (0.0, 0.1),
        "head-on, the side undetermined (start within 0.1 m of the robot's line): V1 plateau, "
        "V2, V3, V4, V5, V6, V8",
    ),
    "offset": ValidationScenario(
        scenario("head-on", timeout_s=12.0),
        "none",
        (0.4, 0.6),
        "head-on with the side clear (0.4-0.6 m to one side): V2, V6, V8",
    ),
    "clear": ValidationScenario(
        scenario("head-on", timeout_s=12.0),
        "none",
        (1.7, 2.0),
        "parallel paths 1.7-2.0 m apart, no conflict: V1 (no adaptation)",
    ),
    "crossing": ValidationScenario(
        Scenario(
            name="crossing",
            goal_distance_m=8.0,
            pedestrian_distance_m=2.3,
            lateral_offset_m=6.0,
            crossing_angle_rad=math.pi / 2,
            timeout_s=16.0,
        ),
        "none",
        (0.0, 0.0),
        "the walker crossing the robot's path at 90° from 6 m to its left, the robot already "
        "moving when it comes within reach, both reaching the crossing within about a second "
        "of each other: V6 (gives way)",
        along_m=0.4,
    ),
    "standing": ValidationScenario(
        scenario("head-on", timeout_s=12.0),
        "standing",
        (0.0, 0.1),
        "a robot standing on the walker's line (a still obstacle): V7",
    ),
}
"""The validation's scenarios, by name."""

MPD_GRID_S = tuple(round(-4.0 + 0.1 * k, 1) for k in range(46))
"""Times from the crossing at which each run's MPD is sampled for the plots [s]."""

PATH_STEP_S = 0.2
"""The walker's and the robot's paths are kept every this long, for the plots [s]."""

REACTION_TURN_RAD = 0.02
"""A step turned more than this, a trim or a shift of 5 mm, or a step 3 % short counts as a
reaction [rad]."""


def sample_runs(
    runs: int, seed: int, models: Sequence[str], latency_s: float
) -> list[tuple[str, str, int, dict[str, object], int]]:
    """The runs: (model, scenario, run index, scenario values, run seed).

    Run k of a scenario is the same walker, start and seed for every model (common random
    numbers), the k-th child of the seed's sequence for that scenario.
    """
    jobs = []
    for s_index, (name, setup) in enumerate(PEDESTRIAN_SCENARIOS.items()):
        children = np.random.SeedSequence([seed, s_index]).spawn(runs)
        for k, child in enumerate(children):
            rng = np.random.default_rng(child)
            sampled = sample_scenario(rng, base=setup.base)
            low, high = setup.offsets_m
            offset = float(rng.uniform(low, high)) * (1.0 if rng.random() < 0.5 else -1.0)
            along = float(rng.uniform(-setup.along_m, setup.along_m))
            run_seed = int(rng.integers(0, 2**31 - 1))
            for model in models:
                pedestrian = dataclasses.replace(
                    sampled.pedestrian, model=model, latency_s=latency_s
                )
                values = dataclasses.replace(
                    sampled,
                    name=name,
                    lateral_offset_m=setup.base.lateral_offset_m + offset,
                    pedestrian_distance_m=setup.base.pedestrian_distance_m + along,
                    crossing_angle_rad=setup.base.crossing_angle_rad,
                    pedestrian=pedestrian,
                    noise_sigma_m=0.0,
                )
                jobs.append((model, name, k, values.to_dict(), run_seed))
    return jobs


_CACHES: dict[str, SwingCache] = {}


def _run(job: tuple[str, str, int, dict[str, object], int, str | None]) -> dict[str, object]:
    """One run's measures (module level, so that it pickles for the workers)."""
    from validation.run.simulation import run_encounter

    model, name, index, values, run_seed, cache_dir = job
    cache = _CACHES.setdefault(cache_dir or "", SwingCache(cache_dir))
    setup = PEDESTRIAN_SCENARIOS[name]
    controller: Controller | str = Standing() if setup.robot == "standing" else setup.robot
    record = run_encounter(
        Scenario.from_dict(values), controller, seed=run_seed, cache=cache, estimator="oracle"
    )
    row = measure_run(record)
    row.update(model=model, scenario=name, run=index, seed=run_seed)
    return row


def measure_run(record: object) -> dict[str, object]:
    """What one run shows of the walker (see the module's docstring); JSON-ready."""
    from validation.run.simulation import EncounterRecord

    assert isinstance(record, EncounterRecord)
    time = record.time_s
    dt = float(np.median(np.diff(time)))
    walker_speed = record.scenario.gait().speed_mps
    motion = walker_motion(record)
    body, velocity, mpd, crossing = motion.body, motion.velocity, motion.mpd_m, motion.crossing
    yaw = record.robot[:, 2]
    robot_xy = record.robot[:, :2]
    robot_velocity = record.robot[:, 3:4] * np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    relative = robot_xy - body
    distance = np.hypot(*relative.T)
    t_cross = float(time[crossing])
    _, heading = record.scenario.pedestrian_start
    forward = np.array([math.cos(heading), math.sin(heading)])
    left = np.array([-forward[1], forward[0]])
    decisions = record.decisions
    onset = next((d.time_s for d in decisions if d.on_course), math.nan)
    reacted = [
        d
        for d in decisions
        if d.reason != "stop"
        and (
            abs(d.heading_change_rad) > REACTION_TURN_RAD
            or abs(d.shift_m) >= 0.005
            or d.speed_factor < 0.97
        )
    ]
    pedestrian = record.scenario.pedestrian
    # The cue: a conflict the walker can see (``mpd`` sees the robot anywhere; the others
    # within their reaction distance, or where their yielding acts: a collision predicted
    # within its time, wherever the robot is).
    reach = math.inf if pedestrian.model == "mpd" else pedestrian.reaction_distance_m
    rule = pedestrian.yielding
    # As the walker predicts it: along its way at its gait's speed (the start's heading when
    # it stands).
    speed_now = np.hypot(*velocity.T)[:, None]
    way = np.where(speed_now > 0.05, velocity / np.maximum(speed_now, 1e-9), forward)
    imminent = np.array(
        [
            time_to_collision(r, w, rule.contact_m) < rule.time_s
            for r, w in zip(relative, robot_velocity - walker_speed * way, strict=True)
        ]
    )
    conflict = ((mpd < 1.1) & (distance < reach)) | imminent
    cue = float(time[np.argmax(conflict)]) if conflict.any() else math.nan
    reaction = reacted[0].time_s if reacted else math.nan
    robot_left = float(relative[crossing] @ left)
    first_side = next((d.side for d in decisions if d.side != 0), 0)
    sides = [d.side for d in decisions if d.side != 0]
    reversals = sum(1 for a, b in itertools.pairwise(sides) if a != b)
    hesitations = reversals + sum(1 for d in decisions if d.reason == "hesitate")
    moving_robot = float(np.hypot(*robot_velocity[crossing])) > 0.05
    robot_speed = max(float(np.hypot(*robot_velocity[crossing])), 1e-9)
    heading_robot = robot_velocity[crossing] / robot_speed
    behind = moving_robot and float((body[crossing] - robot_xy[crossing]) @ heading_robot) < 0.0
    speeds = np.hypot(*velocity.T)
    # The speed drop counts from when the walker is up to speed (it starts standing).
    steady = (
        int(np.argmax(speeds >= 0.9 * walker_speed)) if (speeds >= 0.9 * walker_speed).any() else 0
    )
    first = max(steady, int(np.searchsorted(time, onset)) if math.isfinite(onset) else 0)
    on = slice(first, max(first + 1, crossing + 1))
    grid = np.array(MPD_GRID_S) + t_cross
    inside = (grid >= time[0]) & (grid <= time[-1])
    curve = np.where(inside, np.interp(grid, time, mpd), math.nan)
    plateau_at = t_cross - 1.0
    separation = record.separation_m[np.isfinite(record.separation_m)]
    every = max(1, round(PATH_STEP_S / dt))
    return {
        "collision": record.end == "collision",
        "end": record.end,
        "min_separation_m": float(separation.min()) if len(separation) else math.inf,
        "t_cross_s": t_cross,
        "crossing_distance_m": float(distance[crossing]),
        "mpd_start_m": float(mpd[min(len(mpd) - 1, round(1.0 / dt))]),
        "mpd_cross_m": float(mpd[crossing]),
        "mpd_plateau_gap_m": float(mpd[crossing] - np.interp(plateau_at, time, mpd))
        if plateau_at >= time[0]
        else math.nan,
        "onset_s": float(onset),
        "mpd_onset_m": motion.mpd_onset_m,
        "walker_mpd_share": motion.walker_share,
        "adapted": bool(reacted),
        "cue_s": cue,
        "reaction_s": float(reaction),
        "max_trim_m": float(max((abs(d.shift_m) for d in decisions), default=0.0)),
        "path_deviation_m": motion.deviation_m,
        "delay_s": motion.delay_s,
        "speed_drop": float(1.0 - np.min(speeds[on]) / walker_speed) if crossing > 0 else 0.0,
        "passed_right": robot_left > 0.0,  # the robot on its left: it went right
        "first_side": int(first_side),
        "reversals": int(reversals),
        "hesitations": int(hesitations),
        "gave_way": bool(behind),
        "mpd_curve": [None if not math.isfinite(v) else float(v) for v in curve],
        "walker_path": [[float(x), float(y)] for x, y in body[::every]],
        "robot_path": [[float(x), float(y)] for x, y in robot_xy[::every]],
    }


def run_pedestrian_validation(
    models: Sequence[str] = DECISION_MODELS,
    *,
    runs: int = 20,
    seed: int = 0,
    latency_s: float = 0.15,
    workers: int = 1,
    cache_dir: str | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> list[dict[str, object]]:
    """Every model through every scenario, ``runs`` walkers each.

    Returns:
        One row per run (:func:`measure_run`'s measures, with its model, scenario, run index
        and seed), by (model, scenario, run).

    Raises:
        ValueError: For an unknown model, a run count out of [1, 10000] or a latency out of
            [0, 1] s.
    """
    _check_runs(models, runs, latency_s)
    jobs = [(*job, cache_dir) for job in sample_runs(runs, seed, models, latency_s)]
    return _run_all(_run, jobs, "run", models, PEDESTRIAN_SCENARIOS, workers, progress)


def _check_runs(models: Sequence[str], runs: int, latency_s: float) -> None:
    unknown = sorted(set(models) - set(DECISION_MODELS))
    if unknown or not models:
        raise ValueError(
            f"models must be some of {', '.join(DECISION_MODELS)}, got {', '.join(models)}"
        )
    check_integer("runs", runs, 1, 10_000)
    check_in_range("latency", latency_s, 0.0, 1.0, "s")


def _run_all(
    run: Callable[[Any], dict[str, object]],
    jobs: Sequence[tuple[object, ...]],
    what: str,
    models: Sequence[str],
    scenarios: Iterable[str],
    workers: int,
    progress: Callable[[str, int, int], None] | None,
) -> list[dict[str, object]]:
    """Every job's row, on ``workers`` processes, by (model, scenario, run)."""
    rows: dict[int, dict[str, object]] = {}
    if progress is not None:
        progress(what, 0, len(jobs))
    for count, (k, row) in enumerate(map_jobs(run, jobs, workers=workers), start=1):
        rows[k] = row
        if progress is not None:
            progress(what, count, len(jobs))
    order = {name: i for i, name in enumerate(scenarios)}
    ranked = {name: i for i, name in enumerate(models)}
    return sorted(
        rows.values(),
        key=lambda r: (ranked[str(r["model"])], order[str(r["scenario"])], _num(r, "run")),
    )


def _num(row: dict[str, object], key: str) -> float:
    """A row's number."""
    return float(cast(float, row[key]))


@dataclass(frozen=True)
class Target:
    """One target's measure for one model.

    Attributes:
        name: ``V1`` … ``V8``.
        what: What is measured.
        value: The measure, in words and numbers.
        band: The published band it is held to.
        met: Whether it is met (``None``: an input, not counted).
    """

    name: str
    what: str
    value: str
    band: str
    met: bool | None


def _share(rows: list[dict[str, object]], key: str) -> tuple[int, int]:
    return sum(1 for r in rows if r[key]), len(rows)


def _median(rows: list[dict[str, object]], key: str) -> float:
    values = np.array([_num(r, key) for r in rows], dtype=float)
    values = values[np.isfinite(values)]
    return float(np.median(values)) if len(values) else math.nan


def _reversals(what: str, reversed_: int, n: int, band: str) -> Target:
    """V2: the passes with a side reversal, at most a tenth."""
    return Target(
        "V2", what, f"{reversed_}/{n} ({reversed_ / max(n, 1):.0%})", band, reversed_ <= 0.1 * n
    )


def _right_share(what: str, rows: list[dict[str, object]], band: str) -> Target:
    """V3: the passes to the right, with their interval (an input, not counted)."""
    right, n = _share(rows, "passed_right")
    low, high = clopper_pearson(right, n)
    value = f"{right}/{n} ({right / max(n, 1):.0%}, 95 % CI {low:.0%}-{high:.0%})"
    return Target("V3", what, value, band, None)


def pedestrian_targets(rows: list[dict[str, object]], latency_s: float) -> dict[str, list[Target]]:
    """V1-V8 per model from the validation's rows."""
    out: dict[str, list[Target]] = {}
    for model in dict.fromkeys(str(r["model"]) for r in rows):
        mine = [r for r in rows if r["model"] == model]

        def of(name: str, rows_: list[dict[str, object]] = mine) -> list[dict[str, object]]:
            return [r for r in rows_ if r["scenario"] == name]

        head_on, offset, clear = of("head-on"), of("offset"), of("clear")
        crossing, standing = of("crossing"), of("standing")
        targets = []
        # V1: no adaptation without a conflict; the MPD's plateau before the crossing.
        adapted, n_clear = _share(clear, "adapted")
        gaps = [_num(r, "mpd_plateau_gap_m") for r in head_on]
        gaps = [g for g in gaps if math.isfinite(g)]
        flat = sum(1 for g in gaps if abs(g) <= 0.1)
        onset = _median(head_on, "mpd_onset_m")
        targets.append(
            Target(
                "V1",
                "adapts only when MPD < ~1 m; MPD's plateau reached 1 s before crossing",
                f"adapted in {adapted}/{n_clear} conflict-free runs; plateau (MPD within "
                f"0.1 m of the crossing's 1 s before) in {flat}/{len(gaps)} head-on runs; "
                f"median MPD at onset {onset:.2f} m",
                "no adaptation above ~1 m; plateau before crossing (Olivier et al. 2012)",
                adapted <= 0.1 * max(n_clear, 1) and flat >= 0.8 * max(len(gaps), 1),
            )
        )
        # V2: reversals among the passes of both head-on scenarios.
        passes = head_on + offset
        reversed_ = sum(1 for r in passes if _num(r, "reversals") > 0)
        targets.append(
            _reversals(
                "the side settled early: passes with a side reversal",
                reversed_,
                len(passes),
                "≤ 10 % of passes (Knorr et al. 2016)",
            )
        )
        # V3: the side taken, an input (p_right is sampled 0.3-0.7 per walker).
        targets.append(
            _right_share(
                "passing on its right, the side undetermined (an input: p_right sampled)",
                head_on,
                "≈ 50/50 against a robot (Yamauchi et al. 2025); ~70 % right between people",
            )
        )
        # V4: head-on by path, not speed.
        deviation = _median(head_on, "path_deviation_m")
        drop = _median(head_on, "speed_drop")
        targets.append(
            Target(
                "V4",
                "head-on: by path, not speed (medians)",
                f"path deviation {deviation:.2f} m, speed drop {drop:.0%}",
                "deviation ≥ 0.3 m with the speed kept within 15 % (Huber et al. 2014)",
                deviation >= 0.3 and drop <= 0.15,
            )
        )
        # V5: the first reaction no earlier than the latency after the cue; small trims.
        delays = [
            _num(r, "reaction_s") - _num(r, "cue_s")
            for r in head_on + offset
            if math.isfinite(_num(r, "reaction_s")) and math.isfinite(_num(r, "cue_s"))
        ]
        trims = [_num(r, "max_trim_m") for r in mine]
        early = sum(1 for d in delays if d < latency_s - 0.02)
        targets.append(
            Target(
                "V5",
                "first reaction after the cue; the largest change of a landing in its swing",
                f"reaction {np.min(delays) if delays else math.nan:.2f}-"
                f"{np.max(delays) if delays else math.nan:.2f} s after the cue "
                f"({early} earlier than τ = {latency_s:.2f} s); largest trim "
                f"{max(trims, default=0.0) * 100:.1f} cm",
                "≥ τ after the cue; mid-swing trims ≤ 5 cm (Zhang et al. 2020)",
                early == 0 and max(trims, default=0.0) <= 0.05 + 1e-9,
            )
        )
        # V6: a non-reactive robot: no collision, the walker gives way at the crossing.
        moving = head_on + offset + crossing
        hits = sum(1 for r in moving if r["collision"])
        _, upper = clopper_pearson(hits, len(moving))
        # Giving way is judged where the walker adapted (the crossing's times were close).
        gave, n_cross = _share(
            [r for r in crossing if math.isfinite(_num(r, "onset_s"))], "gave_way"
        )
        targets.append(
            Target(
                "V6",
                "a non-reactive robot driving through: collisions; the walker passing behind it "
                "at the crossing",
                f"{hits}/{len(moving)} collisions (upper 95 % bound {upper:.1%}); gave way in "
                f"{gave}/{n_cross} crossings",
                "≈ 0 collisions; walkers give way (Vassallo et al. 2017)",
                hits == 0 and gave >= 0.5 * max(n_cross, 1),
            )
        )
        # V7: the clearance passing a still obstacle.
        clearance = _median(standing, "min_separation_m")
        standing_hits = sum(1 for r in standing if r["collision"])
        targets.append(
            Target(
                "V7",
                "passing a still robot: the footprint to the nearest leg (median)",
                f"{clearance:.2f} m ({standing_hits} collisions in {len(standing)})",
                "0.3-0.7 m (Hackney et al. 2013: 0.31 m young, 0.70 m older)",
                0.3 <= clearance <= 0.7 and standing_hits == 0,
            )
        )
        # V8: hesitation (a side reversal, or a step slowed before taking a side) with the
        # side undetermined against clear.
        unsure = sum(1 for r in head_on if _num(r, "hesitations") > 0)
        sure = sum(1 for r in offset if _num(r, "hesitations") > 0)
        rate_unsure = unsure / max(len(head_on), 1)
        rate_sure = sure / max(len(offset), 1)
        targets.append(
            Target(
                "V8",
                "runs with a hesitation (a side reversal, or a step slowed before a side is "
                "taken): undetermined side against clear",
                f"{unsure}/{len(head_on)} ({rate_unsure:.0%}) against {sure}/{len(offset)} "
                f"({rate_sure:.0%})",
                "more when undetermined (Honma et al. 2015)",
                rate_unsure > rate_sure,
            )
        )
        out[model] = targets
    return out


# --- Between walkers -----------------------------------------------------------------------


@dataclass(frozen=True)
class PairScenario:
    """Two walkers' encounter: where the second starts relative to the first.

    The first walker starts at the origin heading +x; the second at ``start`` (x, y,
    heading), its lateral start moved by ``offsets_m`` (uniform, either side, across its
    heading) and along its heading by up to ``along_m`` (uniform, either way).
    """

    start: tuple[float, float, float]
    offsets_m: tuple[float, float]
    along_m: float
    description: str


PAIR_SCENARIOS: dict[str, PairScenario] = {
    "walkers-head-on": PairScenario(
        (8.0, 0.0, math.pi),
        (0.0, 0.1),
        0.0,
        "two walkers head-on, 8 m apart, the side undetermined (within 0.1 m of each other's "
        "line): V1-V3, V6 between people (Olivier et al. 2012, Knorr et al. 2016)",
    ),
    "walkers-crossing": PairScenario(
        (4.0, -4.0, math.pi / 2),
        (0.0, 0.0),
        0.6,
        "two walkers crossing at 90°, each 4 m from the crossing (±0.6 m): the roles, the one "
        "passing second contributes more (Olivier et al. 2013)",
    ),
}
"""The walker–walker scenarios, by name."""


def sample_pairs(
    runs: int, seed: int, models: Sequence[str], latency_s: float
) -> list[tuple[object, ...]]:
    """The pair runs: (model, scenario, run, walker values ×2, starts, run seed, start delays).

    Both walkers sampled as the robot scenarios' are (:func:`~validation.run.scenario.
    sample_scenario`), the same for every model (common random numbers).
    """
    jobs: list[tuple[object, ...]] = []
    base = scenario("head-on")
    for s_index, (name, setup) in enumerate(PAIR_SCENARIOS.items()):
        children = np.random.SeedSequence([seed, 100 + s_index]).spawn(runs)
        for k, child in enumerate(children):
            rng = np.random.default_rng(child)
            walkers = [sample_scenario(rng, base=base) for _ in range(2)]
            low, high = setup.offsets_m
            offset = float(rng.uniform(low, high)) * (1.0 if rng.random() < 0.5 else -1.0)
            along = float(rng.uniform(-setup.along_m, setup.along_m))
            x, y, heading = setup.start
            forward = np.array([math.cos(heading), math.sin(heading)])
            left = np.array([-forward[1], forward[0]])
            where = np.array([x, y]) + offset * left - along * forward
            starts = ((0.0, 0.0, 0.0), (float(where[0]), float(where[1]), heading))
            run_seed = int(rng.integers(0, 2**31 - 1))
            delays = tuple(float(d) for d in rng.uniform(0.0, START_SPREAD_S, 2))
            for model in models:
                values = [
                    dataclasses.replace(
                        w,
                        pedestrian=dataclasses.replace(
                            w.pedestrian, model=model, latency_s=latency_s
                        ),
                    ).to_dict()
                    for w in walkers
                ]
                jobs.append((model, name, k, values[0], values[1], starts, run_seed, delays))
    return jobs


def _run_pair(job: tuple[object, ...]) -> dict[str, object]:
    """One pair run's measures (module level, so that it pickles for the workers)."""
    from validation.run.pair import measure_pair, run_pair

    model, name, index, first, second, starts, run_seed, delays, cache_dir = job
    cache = _CACHES.setdefault(str(cache_dir or ""), SwingCache(cast("str | None", cache_dir)))
    walkers = (
        Scenario.from_dict(cast(dict, first)),
        Scenario.from_dict(cast(dict, second)),
    )
    record = run_pair(
        walkers,
        cast(tuple, starts),
        seed=cast(int, run_seed),
        cache=cache,
        start_delays_s=cast(tuple, delays),
    )
    row = measure_pair(record)
    row.update(model=model, scenario=name, run=index, seed=run_seed)
    return row


def run_pair_validation(
    models: Sequence[str] = DECISION_MODELS,
    *,
    runs: int = 20,
    seed: int = 0,
    latency_s: float = 0.15,
    workers: int = 1,
    cache_dir: str | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> list[dict[str, object]]:
    """Every model through the walker–walker scenarios, ``runs`` pairs each.

    Both walkers of a pair run the same model.

    Returns:
        One row per run (:func:`~validation.run.pair.measure_pair`'s measures with its
        model, scenario, run index and seed), by (model, scenario, run).

    Raises:
        ValueError: As :func:`run_pedestrian_validation`.
    """
    _check_runs(models, runs, latency_s)
    jobs = [(*job, cache_dir) for job in sample_pairs(runs, seed, models, latency_s)]
    return _run_all(_run_pair, jobs, "pair", models, PAIR_SCENARIOS, workers, progress)


def pair_targets(rows: list[dict[str, object]]) -> dict[str, list[Target]]:
    """The targets between walkers per model, from :func:`run_pair_validation`'s rows.

    Not counted with V1-V8 (the default model is chosen on those): the same studies'
    findings, in the setting they were measured in.
    """
    out: dict[str, list[Target]] = {}
    for model in dict.fromkeys(str(r["model"]) for r in rows):
        head_on = [r for r in rows if r["model"] == model and r["scenario"] == "walkers-head-on"]
        crossing = [r for r in rows if r["model"] == model and r["scenario"] == "walkers-crossing"]
        both = head_on + crossing
        targets = []
        gaps = [
            _num(r, "mpd_cross_m") - _num(r, "mpd_before_m")
            for r in head_on
            if math.isfinite(_num(r, "mpd_before_m"))
        ]
        flat = sum(1 for g in gaps if abs(g) <= 0.1)
        targets.append(
            Target(
                "V1",
                "between walkers, head-on: MPD at the onset and the crossing (medians); "
                "its plateau 1 s before the crossing",
                f"MPD {_median(head_on, 'mpd_onset_m'):.2f} m at the onset, "
                f"{_median(head_on, 'mpd_cross_m'):.2f} m at the crossing; plateau in "
                f"{flat}/{len(gaps)}",
                "adaptation below ~1 m, plateau before the crossing (Olivier et al. 2012)",
                flat >= 0.8 * max(len(gaps), 1) and _median(head_on, "mpd_onset_m") < 1.0,
            )
        )
        reversed_ = sum(
            1 for r in head_on if _num(r, "reversals_0") > 0 or _num(r, "reversals_1") > 0
        )
        targets.append(
            _reversals(
                "between walkers, head-on: passes where either walker reversed its side",
                reversed_,
                len(head_on),
                "≤ 10 % (Knorr et al. 2016)",
            )
        )
        targets.append(
            _right_share(
                "between walkers, head-on: passed to the right (an input: p_right 0.3-0.7)",
                head_on,
                "~70 % right between people (Xiao et al. 2019)",
            )
        )
        contacts = sum(1 for r in both if r["contact"])
        _, upper = clopper_pearson(contacts, len(both))
        closest = _median(both, "min_distance_m")
        targets.append(
            Target(
                "V6",
                "between walkers: contacts (pelvises within 0.45 m); closest approach (median)",
                f"{contacts}/{len(both)} (upper 95 % bound {upper:.0%}); {closest:.2f} m",
                "≈ 0 (people do not collide)",
                contacts == 0,
            )
        )
        seconds = [
            _num(r, f"mpd_share_{1 - int(_num(r, 'first_passer'))}")
            for r in crossing
            if _num(r, "first_passer") >= 0
        ]
        seconds = [s for s in seconds if math.isfinite(s)]
        more = sum(1 for s in seconds if s > 0.5)
        share = float(np.median(seconds)) if seconds else math.nan
        targets.append(
            Target(
                "roles",
                "crossing: the share of the MPD's change made by the walker passing second",
                f"median {share:.2f}; more than half in {more}/{len(seconds)}",
                "the one giving way contributes more (Olivier et al. 2013)",
                bool(seconds) and share > 0.5,
            )
        )
        out[model] = targets
    return out
