"""Initiation: a person is born only from walking evidence.

Candidates that no person took and that are not on background (:mod:`estimation.background`)
form **hypotheses**: a pair of candidates 0.05-0.8 m apart (two legs), or one cluster (far away
the beams are too sparse to part the legs). Each hypothesis follows its midpoint from scan to
scan by nearest neighbour within what a walker covers (``max_speed_mps`` × Δt plus a slack),
each of a pair's legs within what a foot covers (``max_leg_speed_mps`` × Δt plus the slack: a
chain of pairs must not hop from one walker's legs to a walker's beside it by way of a pair of
one leg of each), never jumping across its travel by more than a step width
(``max_lateral_jump_m``: a single cluster that hops from a walker's leg to a leg of the walker
beside it travels on as straight), and may miss scans. Over the last
:attr:`InitiationParameters.window_s` it is confirmed as a person when, all together (M-of-N,
in seconds so that 7.5 Hz and 75 Hz are alike):

- it was matched in at least :attr:`InitiationParameters.min_hit_fraction` of the scans,
  counted in 0.1 s bins (a bin is matched when one of its scans is);
- judged on its midpoint's path sampled every 0.1 s (at any scan rate):
- its midpoint travelled at least :attr:`InitiationParameters.min_travel_m`, no faster than
  ``max_speed_mps``, along a path at least :attr:`InitiationParameters.min_straightness` straight
  (clutter that hops between neighbours zig-zags), and moved forward at
  :attr:`InitiationParameters.min_progress_fraction` of its steps (a walker's midpoint advances
  scan after scan; hopping clutter stands, then jumps);
- its legs alternated: the along-track distance between the two legs changed by at least
  :attr:`InitiationParameters.min_leg_swing_m` (a walker's legs overtake each other; a cart, a
  door or a pair of chair legs pushed along do not), and stayed within
  :attr:`InitiationParameters.max_pair_lateral_m` of each other across the travel (a walker's
  feet are a step width apart; a leg of each of two walkers side by side is not). A
  single-cluster hypothesis shows no alternation and must travel
  :attr:`InitiationParameters.single_travel_factor` times as far, and stand, in at least
  :attr:`InitiationParameters.min_free_fraction` of its matched scans,
  where the world model saw empty space at another time
  (:meth:`~estimation.background.StaticWorldModel.seen_free`): fragments of a wall or of a row
  of chair legs that come and go one after another travel straight as a walker does, but
  never over space that was empty. A pair must stand where empty space was seen in
  :attr:`InitiationParameters.min_pair_free_fraction` of its returns (one place will do in a
  log's first second): furniture legs a driving robot's parallax reveals one after another pair
  up and alternate too. The test asks about the clusters' middle returns, on the surface the
  beams hit.

:attr:`InitiationParameters.warmup_s` can hold births back at the start of a stream: until the
background map has seen furniture stand still, a chair's legs and a walker's are alike to it,
and clutter hopping between neighbours can pass for walking.

The legs of a new person are named by the walking direction: the one on its left is the left
leg. A person born from one cluster has one leg hidden behind the other (or both in one
cluster): its two legs start 10 cm apart across the walking direction, and its
:attr:`Birth.sides_known` is ``False`` — the person names them when it first sees both
(:class:`~estimation.person.Person`). Furniture never moves, so never becomes a person.
"""

from __future__ import annotations

import bisect
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from common.checks import check_in_range, check_interval
from common.kernels import compiled as resolve_compiled
from estimation.legs import LegCandidate

__all__ = ["Birth", "InitiationParameters", "PersonInitiator"]

_SINGLE_HALF_GAP_M = 0.05  # a single cluster's two legs start this far either side of it
_COLD_FREE_S = 0.15  # before the map has watched long, a place seen free this long will do
_PATH_STEP_S = 0.1  # the midpoint path is judged at this spacing, so noise at 75 Hz is not
# taken for zig-zags


def _resampled(times: np.ndarray, points: np.ndarray, step_s: float) -> np.ndarray:
    """The points at least ``step_s`` apart in time (the first and the last always kept)."""
    keep = [0]
    for k in range(1, len(times)):
        if times[k] - times[keep[-1]] >= step_s - 1e-9:
            keep.append(k)
    if keep[-1] != len(times) - 1:
        keep.append(len(times) - 1)
    return points[keep]


@dataclass(frozen=True)
class InitiationParameters:
    """Walking evidence that starts a person.

    Attributes:
        window_s: The window the evidence is judged over [s], in (0, 10].
        min_hit_fraction: Share of the window's scans the hypothesis must be matched in (M of
            N) [-], in (0, 1].
        min_travel_m: Net travel of the midpoint over the window [m], in (0, 5].
        max_speed_mps: Fastest walker [m/s], in (0, 10].
        min_straightness: Net travel over path length [-], in [0, 1].
        min_progress_fraction: Share of the matched steps in which the midpoint moved forward
            along the travel [-], in [0, 1].
        min_leg_swing_m: Change of the along-track distance between the legs [m], in [0, 1].
        single_travel_factor: A single cluster must travel this many times ``min_travel_m``.
        min_free_fraction: Share of a single cluster's matched scans in which it stood where
            empty space was seen [-], in [0, 1] (0: not asked).
        max_long_hit_fraction: Most of a single cluster's returns that may lie where the
            beams had been hitting for ``long_hit_s`` already when they were measured [-], in
            [0, 1] (1: not asked): with the sensor moving (and its odometry drifting), a thin
            chair leg is caught by a beam in some scans and missed in others, never hit often
            enough to become background, and beams passing a centimetre beside it "see" its
            place free; but it has been hit, now and then, all along.
        long_hit_s: How long [s], in (0, 60].
        max_single_hop_fraction: Most of a single cluster's travel one 0.1 s step of its path
            may make [-], in (0, 1]: a foot's swing lasts 0.3 s or more, so a walker's travel
            spreads over several steps (at most 0.88 of it in one on the shared real logs, 0.80
            in the simulator's crowds), where a cluster that hops from one chair tube to the
            next and stands makes all of it at once.
        min_pair_free_fraction: The same for a pair's legs [-], in [0, 1] (0: not asked),
            once the stream has run ``pair_free_after_s``: a moving robot's view opens on
            furniture legs that were hidden, not yet background, which hop from one to the
            next as its parallax changes and pass for two walking legs, where no beam ever
            passed. A walker's old places are free once it has left them, and the places it
            walks into were free before.
        pair_free_after_s: Until this long after the first scan a pair's evidence needs only
            one place seen free [s], in [0, 60]: at a log's start a walker present from the
            first scan has left few places it stood in (on the shared positive_4 log 6 % of
            its first second's), furniture none.
        pair_distance_m: (closest, farthest) two legs of one person [m].
        jump_slack_m: Added to max_speed × Δt for the nearest-neighbour gate [m].
        max_leg_speed_mps: No foot moves faster [m/s], in (0, 50]: a pair's legs each stay
            within this speed × Δt plus ``jump_slack_m`` of the hypothesis' legs.
        max_lateral_jump_m: Farthest a hypothesis' midpoint moves across its travel from one
            match to the next, once it has travelled ``min_travel_m`` / 2 [m], in (0, 5].
        max_pair_lateral_m: A pair's legs are at most this far apart across the travel, in
            the median over the window [m], in (0, 5].
        exclusion_m: Candidates this near a tracked person's leg start nothing [m].
        warmup_s: No birth this soon after the first scan [s], in [0, 60]. About 1.5 s is
            the time a cell hit at every scan takes to become background; the default is 0:
            a warm-up loses a walker present from the start, and the free-space test keeps
            the furniture of the first seconds from becoming a person.
        replay_s: How far back a hypothesis keeps its matched scans [s], in [0, 30]: the
            evidence is judged over ``window_s``, but a walker who starts slowly (a first
            half step, 0.9 m/s) shows it only after its first second, and the scans before
            the window are still its. A birth carries them
            (:attr:`Birth.earlier`), and the tracker retrodicts the person over them too; the
            person's online state is the window's replay, as without them.
    """

    window_s: float = 1.0
    min_hit_fraction: float = 0.7
    min_travel_m: float = 0.25
    max_speed_mps: float = 2.5
    min_straightness: float = 0.7
    min_progress_fraction: float = 0.7
    min_leg_swing_m: float = 0.1
    single_travel_factor: float = 1.5
    min_free_fraction: float = 0.5
    max_long_hit_fraction: float = 0.3
    long_hit_s: float = 1.5
    max_single_hop_fraction: float = 0.95
    min_pair_free_fraction: float = 0.25
    pair_free_after_s: float = 1.0
    pair_distance_m: tuple[float, float] = (0.05, 0.8)
    jump_slack_m: float = 0.1
    max_leg_speed_mps: float = 6.0
    max_lateral_jump_m: float = 0.3
    max_pair_lateral_m: float = 0.4
    exclusion_m: float = 0.5
    warmup_s: float = 0.0
    replay_s: float = 3.0

    def __post_init__(self) -> None:
        check_in_range("window_s", self.window_s, 0.0, 10.0, "s", open_low=True)
        check_in_range("replay_s", self.replay_s, 0.0, 30.0, "s")
        check_in_range("min_hit_fraction", self.min_hit_fraction, 0.0, 1.0, open_low=True)
        check_in_range("min_travel_m", self.min_travel_m, 0.0, 5.0, "m", open_low=True)
        check_in_range("max_speed_mps", self.max_speed_mps, 0.0, 10.0, "m/s", open_low=True)
        check_in_range("min_straightness", self.min_straightness, 0.0, 1.0)
        check_in_range("min_progress_fraction", self.min_progress_fraction, 0.0, 1.0)
        check_in_range("min_leg_swing_m", self.min_leg_swing_m, 0.0, 1.0, "m")
        check_in_range("single_travel_factor", self.single_travel_factor, 1.0, 10.0)
        check_in_range("min_free_fraction", self.min_free_fraction, 0.0, 1.0)
        check_in_range("max_long_hit_fraction", self.max_long_hit_fraction, 0.0, 1.0)
        check_in_range("long_hit_s", self.long_hit_s, 0.0, 60.0, "s", open_low=True)
        check_in_range(
            "max_single_hop_fraction", self.max_single_hop_fraction, 0.0, 1.0, open_low=True
        )
        check_in_range("min_pair_free_fraction", self.min_pair_free_fraction, 0.0, 1.0)
        check_in_range("pair_free_after_s", self.pair_free_after_s, 0.0, 60.0, "s")
        check_in_range("jump_slack_m", self.jump_slack_m, 0.0, 2.0, "m")
        check_in_range("max_leg_speed_mps", self.max_leg_speed_mps, 0.0, 50.0, "m/s", open_low=True)
        check_in_range("max_lateral_jump_m", self.max_lateral_jump_m, 0.0, 5.0, "m", open_low=True)
        check_in_range("max_pair_lateral_m", self.max_pair_lateral_m, 0.0, 5.0, "m", open_low=True)
        check_in_range("exclusion_m", self.exclusion_m, 0.0, 5.0, "m")
        check_in_range("warmup_s", self.warmup_s, 0.0, 60.0, "s")
        check_interval("pair_distance_m", self.pair_distance_m, 0.0, 2.0, "m")


@dataclass(frozen=True)
class Birth:
    """A person the walking evidence confirmed.

    Attributes:
        left: The left leg's position [m].
        right: The right leg's position [m].
        direction: Unit vector of the hypothesis' travel over the window.
        sides_known: Whether two clusters were seen (``False``: one cluster, the names are a
            guess until both legs are seen apart).
        history: The evidence of the birth, oldest first: per matched scan of the window, its
            time and the hypothesis' candidates; the last entry is this scan's. ``left`` and
            ``right`` are the first entry's legs, named as the last entry shows them (for one
            cluster, a guess: side by side across the travel), so a person can be started at
            the window's start and replayed up to now
            (:class:`~estimation.tracker.MultiPersonTracker`).
        current: For one cluster, the legs (left, right) to start the person from at this
            scan: its replay only dates the window's rows, for a cluster that hopped from leg
            to leg leaves the legs' filters worse than a fresh start (on the accuracy
            report's walkers, 1.8 times the hidden-leg error).
        earlier: The hypothesis' matched scans before the window (within
            :attr:`InitiationParameters.replay_s`), oldest first, as ``history``'s entries.
        earlier_legs: The legs (left, right) at the first of them, named as ``left`` and
            ``right`` are; ``None`` without ``earlier``.
    """

    left: np.ndarray
    right: np.ndarray
    direction: np.ndarray
    sides_known: bool
    history: tuple[tuple[float, tuple[LegCandidate, ...]], ...] = ()
    current: tuple[np.ndarray, np.ndarray] | None = None
    speed_mps: float = 0.0
    earlier: tuple[tuple[float, tuple[LegCandidate, ...]], ...] = ()
    earlier_legs: tuple[np.ndarray, np.ndarray] | None = None


@dataclass
class _Hypothesis:
    single: bool
    times: deque[float] = field(default_factory=deque)
    midpoints: deque[np.ndarray] = field(default_factory=deque)
    pairs: deque[tuple[np.ndarray, np.ndarray]] = field(default_factory=deque)
    found: deque[tuple[LegCandidate, ...]] = field(default_factory=deque)  # per matched scan
    members: tuple[int, ...] = ()  # candidate indices at the last match
    # Matched scans older than the window: (time, pair, found), for the retrodiction.
    past: deque[tuple[float, tuple[np.ndarray, np.ndarray], tuple[LegCandidate, ...]]] = field(
        default_factory=deque
    )

    def add(
        self,
        time_s: float,
        a: np.ndarray,
        b: np.ndarray,
        members: tuple[int, ...],
        found: tuple[LegCandidate, ...],
    ) -> None:
        if self.pairs:  # keep each leg's identity: a is the one nearer the previous a
            pa, pb = self.pairs[-1]
            crossed = np.hypot(*(a - pb)) + np.hypot(*(b - pa))
            if crossed < np.hypot(*(a - pa)) + np.hypot(*(b - pb)):
                a, b = b, a
        self.times.append(time_s)
        self.midpoints.append((a + b) / 2)
        self.pairs.append((a, b))
        self.found.append(found)
        self.members = members

    def trim(self, oldest_s: float, keep_from_s: float) -> None:
        """Judge from ``oldest_s`` on; keep what falls out of that back to ``keep_from_s``."""
        while len(self.times) > 1 and self.times[0] < oldest_s:
            time_s = self.times.popleft()
            self.midpoints.popleft()
            pair = self.pairs.popleft()
            found = self.found.popleft()
            if time_s >= keep_from_s:
                self.past.append((time_s, pair, found))
        while self.past and self.past[0][0] < keep_from_s:
            self.past.popleft()


class PersonInitiator:
    """Finds walking persons among the candidates no person took (module docstring).

    Args:
        parameters: Walking evidence.
    """

    def __init__(self, parameters: InitiationParameters | None = None) -> None:
        self.parameters = parameters if parameters is not None else InitiationParameters()
        self._hypotheses: list[_Hypothesis] = []
        self._scan_times: deque[float] = deque()
        self._first_s: float | None = None
        self._bins: tuple[int, list[float], list[int]] | None = None
        self._scans = 0  # scans fed, the key of the bins' cache

    @property
    def hypotheses(self) -> int:
        """Number of hypotheses followed."""
        return len(self._hypotheses)

    def reset(self) -> None:
        """Forget every hypothesis."""
        self._hypotheses = []

    def _pairs(
        self, candidates: list[LegCandidate]
    ) -> list[tuple[np.ndarray, np.ndarray, bool, tuple[int, ...]]]:
        low, high = self.parameters.pair_distance_m
        pairs: list[tuple[np.ndarray, np.ndarray, bool, tuple[int, ...]]] = []
        if candidates:
            positions = np.array([c.position for c in candidates])
            gaps = np.hypot(*(positions[:, None, :] - positions[None, :, :]).transpose(2, 0, 1))
            for i, j in zip(*np.nonzero(np.triu((gaps >= low) & (gaps <= high), 1)), strict=True):
                pairs.append((positions[i], positions[j], False, (int(i), int(j))))
            for i, position in enumerate(positions):
                pairs.append((position, position, True, (int(i),)))
        return pairs

    def update(
        self,
        time_s: float,
        candidates: list[LegCandidate],
        seen_free: Callable[..., np.ndarray] | None = None,
        hit_since: Callable[[np.ndarray], np.ndarray] | None = None,
        *,
        compiled: bool | None = None,
    ) -> list[Birth]:
        """Feed one scan's free foreground candidates; returns each person it confirms.

        Args:
            time_s: The scan's time [s].
            candidates: Its candidates no person took, off the background.
            seen_free: Whether empty space was seen at each of an (n, 2) array of points
                (:meth:`~estimation.background.StaticWorldModel.seen_free`); ``None``: the
                single-cluster free-space test is not asked.
            hit_since: Since when the beams have been hitting at each of an (n, 2) array of
                points (:meth:`~estimation.background.StaticWorldModel.hit_since`); ``None``:
                the single-cluster long-hit test is not asked.
            compiled: Match the hypotheses with :mod:`estimation.initiation_kernel`;
                ``False`` with the numpy form it is checked against; ``None``:
                :func:`common.kernels.use_compiled`.
        """
        p = self.parameters
        if self._first_s is None:
            self._first_s = time_s
        self._scan_times.append(time_s)
        self._scans += 1
        while self._scan_times and self._scan_times[0] < time_s - p.window_s - 1e-9:
            self._scan_times.popleft()
        pairs = self._pairs(candidates)
        mids = np.array([(a + b) / 2 for a, b, _, _ in pairs]).reshape(-1, 2)
        first = np.array([a for a, _, _, _ in pairs]).reshape(-1, 2)
        second = np.array([b for _, b, _, _ in pairs]).reshape(-1, 2)
        singles = np.array([single for _, _, single, _ in pairs], dtype=bool)
        used = np.zeros(len(pairs), dtype=bool)
        kept: list[_Hypothesis] = []
        longest_miss = max((1.0 - p.min_hit_fraction) * p.window_s, 1e-9)
        # The oldest hypotheses choose first.
        order = sorted(self._hypotheses, key=lambda h: h.times[0])
        match = self._match if resolve_compiled(compiled) else self._match_numpy
        choices = match(time_s, order, mids, first, second, singles)
        for hypothesis, k in zip(order, choices, strict=True):
            if k >= 0:
                used[k] = True
                a, b, _, members = pairs[k]
                hypothesis.add(time_s, a, b, members, tuple(candidates[i] for i in members))
                hypothesis.trim(time_s - p.window_s, time_s - p.replay_s)
                kept.append(hypothesis)
            elif time_s - hypothesis.times[-1] <= longest_miss:
                kept.append(hypothesis)
        for k in np.nonzero(~used)[0]:
            a, b, single, members = pairs[k]
            hypothesis = _Hypothesis(single)
            hypothesis.add(time_s, a, b, members, tuple(candidates[i] for i in members))
            kept.append(hypothesis)
        self._hypotheses = kept
        births: list[Birth] = []
        if time_s - self._first_s < p.warmup_s:
            return births
        taken: set[int] = set()
        born_legs: list[np.ndarray] = []
        # Two clusters walking together start a person before one cluster does; a person born
        # in this scan excludes the hypotheses at its legs (a leg split into two clusters).
        for hypothesis in sorted(kept, key=lambda h: (h.single, h.times[0])):
            if hypothesis.times[-1] != time_s or taken & set(hypothesis.members):
                continue
            if born_legs and any(
                float(np.hypot(*(point - leg))) < p.exclusion_m
                for point in hypothesis.pairs[-1]
                for leg in born_legs
            ):
                continue
            if self._walking(hypothesis, seen_free, hit_since):
                taken |= set(hypothesis.members)
                births.append(self._named_legs(hypothesis))
                born_legs += list(hypothesis.pairs[-1])
        if births:
            self._hypotheses = [h for h in self._hypotheses if not (set(h.members) & taken)]
        return births

    def _match(
        self,
        time_s: float,
        order: list[_Hypothesis],
        mids: np.ndarray,
        first: np.ndarray,
        second: np.ndarray,
        singles: np.ndarray,
    ) -> np.ndarray:
        """The pair each hypothesis takes (-1: none), greedily, oldest first, compiled.

        :mod:`estimation.initiation_kernel`; :meth:`_match_numpy` is its reference.
        """
        from estimation.initiation_kernel import match

        p = self.parameters
        columns = (
            [h.midpoints[-1] for h in order],
            [h.midpoints[0] for h in order],
            [h.pairs[-1][0] for h in order],
            [h.pairs[-1][1] for h in order],
        )
        tracks = np.hstack([np.array(c, dtype=float).reshape(-1, 2) for c in columns])
        return match(
            mids,
            first,
            second,
            singles,
            tracks,
            np.array([h.single for h in order], dtype=bool),
            np.array([time_s - h.times[-1] for h in order], dtype=float),
            p.max_speed_mps,
            p.jump_slack_m,
            p.max_leg_speed_mps,
            p.min_travel_m,
            p.max_lateral_jump_m,
        )

    def _match_numpy(
        self,
        time_s: float,
        order: list[_Hypothesis],
        mids: np.ndarray,
        first: np.ndarray,
        second: np.ndarray,
        singles: np.ndarray,
    ) -> np.ndarray:
        """The pair each hypothesis takes (-1: none), in numpy: the kernel's reference."""
        p = self.parameters
        chosen = np.full(len(order), -1, dtype=np.int64)
        used = np.zeros(len(mids), dtype=bool)
        for h, hypothesis in enumerate(order):
            if not len(mids):
                break
            elapsed = time_s - hypothesis.times[-1]
            gate = p.max_speed_mps * elapsed + p.jump_slack_m
            distance = np.hypot(*(mids - hypothesis.midpoints[-1]).T)
            distance[used | (singles != hypothesis.single)] = np.inf
            if not hypothesis.single:
                reach = p.max_leg_speed_mps * elapsed + p.jump_slack_m
                distance[_leg_jump(first, second, hypothesis.pairs[-1]) > reach] = np.inf
            travel = hypothesis.midpoints[-1] - hypothesis.midpoints[0]
            length = float(np.hypot(*travel))
            if length >= p.min_travel_m / 2:
                jump = mids - hypothesis.midpoints[-1]
                lateral = np.abs(travel[0] * jump[:, 1] - travel[1] * jump[:, 0]) / length
                distance[lateral > p.max_lateral_jump_m] = np.inf
            k = int(np.argmin(distance))
            if distance[k] <= gate:
                used[k] = True
                chosen[h] = k
        return chosen

    def _scan_bins_from(self, start_s: float) -> int:
        """How many 0.1 s bins the window's scans from ``start_s`` on fall in.

        The scans' bins, in time order, are counted once per scan for every hypothesis that
        asks (a furnished room's tens of hypotheses ask at every scan).
        """
        if self._bins is None or self._bins[0] != self._scans:
            times = list(self._scan_times)
            bins = [int(t // _PATH_STEP_S) for t in times]
            distinct_after = [0] * (len(bins) + 1)  # distinct bins among scans k.. (sorted)
            for k in range(len(bins) - 1, -1, -1):
                new = k == len(bins) - 1 or bins[k] != bins[k + 1]
                distinct_after[k] = distinct_after[k + 1] + new
            self._bins = (self._scans, times, distinct_after)
        _, times, distinct_after = self._bins
        first = bisect.bisect_left(times, start_s - 1e-9)
        return distinct_after[first]

    def _walking(
        self,
        hypothesis: _Hypothesis,
        seen_free: Callable[..., np.ndarray] | None = None,
        hit_since: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> bool:
        """Whether a hypothesis shows walking over the window (module docstring)."""
        p = self.parameters
        span = hypothesis.times[-1] - hypothesis.times[0]
        if span < 0.8 * p.window_s:
            return False
        times = np.array(hypothesis.times)
        # The travel first (the resampled path keeps its ends): most hypotheses in a furnished
        # room stand still, and this is the cheap test that ends them.
        travel = float(np.hypot(*(hypothesis.midpoints[-1] - hypothesis.midpoints[0])))
        needed = p.min_travel_m * (p.single_travel_factor if hypothesis.single else 1.0)
        if travel < needed or travel / span > p.max_speed_mps:
            return False
        # M of N over 0.1 s bins (a bin of scans is matched when one of them is), so that one
        # threshold means the same at 7.5 Hz and at 75 Hz.
        scan_bins = self._scan_bins_from(float(times[0]))
        matched_bins = {int(t // _PATH_STEP_S) for t in times}
        if len(matched_bins) < max(2, p.min_hit_fraction * scan_bins):
            return False
        mids = _resampled(times, np.array(hypothesis.midpoints), _PATH_STEP_S)
        steps = np.hypot(*np.diff(mids, axis=0).T)
        if travel < p.min_straightness * float(steps.sum()):
            return False
        direction = (mids[-1] - mids[0]) / travel
        progress = np.diff(mids, axis=0) @ direction
        if float(np.mean(progress > 0.0)) < p.min_progress_fraction:
            return False
        if hypothesis.single:
            if float(progress.max()) > p.max_single_hop_fraction * travel:
                return False
            returns = _returns(hypothesis)
            if hit_since is not None and p.max_long_hit_fraction < 1.0:
                found = zip(times, hypothesis.found, strict=True)
                when = np.array([t for t, clusters in found for _ in clusters])
                long_hit = when - hit_since(returns) >= p.long_hit_s
                if float(np.mean(long_hit)) > p.max_long_hit_fraction:
                    return False
            if seen_free is None or p.min_free_fraction == 0.0:
                return True
            return float(np.mean(seen_free(returns))) >= p.min_free_fraction
        apart = np.array([a - b for a, b in hypothesis.pairs])
        along = apart @ direction
        if float(along.max() - along.min()) < p.min_leg_swing_m:
            return False
        across = np.abs(direction[0] * apart[:, 1] - direction[1] * apart[:, 0])
        if float(np.median(across)) > p.max_pair_lateral_m:
            return False
        if seen_free is None or p.min_pair_free_fraction == 0.0:
            return True
        settled = self._first_s is not None and times[0] - self._first_s >= p.pair_free_after_s
        if settled:
            return float(np.mean(seen_free(_returns(hypothesis)))) >= p.min_pair_free_fraction
        # Before the map has watched long enough, one place the walker left is evidence.
        return bool(seen_free(_returns(hypothesis), at_least_s=_COLD_FREE_S).any())

    def _named_legs(self, hypothesis: _Hypothesis) -> Birth:
        mids = np.array(hypothesis.midpoints)
        travel = mids[-1] - mids[0]
        direction = travel / max(float(np.hypot(*travel)), 1e-12)
        span = hypothesis.times[-1] - hypothesis.times[0]
        speed = float(np.hypot(*travel)) / span if span > 0.0 else 0.0
        history = tuple(zip(hypothesis.times, hypothesis.found, strict=True))
        earlier = tuple((t, found) for t, _, found in hypothesis.past)
        if hypothesis.single:  # one cluster, which may hop from leg to leg: legs side by side
            a = hypothesis.pairs[-1][0]
            across = _SINGLE_HALF_GAP_M * np.array([-direction[1], direction[0]])  # to the left
            first = hypothesis.pairs[0][0]
            legs_now = (a + across, a - across)
            oldest = hypothesis.past[0][1][0] if earlier else None
            return Birth(
                first + across, first - across, direction, False, history, legs_now, speed,
                earlier,
                None if oldest is None else (oldest + across, oldest - across),
            )  # fmt: skip
        first_a, first_b = hypothesis.pairs[0]
        a, b = hypothesis.pairs[-1]
        middle = (a + b) / 2
        a_is_left = direction[0] * (a - middle)[1] - direction[1] * (a - middle)[0] > 0
        left, right = (first_a, first_b) if a_is_left else (first_b, first_a)
        earlier_legs = None
        if earlier:
            old_a, old_b = hypothesis.past[0][1]
            earlier_legs = (
                (old_a.copy(), old_b.copy()) if a_is_left else (old_b.copy(), old_a.copy())
            )
        return Birth(
            left.copy(), right.copy(), direction, True, history, speed_mps=speed,
            earlier=earlier, earlier_legs=earlier_legs,
        )  # fmt: skip


def _leg_jump(
    first: np.ndarray, second: np.ndarray, legs: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """Per pair (``first[k]``, ``second[k]``), how far one of ``legs`` must move to reach it.

    The larger of the two legs' moves, under the pairing of the legs that makes it least [m].
    """
    a, b = legs
    straight = np.maximum(np.hypot(*(first - a).T), np.hypot(*(second - b).T))
    crossed = np.maximum(np.hypot(*(first - b).T), np.hypot(*(second - a).T))
    return np.minimum(straight, crossed)


def _returns(hypothesis: _Hypothesis) -> np.ndarray:
    """The middle return of each of a hypothesis' clusters, shape (n, 2) [m].

    The free-space test asks about the returns, which lie on the surface the beams hit, not
    about the leg centres moved back behind them: behind a 3 cm chair leg the centre of a
    5 cm leg is empty floor.
    """
    return np.array(
        [c.points[len(c.points) // 2] for found in hypothesis.found for c in found]
    ).reshape(-1, 2)
