"""Encounter scenarios: the seed's experiment and its variations.

The default, :func:`scenario` ``("head-on")``, is the seed's §4: the robot at the world origin
facing +x with its goal 5 m ahead; the pedestrian starting at the goal, face to face, walking
towards the robot. Variations move the pedestrian sideways, cross the paths at an angle, and
change the walker (height, speed, stride), the sensor (preset, noise) and the pedestrian's
reaction (:class:`~biped.pedestrian.PedestrianParameters`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from biped import GaitParameters
from biped.pedestrian import PedestrianParameters
from biped.population import Population
from common.checks import check_in_range
from robot import PRESETS, LaserSpec
from validation.errors import UnknownScenario
from world.presets import SCENES
from world.scene import Scene

__all__ = ["SCENARIOS", "Scenario", "UnknownScenario", "sample_scenario", "scenario"]


@dataclass(frozen=True)
class Scenario:
    """One encounter's set-up.

    Attributes:
        name: Label.
        goal_distance_m: The robot's goal, straight ahead of its start [m], in [1, 30].
        pedestrian_distance_m: The pedestrian's start, ahead of the robot [m], in [1, 30].
        lateral_offset_m: The pedestrian's start to the robot's left of its path [m], in
            [-8, 8].
        crossing_angle_rad: The pedestrian's walking direction turned anticlockwise from
            the robot's reverse heading (0: head-on, walking towards -x) [rad], in
            [-π/2, π/2]; a start to the left (+y) crosses the path with a positive angle.
        height_m: The pedestrian's height [m], in [1.2, 2.2].
        mass_kg: Its mass [kg], in [30, 150].
        speed_mps: Its walking speed [m/s], in [0.5, 2.0] (normative gait for the height).
        stride_m: Instead of the speed: the stride (the seed's d, the swing foot's travel,
            two step lengths) [m]; 0 uses the speed.
        laser: The scanner preset (:data:`robot.PRESETS`).
        noise_sigma_m: The range noise; negative keeps the preset's [m].
        dropout_probability: Chance a beam returns nothing, in [0, 0.9].
        timeout_s: The run ends unfinished after this long [s], in [2, 120].
        pedestrian: The pedestrian's reaction.
        scene: Walls and furniture: a preset (``empty``, ``corridor``, ``office``) or a scene
            file (TOML, :class:`world.Scene`).
        walkers: People in the scene, the head-on pedestrian among them; the others walk the
            scene's encounter routes (:data:`validation.run.crowd.ENCOUNTER_ROUTES`), in
            [1, 1 + routes].
    """

    name: str = "head-on"
    goal_distance_m: float = 5.0
    pedestrian_distance_m: float = 5.0
    lateral_offset_m: float = 0.0
    crossing_angle_rad: float = 0.0
    height_m: float = 1.75
    mass_kg: float = 70.0
    speed_mps: float = 1.3
    stride_m: float = 0.0
    laser: str = "sick-lms200-1deg"
    noise_sigma_m: float = -1.0
    dropout_probability: float = 0.0
    timeout_s: float = 15.0
    pedestrian: PedestrianParameters = field(default_factory=PedestrianParameters)
    scene: str = "empty"
    walkers: int = 1

    def __post_init__(self) -> None:
        check_in_range("goal_distance_m", self.goal_distance_m, 1.0, 30.0, "m")
        check_in_range("pedestrian_distance_m", self.pedestrian_distance_m, 1.0, 30.0, "m")
        check_in_range("lateral_offset_m", self.lateral_offset_m, -8.0, 8.0, "m")
        check_in_range("crossing_angle_rad", self.crossing_angle_rad, -math.pi / 2, math.pi / 2)
        check_in_range("height_m", self.height_m, 1.2, 2.2, "m")
        check_in_range("mass_kg", self.mass_kg, 30.0, 150.0, "kg")
        check_in_range("speed_mps", self.speed_mps, 0.5, 2.0, "m/s")
        if self.stride_m:
            check_in_range("stride_m", self.stride_m, 0.3, 2.0, "m")
        if self.laser not in PRESETS:
            raise ValueError(f"laser must be one of {sorted(PRESETS)}, got {self.laser!r}")
        if self.noise_sigma_m >= 0.0 or not self.noise_sigma_m < 0.0:  # NaN is refused too
            check_in_range("noise_sigma_m", self.noise_sigma_m, 0.0, 0.2, "m")
        check_in_range("dropout_probability", self.dropout_probability, 0.0, 0.9)
        check_in_range("timeout_s", self.timeout_s, 2.0, 120.0, "s")
        from validation.run.crowd import check_encounter_crowd

        check_encounter_crowd(self.scene, self.walkers)

    def scene_model(self) -> Scene:
        """The scene: the preset, or the file read."""
        if self.scene in SCENES:
            return Scene.preset(self.scene)
        return Scene.from_toml(self.scene)

    def gait(self) -> GaitParameters:
        """The pedestrian's gait: normative for its height, at its speed or stride."""
        normal = GaitParameters.normal(self.height_m, self.speed_mps)
        if not self.stride_m:
            return normal
        return GaitParameters.from_step(self.stride_m / 2, normal.period_s)

    def laser_spec(self) -> LaserSpec:
        """The scanner with this scenario's noise and dropout."""
        changes: dict[str, float] = {"dropout_probability": self.dropout_probability}
        if self.noise_sigma_m >= 0.0:
            changes["noise_sigma_m"] = self.noise_sigma_m
        return LaserSpec.preset(self.laser, **changes)

    @property
    def goal_xy(self) -> np.ndarray:
        """The robot's goal in the world [m]."""
        return np.array([self.goal_distance_m, 0.0])

    @property
    def pedestrian_start(self) -> tuple[np.ndarray, float]:
        """The pedestrian's start (between its feet) [m] and walking direction [rad]."""
        return (
            np.array([self.pedestrian_distance_m, self.lateral_offset_m]),
            math.pi + self.crossing_angle_rad,
        )

    def to_dict(self) -> dict[str, object]:
        """Plain values (for JSON)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, object]) -> Scenario:
        """The inverse of :meth:`to_dict`."""
        values = dict(values)
        pedestrian = values.pop("pedestrian", {})
        if not isinstance(pedestrian, dict):
            raise ValueError(f"pedestrian must be a mapping, got {pedestrian!r}")
        return cls(**values, pedestrian=PedestrianParameters(**pedestrian))  # type: ignore[arg-type]


SCENARIOS: dict[str, Scenario] = {
    "head-on": Scenario(),
    "offset": Scenario(name="offset", lateral_offset_m=0.3),
    "crossing": Scenario(
        name="crossing",
        pedestrian_distance_m=4.0,
        lateral_offset_m=1.5,
        crossing_angle_rad=math.radians(40.0),
    ),
    "slow": Scenario(name="slow", speed_mps=0.8, stride_m=0.4),
    "fast": Scenario(name="fast", speed_mps=1.6),
    "noisy": Scenario(name="noisy", noise_sigma_m=0.03, dropout_probability=0.1),
}
"""Named scenarios: the seed's experiment ("head-on") first."""


def scenario(name: str = "head-on", **changes: object) -> Scenario:
    """A named scenario, with fields changed by keyword.

    Raises:
        UnknownScenario: If there is no such name (the message lists them).
    """
    if name not in SCENARIOS:
        raise UnknownScenario(name, SCENARIOS)
    return dataclasses.replace(SCENARIOS[name], **changes)  # type: ignore[arg-type]


def sample_scenario(
    rng: np.random.Generator,
    *,
    base: Scenario | None = None,
    p_comply: float | None = None,
    noise_sigma_m: float | None = None,
) -> Scenario:
    """A random encounter around ``base`` (the head-on experiment by default).

    The geometry is varied around the base's; a base with a stride keeps it.

    Sampled: the pedestrian from the ``encounter`` population (:data:`biped.population.
    POPULATIONS`: height 1.55-1.90 m, speed 1.0-1.5 m/s, BMI 22 × (0.85-1.2)) with a one in
    five chance of the seed's short 0.4 m stride instead of the normative one, lateral offset
    (±0.3 m), crossing angle (±10°), start distance (±0.5 m), preferred side (p_right
    0.3-0.7), p_comply (0.5-1), the range noise (0-2 cm), and the rest of the pedestrian's
    reaction: reaction distance (3.5-6 m), clearance (0.8-1 m), shift per step (0.2-0.3 m),
    cue threshold (0.05-0.12 m/s), anticipation (0.5-1.5 s), ambiguity (0.1-0.3 m),
    re-deciding (four in five).

    Every value is drawn, in the same order, whatever is given, so that fixing ``p_comply``
    or the noise leaves the rest of the trial as it was (common random numbers); a base with
    its own noise (``noisy``) keeps it unless ``noise_sigma_m`` is given.
    """
    base = base if base is not None else SCENARIOS["head-on"]
    walkers = Population.preset("encounter")
    height = walkers.height(rng)
    speed = walkers.speed(rng)
    stride = 0.4 if rng.random() < 0.2 else 0.0
    comply = float(rng.uniform(0.5, 1.0))
    noise = float(rng.uniform(0.0, 0.02))
    p_right = float(rng.uniform(0.3, 0.7))
    mass = walkers.mass(rng, height)
    offset = float(rng.uniform(-0.3, 0.3))
    angle = float(np.radians(rng.uniform(-10.0, 10.0)))
    distance = float(rng.uniform(4.5, 5.5))
    reaction: dict[str, Any] = dict(
        reaction_distance_m=float(rng.uniform(3.5, 6.0)),
        clearance_m=float(rng.uniform(0.8, 1.0)),
        max_shift_per_step_m=float(rng.uniform(0.2, 0.3)),
        lateral_cue_mps=float(rng.uniform(0.05, 0.12)),
        anticipation_s=float(rng.uniform(0.5, 1.5)),
        ambiguity_m=float(rng.uniform(0.1, 0.3)),
        redecide=bool(rng.random() < 0.8),
    )
    if p_comply is not None:
        comply = p_comply
    if noise_sigma_m is not None:
        noise = noise_sigma_m
    elif base.noise_sigma_m >= 0.0:
        noise = base.noise_sigma_m
    pedestrian = dataclasses.replace(base.pedestrian, p_comply=comply, p_right=p_right, **reaction)
    return dataclasses.replace(
        base,
        name=f"{base.name}-sampled",
        height_m=height,
        mass_kg=mass,
        speed_mps=speed,
        stride_m=base.stride_m or stride,
        # The geometry varies around the base's (head-on: offset 0, angle 0, 5 m).
        lateral_offset_m=float(np.clip(base.lateral_offset_m + offset, -8.0, 8.0)),
        crossing_angle_rad=float(
            np.clip(base.crossing_angle_rad + angle, -math.pi / 2, math.pi / 2)
        ),
        pedestrian_distance_m=float(
            np.clip(base.pedestrian_distance_m - 5.0 + distance, 1.0, 30.0)
        ),
        noise_sigma_m=noise,
        pedestrian=pedestrian,
    )
