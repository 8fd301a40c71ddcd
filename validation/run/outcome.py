"""Encounter outcomes and metrics: the seed's Fig. 5 taxonomy, proxemics, intervals.

One run's :class:`EncounterOutcome`, by priority:

- ``"collision"``: a leg section touched the robot's footprint (the pedestrian's or another
  walker's);
- ``"furniture"``: a wall or a piece of furniture touched it;
- ``"b-3"`` / ``"b-4"`` (blocking): at a landing the pedestrian found the side it had taken
  blocked — the robot moving towards it, still on a collision course (both dodged the same
  way, Fig. 5 b-3/b-4); b-3 when the pedestrian had first taken its right, b-4 its left;
- ``"timeout"``: the robot did not reach its goal in time;
- ``"b-1"`` / ``"b-2"`` (passed on opposite sides): b-1 when the pedestrian passed with the
  robot on its left (it kept to its right), b-2 with the robot on its right;
- ``"unpassed"``: the robot reached its goal but the pedestrian never went by it.

*Passed* is b-1 or b-2: reaching the goal having passed, without a collision or a blocking;
*success* is a pass whose body never came within the intimate zone (the minimum separation from
the footprint to the legs cut at every height of the chassis ≥ 0.45 m; ``success_cut`` reads
the 0.1 m cut alone, as the lab scored it before), and a *near miss* a run without collision
that came within 0.2 m (the rates need not add up to one: ``unpassed`` is none of them). The
walker's side of it (:func:`walker_motion`): its largest deviation from its line before it
crossed the robot, the time it lost on its way, and the minimal predicted distance (MPD,
Olivier et al. 2012) at its first adaptation and at the crossing. Separations are from the
robot's footprint to the nearest leg section of any walker (the legs are what the robot can
hit); zones as Hall's proxemics, as CrowdNav and SocNavBench use them: intimate < 0.45 m,
personal 0.45-1.2 m. Rates carry Clopper-Pearson (exact binomial) 95 % intervals: zero events
in N runs still bound the rate above by ≈ 3.7/N.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.stats import beta

from common.motion import minimal_predicted_distance
from validation.run.simulation import EncounterRecord

__all__ = [
    "CHASSIS_HEIGHTS_M",
    "INTIMATE_M",
    "NEAR_MISS_M",
    "OUTCOMES",
    "PERSONAL_M",
    "EncounterOutcome",
    "body_separation_m",
    "clopper_pearson",
    "encounter_outcome",
    "mpd_shares",
    "passing_side",
    "rescore_success",
    "same_way_dodge",
    "walker_motion",
]

INTIMATE_M = 0.45
"""Upper edge of the intimate zone [m]."""
PERSONAL_M = 1.2
"""Upper edge of the personal zone [m]."""
NEAR_MISS_M = 0.2
"""A run that never collided but came closer than this is a near miss [m]."""
OUTCOMES = ("b-1", "b-2", "b-3", "b-4", "collision", "furniture", "timeout", "unpassed")
"""Outcome labels."""


def clopper_pearson(events: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact binomial interval for a rate: ``events`` in ``trials``.

    Lower = B(α/2; k, n − k + 1), upper = B(1 − α/2; k + 1, n − k), with B the beta quantile
    (0 and 1 at the ends).

    Raises:
        ValueError: If the counts are not 0 ≤ events ≤ trials, trials ≥ 1.
    """
    if not (trials >= 1 and 0 <= events <= trials):
        raise ValueError(f"need 0 <= events <= trials and trials >= 1, got {events}/{trials}")
    if not (0.0 < confidence < 1.0):
        raise ValueError(f"confidence must be in (0, 1), got {confidence!r}")
    alpha = 1.0 - confidence
    low = 0.0 if events == 0 else float(beta.ppf(alpha / 2, events, trials - events + 1))
    high = 1.0 if events == trials else float(beta.ppf(1 - alpha / 2, events + 1, trials - events))
    return low, high


@dataclass(frozen=True)
class EncounterOutcome:
    """One run's outcome and figures.

    Attributes:
        controller: The controller's name.
        seed: The run's seed.
        outcome: One of :data:`OUTCOMES`.
        success: Passed (see ``passed``) and the body never inside the intimate zone:
            ``min_body_separation_m`` ≥ :data:`INTIMATE_M` (0.45 m; Hall's intimate zone, the
            passing distances of Pacchierotti et al. 2006, Neggers et al. 2022).
        passed: Reached the goal with neither collision nor blocking (the success of earlier
            versions).
        near_miss: No collision, but a walker's leg closer than :data:`NEAR_MISS_M` to the
            footprint.
        collision: A leg touched the footprint (the pedestrian's or another walker's).
        furniture_collision: A wall or furniture touched it.
        collided_with: ``"pedestrian"``, ``"walker"`` (another), ``"furniture"`` or ``""``.
        blocking: Outcome b-3 or b-4.
        timeout: The goal was not reached in time.
        min_separation_m: Smallest footprint-to-leg distance, any walker [m].
        min_scene_separation_m: Smallest footprint-to-furniture (or wall) distance [m] (inf
            in an empty scene).
        intimate_s: Time with a walker's legs closer than 0.45 m [s].
        personal_s: Time at 0.45-1.2 m [s].
        time_to_goal_s: When the robot reached its goal [s] (NaN if it did not).
        path_length_ratio: Robot path length over the straight distance from its start to
            where it ended (1: a straight line).
        path_irregularity_rad: Mean |heading − direction to goal| [rad] (SocNavBench).
        dances: Times the pedestrian changed its side.
        same_way: Robot and walker dodged the same way at once, from the motion alone
            (:func:`same_way_dodge`, a cross-check of blocking).
        turn_start_s: The controller's first turn start [s] (NaN: it never turned).
        turn_after_true_landing_s: That turn's start minus the nearest true heel strike [s]
            (NaN: no turn).
        turn_after_estimated_landing_scans: Scans from the scan at which the tracker last
            reported a landing to that turn's start (0: the same scan; NaN: no turn or no
            landing before it).
        turn_after_dated_landing_s: That turn's start minus the time the tracker gives that
            landing [s] (it dates a landing when the foot's speed fell below v_min, and
            reports it once the foot has stayed still a few scans).
        pedestrian_side: The side the pedestrian first took (−1 right, +1 left, 0 none).
        scenario: The scenario's name.
        scene: The scene (a preset's name or a scene file).
        walkers: The walkers in it, the pedestrian among them.
        p_comply: The pedestrian's compliance.
        noise_sigma_m: The sensor's range noise [m].
        duration_s: Simulated time [s].
        walker_deviation_m: The walker's largest deviation from its line before it crossed
            the robot [m] (:func:`walker_motion`).
        walker_delay_s: The time it lost on its way [s].
        mpd_onset_m: The MPD when it first adapted [m] (NaN: it never did).
        mpd_cross_m: The MPD at the closest approach [m].
        min_body_separation_m: The smallest distance from the footprint to the walker's legs
            at any of the chassis' heights (:func:`body_separation_m`) [m]: the 0.1 m cut's
            ``min_separation_m`` or less.
        success_cut: ``success`` with the 0.1 m cut's ``min_separation_m`` in place of the
            body's (the success of earlier versions, ≥ ``success``).
        robot_delay_s: The time the walkers cost the robot: its time to goal over the same
            controller's with no one about [s] (:func:`~validation.run.simulation.
            empty_run_time_s`; NaN when either run missed the goal, or for a controller not
            in :data:`control.CONTROLLERS`).
        walker_mpd_share: The walker's share of the MPD's change from its onset to the
            crossing, the robot's the rest (:attr:`WalkerMotion.walker_share`).
        walker_model: The pedestrian's decision model
            (:data:`~biped.pedestrian.DECISION_MODELS`).
        latency_s: Its perceptual latency [s].

    Nothing in it depends on the machine: the wall time is the record's
    (:attr:`EncounterRecord.real_time_factor`).
    """

    controller: str
    seed: int
    outcome: str
    success: bool
    collision: bool
    furniture_collision: bool
    collided_with: str
    blocking: bool
    timeout: bool
    min_separation_m: float
    min_scene_separation_m: float
    intimate_s: float
    personal_s: float
    time_to_goal_s: float
    path_length_ratio: float
    path_irregularity_rad: float
    dances: int
    same_way: bool
    turn_start_s: float
    turn_after_true_landing_s: float
    turn_after_estimated_landing_scans: float
    turn_after_dated_landing_s: float
    pedestrian_side: int
    scenario: str
    scene: str
    walkers: int
    p_comply: float
    noise_sigma_m: float
    duration_s: float
    passed: bool = False
    near_miss: bool = False
    walker_deviation_m: float = math.nan
    walker_delay_s: float = math.nan
    mpd_onset_m: float = math.nan
    mpd_cross_m: float = math.nan
    walker_mpd_share: float = math.nan
    min_body_separation_m: float = math.nan
    success_cut: bool = False
    robot_delay_s: float = math.nan
    walker_model: str = "seed"
    latency_s: float = 0.0

    def to_dict(self) -> dict[str, object]:
        """Plain values (a row of the results table)."""
        return asdict(self)


def passing_side(record: EncounterRecord) -> int:
    """Where the robot was when the pedestrian passed it: +1 on its left, −1 right, 0 never.

    The passing instant is the first scan at which the pedestrian's body (the mean of its
    section centroids) is behind the robot's turning centre along the robot's heading; the
    side is the sign of the robot's offset across the pedestrian's walking direction.
    """
    body = np.nanmean(record.section_centroid, axis=1)
    robot_xy, yaw = record.robot[:, :2], record.robot[:, 2]
    heading = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    along = np.einsum("ij,ij->i", body - robot_xy, heading)
    behind = np.nonzero(np.isfinite(along) & (along < 0.0))[0]
    if len(behind) == 0:
        return 0
    k = int(behind[0])
    _, walking = record.scenario.pedestrian_start
    window = max(0, k - 10)
    motion = body[k] - body[window]
    direction = motion if np.all(np.isfinite(motion)) and np.hypot(*motion) > 1e-3 else None
    if direction is None:
        direction = np.array([math.cos(walking), math.sin(walking)])
    left = np.array([-direction[1], direction[0]])
    return 1 if float((robot_xy[k] - body[k]) @ left) > 0.0 else -1


SAME_WAY_MPS = 0.1
"""Lateral speed above which robot and walker are seen dodging [m/s]."""
SAME_WAY_S = 0.3
"""How long both must dodge the same way, closer than :data:`SAME_WAY_RANGE_M` [s]."""
SAME_WAY_RANGE_M = 2.5
"""Footprint-to-leg separation within which a same-way dodge counts [m]."""


def same_way_dodge(record: EncounterRecord) -> bool:
    """Whether robot and walker moved sideways the same way at once, from the motion alone.

    A cross-check of the b-3/b-4 label (which is the walker's own "my side is blocked"):
    across the robot's path (start to goal), the robot's and the walker's lateral speeds —
    the walker's body is the mean of its sections, smoothed over 0.25 s, less its initial
    walking velocity's component across the path — both exceed
    :data:`SAME_WAY_MPS` with the same sign for :data:`SAME_WAY_S` while the separation is
    under :data:`SAME_WAY_RANGE_M`. It needs no model of the walker, so it applies to any
    recorded encounter.
    """
    time = record.time_s
    if len(time) < 3:
        return False
    dt = float(np.median(np.diff(time)))
    path = record.goal_xy - record.robot[0, :2]
    across = np.array([-path[1], path[0]]) / max(float(np.hypot(*path)), 1e-12)
    body = np.nanmean(record.section_centroid, axis=1) @ across
    body = np.interp(time, time[np.isfinite(body)], body[np.isfinite(body)])
    window = max(1, round(0.25 / dt))
    body = np.convolve(body, np.ones(window) / window, mode="same")
    # The walker's own line may slant across the path: its dodge is what it adds to that.
    _, heading = record.scenario.pedestrian_start
    nominal = record.scenario.gait().speed_mps * float(
        np.array([math.cos(heading), math.sin(heading)]) @ across
    )
    walker = np.gradient(body, time) - nominal
    robot = np.gradient(record.robot[:, :2] @ across, time)
    same = (
        (np.abs(walker) > SAME_WAY_MPS)
        & (np.abs(robot) > SAME_WAY_MPS)
        & (np.sign(walker) == np.sign(robot))
        & (record.separation_m < SAME_WAY_RANGE_M)
    )
    longest = run = 0
    for flag in same[window:-window] if len(same) > 2 * window else same:
        run = run + 1 if flag else 0
        longest = max(longest, run)
    return bool(longest * dt >= SAME_WAY_S)


@dataclass(frozen=True)
class WalkerMotion:
    """The pedestrian's motion through a run, as the studies measure it.

    Attributes:
        body: Its pelvis over a stride's moving average (the sway averaged out), (n, 2) [m].
        velocity: Its velocity, (n, 2) [m/s].
        mpd_m: The minimal predicted distance to the robot's centre at each scan (n,) [m].
        crossing: The scan of the closest approach of the two.
        deviation_m: Its largest distance from its starting line before the crossing [m].
        delay_s: The time it lost: how far it is behind its start line's walk at its gait's
            speed at the run's end, in seconds of that walk (the start from standing
            included, as in every run) [s].
        mpd_onset_m: The MPD when it first adapted (NaN: it never did) [m].
        walker_share: The walker's share of the MPD's change from its onset to the crossing
            (Olivier et al. 2013 split it between the two walkers): the change its own
            velocity changes made, over the change both made (:func:`mpd_shares`); NaN when
            it never adapted or the MPD changed by less than 1 cm.
    """

    body: np.ndarray
    velocity: np.ndarray
    mpd_m: np.ndarray
    crossing: int
    deviation_m: float
    delay_s: float
    mpd_onset_m: float
    walker_share: float = math.nan


def mpd_shares(
    relative_xy: np.ndarray, own_velocity: np.ndarray, other_velocity: np.ndarray
) -> tuple[float, float]:
    """How much each agent's velocity changes moved the MPD between two agents [m].

    The MPD depends on the relative velocity alone (the positions move along it), so its change
    from one sample to the next is split between the two velocity changes, each taken
    half with the other's old velocity and half with its new one (the symmetric split, exact
    for the sum: the two parts add up to the change at the new position).

    Args:
        relative_xy: The other's position relative to one's own, (n, 2) [m].
        own_velocity: One's velocity, (n, 2) [m/s].
        other_velocity: The other's, (n, 2) [m/s].

    Returns:
        One's part and the other's, summed over the samples [m].
    """
    r = np.asarray(relative_xy, dtype=float)[1:]
    a0, a1 = own_velocity[:-1], own_velocity[1:]
    b0, b1 = other_velocity[:-1], other_velocity[1:]

    def mpd(b: np.ndarray, a: np.ndarray) -> np.ndarray:
        return minimal_predicted_distance(r, b - a)[0]

    own = 0.5 * ((mpd(b0, a1) - mpd(b0, a0)) + (mpd(b1, a1) - mpd(b1, a0)))
    other = 0.5 * ((mpd(b1, a0) - mpd(b0, a0)) + (mpd(b1, a1) - mpd(b0, a1)))
    return float(np.sum(own)), float(np.sum(other))


def walker_motion(record: EncounterRecord) -> WalkerMotion:
    """The pedestrian's motion, its deviation and delay, and the MPD over the run."""
    time = record.time_s
    dt = float(np.median(np.diff(time))) if len(time) > 1 else 1.0
    gait = record.scenario.gait()
    pelvis = record.q[:, :2].astype(float)
    window = max(1, round(gait.period_s / dt))
    kernel = np.ones(window) / window
    padded = np.pad(pelvis, ((window // 2, window - 1 - window // 2), (0, 0)), mode="edge")
    body = np.stack([np.convolve(padded[:, i], kernel, mode="valid") for i in range(2)], 1)
    velocity = np.gradient(body, dt, axis=0) if len(body) > 1 else np.zeros_like(body)
    yaw = record.robot[:, 2]
    robot_velocity = record.robot[:, 3:4] * np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    relative = record.robot[:, :2] - body
    mpd, _ = minimal_predicted_distance(relative, robot_velocity - velocity)
    crossing = int(np.argmin(np.hypot(*relative.T)))
    start_xy, heading = record.scenario.pedestrian_start
    forward = np.array([math.cos(heading), math.sin(heading)])
    left = np.array([-forward[1], forward[0]])
    lateral = (body - start_xy) @ left
    progress = float((pelvis[-1] - start_xy) @ forward)
    nominal = min(
        gait.speed_mps * float(time[-1] - time[0]), record.scenario.pedestrian.walk_distance_m
    )
    onset = next((d.time_s for d in record.decisions if d.on_course), math.nan)
    share = math.nan
    if math.isfinite(onset):
        first = int(np.searchsorted(time, onset))
        span = slice(first, max(first, crossing) + 1)
        own, other = mpd_shares(relative[span], velocity[span], robot_velocity[span])
        if abs(own + other) >= 0.01:
            share = own / (own + other)
    return WalkerMotion(
        body=body,
        velocity=velocity,
        mpd_m=mpd,
        crossing=crossing,
        deviation_m=float(np.max(np.abs(lateral[: crossing + 1]))),
        delay_s=max(0.0, nominal - progress) / gait.speed_mps,
        mpd_onset_m=float(np.interp(onset, time, mpd)) if math.isfinite(onset) else math.nan,
        walker_share=share,
    )


CHASSIS_HEIGHTS_M = (0.02, 0.18, 0.26, 0.34)
"""Where the legs are cut for the body's separation besides the laser's plane (the record's
separation) [m]: the PowerBot's chassis box spans 0.01-0.37 m above the floor (its URDF), and
the legs below 0.37 m (the toes in front of the 0.1 m cut, the shank behind it as it swings)
can come closer to it than the laser's cut."""

BODY_NEAR_M = 1.0
"""The body's separation is computed where the 0.1 m cut's is below this [m]; further away
only the intimate zone's edge matters and the cut's is kept."""


def body_separation_m(record: EncounterRecord) -> np.ndarray:
    """The footprint's distance to the walker's legs at every chassis height, per scan [m].

    The lowest of the record's separation (the laser's cut) and, over
    :data:`CHASSIS_HEIGHTS_M`,
    :func:`~validation.run.simulation.footprint_separation`, at the scans where the 0.1 m
    cut's separation is below :data:`BODY_NEAR_M` (elsewhere the cut's); the pedestrian's
    legs (the human model is a lower body: no arms or trunk at the chassis' height).
    """
    from robot.base import BaseState
    from validation.run.simulation import footprint_separation, subject

    scenario = record.scenario
    _, sectioner = subject(scenario.height_m, scenario.mass_kg)
    out = np.array(record.separation_m, dtype=float)
    for k in np.nonzero(out < BODY_NEAR_M)[0]:
        x, y, yaw = (float(v) for v in record.robot[k, :3])
        base = BaseState(x, y, yaw)
        for height in CHASSIS_HEIGHTS_M:
            sections = sectioner.sections(record.q[k], height)
            out[k] = min(out[k], footprint_separation(record.footprint_m, base, sections))
    return out


def _robot_delay_s(record: EncounterRecord) -> float:
    """The robot's time to goal over its empty run's (see :class:`EncounterOutcome`)."""
    from control import CONTROLLERS
    from validation.run.simulation import empty_run_time_s

    if record.end != "goal" or record.controller not in CONTROLLERS:
        return math.nan
    return float(record.time_s[-1]) - empty_run_time_s(record.scenario, record.controller)


def encounter_outcome(record: EncounterRecord) -> EncounterOutcome:
    """The outcome and figures of one run (see the module's docstring)."""
    time = record.time_s
    separation = record.separation_m
    if len(record.others_separation_m) == len(separation):
        separation = np.minimum(separation, record.others_separation_m)
    dt = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    collision = record.end in ("collision", "walker")
    furniture = record.end == "furniture"
    blocked = any(d.blocked for d in record.decisions)
    first_side = next((d.side for d in record.decisions if d.side != 0), 0)
    if collision:
        outcome = "collision"
    elif furniture:
        outcome = "furniture"
    elif blocked:
        outcome = "b-3" if first_side <= 0 else "b-4"
    elif record.end != "goal":
        outcome = "timeout"
    else:
        side = passing_side(record)
        outcome = "b-1" if side > 0 else "b-2" if side < 0 else "unpassed"
    xy = record.robot[:, :2]
    length = float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0
    straight = float(np.hypot(*(xy[-1] - xy[0]))) if len(xy) > 1 else 0.0
    to_goal = record.goal_xy - xy
    bearing = np.arctan2(to_goal[:, 1], to_goal[:, 0])
    irregularity = np.abs(np.remainder(record.robot[:, 2] - bearing + np.pi, 2 * np.pi) - np.pi)
    moving = np.hypot(*to_goal.T) > 0.3
    turns = [e for e in record.control_events if e.kind == "turn_start"]
    turn_start = float(turns[0].time_s) if turns else math.nan
    strikes = np.array([e.time_s for e in record.events if e.kind == "heel_strike"])
    after_true = (
        turn_start - float(strikes[np.argmin(np.abs(strikes - turn_start))])
        if turns and len(strikes)
        else math.nan
    )
    reported = [r for _, _, r in record.estimated_landings if r <= turn_start + 1e-9]
    dated = [t for t, _, r in record.estimated_landings if r <= turn_start + 1e-9]
    after_reported = (
        round((turn_start - reported[-1]) / dt) if turns and reported and dt else math.nan
    )
    after_dated = turn_start - dated[-1] if turns and dated else math.nan
    finite = separation[np.isfinite(separation)]
    min_separation = float(finite.min()) if len(finite) else math.inf
    body = body_separation_m(record)
    if len(record.others_separation_m) == len(body):  # the others at the laser's cut
        body = np.minimum(body, record.others_separation_m)
    finite_body = body[np.isfinite(body)]
    min_body = float(finite_body.min()) if len(finite_body) else math.inf
    motion = walker_motion(record) if len(time) > 1 else None
    return EncounterOutcome(
        controller=record.controller,
        seed=record.seed,
        outcome=outcome,
        success=outcome in ("b-1", "b-2") and min_body >= INTIMATE_M,
        collision=collision,
        furniture_collision=furniture,
        collided_with={"collision": "pedestrian", "walker": "walker", "furniture": "furniture"}.get(
            record.end, ""
        ),
        blocking=blocked and not (collision or furniture),
        timeout=outcome == "timeout",
        min_separation_m=min_separation,
        min_scene_separation_m=float(record.scene_separation_m.min())
        if len(record.scene_separation_m)
        else math.inf,
        intimate_s=float(np.count_nonzero(separation < INTIMATE_M) * dt),
        personal_s=float(
            np.count_nonzero((separation >= INTIMATE_M) & (separation < PERSONAL_M)) * dt
        ),
        time_to_goal_s=float(time[-1]) if record.end == "goal" else math.nan,
        path_length_ratio=length / straight if straight > 0 else math.nan,
        path_irregularity_rad=float(irregularity[moving].mean()) if moving.any() else 0.0,
        dances=sum(1 for d in record.decisions if d.changed) - (1 if first_side else 0),
        same_way=same_way_dodge(record),
        turn_start_s=turn_start,
        turn_after_true_landing_s=float(after_true),
        turn_after_estimated_landing_scans=float(after_reported),
        turn_after_dated_landing_s=float(after_dated),
        pedestrian_side=int(first_side),
        scenario=record.scenario.name,
        scene=record.scenario.scene,
        walkers=record.scenario.walkers,
        p_comply=record.scenario.pedestrian.p_comply,
        noise_sigma_m=record.scenario.laser_spec().noise_sigma_m,
        duration_s=record.duration_s,
        passed=outcome in ("b-1", "b-2"),
        near_miss=not (collision or furniture) and min_separation < NEAR_MISS_M,
        walker_deviation_m=motion.deviation_m if motion else math.nan,
        walker_delay_s=motion.delay_s if motion else math.nan,
        mpd_onset_m=motion.mpd_onset_m if motion else math.nan,
        mpd_cross_m=float(motion.mpd_m[motion.crossing]) if motion else math.nan,
        walker_mpd_share=motion.walker_share if motion else math.nan,
        min_body_separation_m=min_body,
        success_cut=outcome in ("b-1", "b-2") and min_separation >= INTIMATE_M,
        robot_delay_s=_robot_delay_s(record),
        walker_model=record.scenario.pedestrian.model,
        latency_s=record.scenario.pedestrian.latency_s,
    )


def rescore_success(folder: Path, row: dict[str, object]) -> None:
    """Score a row of ``folder`` written before ``success`` read the body's separation, as now.

    Rows from then have ``success`` on the 0.1 m cut and, from the version that added the
    body's separation, ``success_body``: they become ``success_cut`` and ``success``.

    Raises:
        ValueError: For a row older than the body's separation (it cannot be scored again).
    """
    if "success_cut" in row:
        return
    if "success_body" not in row:
        raise ValueError(
            f"{folder} holds runs scored on the 0.1 m cut alone, from before the body's "
            "separation: run the evaluation again (pedlab evaluate --force)"
        )
    cut, body, items = row["success"], row["success_body"], list(row.items())
    row.clear()  # the columns in the order the outcome has them now
    for key, value in items:
        if key == "success_body":
            row["success_cut"] = cut
        else:
            row[key] = body if key == "success" else value
