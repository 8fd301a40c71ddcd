"""What a walker perceives of the robot, and how late: the cues, after a perceptual latency.

A person acts on what it saw a moment ago. The fastest foot corrections measured in people come
~155 ms after the cue (Zhang et al. 2020, J Physiol: mid-swing corrections of foot placement,
latency ~155 ms, gain ~0.8); so a decision model reads the robot as it was ``latency_s`` ago
(:class:`Perception`), and the cues it can react to are those of that instant
(:class:`Percept`): where the robot is and how it moves, its heading and turning, its speed
and slowing.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np

from common.checks import check_in_range

__all__ = ["MAX_LATENCY_S", "Percept", "Perception", "RobotSighting"]

MAX_LATENCY_S = 1.0
"""The largest perceptual latency accepted [s] (reaction times to a visual cue are 0.15-0.5 s)."""

SLOWING_WINDOW_S = 0.3
"""The robot's slowing is its speed change over this long, as seen [s]."""


@dataclass(frozen=True)
class RobotSighting:
    """The robot as the pedestrian sees it at one instant (true pose, no sensor).

    Attributes:
        time_s: When [s].
        xy: Turning centre in the world [m].
        velocity: Velocity in the world [m/s].
        turn_rate_radps: How fast it turns, anticlockwise [rad/s].
        person: What is seen is another walker, not the robot (people keep to the
            conventions they share with one another: :class:`~biped.pedestrian.MpdModel`).
    """

    time_s: float
    xy: np.ndarray
    velocity: np.ndarray
    turn_rate_radps: float = 0.0
    person: bool = False


@dataclass(frozen=True)
class Percept:
    """The robot as the walker perceives it: as it was ``latency_s`` before ``time_s``.

    Attributes:
        time_s: When the walker acts on it [s].
        seen: The sighting it acts on (from ``time_s - latency_s`` or before).
        slowing_mps2: How fast the robot's speed fell over :data:`SLOWING_WINDOW_S` before
            the sighting [m/s²] (negative: it sped up).
    """

    time_s: float
    seen: RobotSighting
    slowing_mps2: float = 0.0

    @property
    def xy(self) -> np.ndarray:
        """The robot's position as seen [m]."""
        return self.seen.xy

    @property
    def velocity(self) -> np.ndarray:
        """Its velocity as seen [m/s]."""
        return self.seen.velocity

    @property
    def speed_mps(self) -> float:
        """Its speed as seen [m/s]."""
        return float(np.hypot(*self.seen.velocity))

    @property
    def heading_rad(self) -> float:
        """Its direction of motion as seen [rad] (NaN when it stands)."""
        if self.speed_mps < 1e-6:
            return math.nan
        return float(math.atan2(self.seen.velocity[1], self.seen.velocity[0]))

    @property
    def turn_rate_radps(self) -> float:
        """How fast it turns as seen, anticlockwise [rad/s]."""
        return self.seen.turn_rate_radps

    @property
    def age_s(self) -> float:
        """How old the sighting is when acted on [s]."""
        return self.time_s - self.seen.time_s


class Perception:
    """The robot's sightings, read back ``latency_s`` late.

    Args:
        latency_s: The perceptual latency [s], in [0, :data:`MAX_LATENCY_S`]; 0 reads the
            latest sighting (the seed's reading: the robot's true state, at once).
    """

    def __init__(self, latency_s: float = 0.0) -> None:
        check_in_range("latency_s", latency_s, 0.0, MAX_LATENCY_S, "s")
        self.latency_s = float(latency_s)
        self._seen: collections.deque[RobotSighting] = collections.deque()

    def see(self, sighting: RobotSighting) -> None:
        """Add a sighting (in time order); the ones no longer needed are dropped.

        Raises:
            ValueError: If it is older than the last one.
        """
        if self._seen and sighting.time_s < self._seen[-1].time_s:
            raise ValueError(
                f"sightings must come in time order: {sighting.time_s} s after "
                f"{self._seen[-1].time_s} s"
            )
        self._seen.append(sighting)
        # Keep what a later read may still need: the window before the oldest readable one.
        keep_from = sighting.time_s - self.latency_s - SLOWING_WINDOW_S - 1e-9
        while len(self._seen) > 2 and self._seen[1].time_s <= keep_from:
            self._seen.popleft()

    def at(self, time_s: float) -> Percept | None:
        """The robot as perceived at ``time_s``; ``None`` if nothing was seen by then."""
        cutoff = time_s - self.latency_s + 1e-9
        seen = [s for s in self._seen if s.time_s <= cutoff]
        if not seen:
            return None
        last = seen[-1]
        earlier = [s for s in seen if s.time_s <= last.time_s - SLOWING_WINDOW_S + 1e-9]
        slowing = 0.0
        if earlier:
            before = earlier[-1]
            elapsed = last.time_s - before.time_s
            slowing = (float(np.hypot(*before.velocity)) - float(np.hypot(*last.velocity))) / (
                elapsed
            )
        return Percept(float(time_s), last, slowing)
