"""What a dataset sample is and how one is drawn.

A sample is a walker, its walk, a robot and its laser; or several walkers in a scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from biped.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG
from common.checks import check_in_range, check_integer
from validation.checks import check_laser, check_walker_and_laser

__all__ = [
    "CROWD_ROBOT_MOTIONS",
    "ROBOT_MOTIONS",
    "CrowdSampleParameters",
    "SampleParameters",
    "sample_crowd_parameters",
    "sample_parameters",
]


ROBOT_MOTIONS = ("static", "approaching", "crossing")
"""How a sample's robot moves."""


@dataclass(frozen=True)
class SampleParameters:
    """What one sample is.

    Attributes:
        index: Sample number.
        height_m: Subject's height [m].
        mass_kg: Subject's mass [kg].
        speed_mps: Walking speed [m/s].
        stride_m: Stride [m].
        period_s: Gait cycle [s].
        step_width_m: Step width [m].
        steps: Steps walked.
        lateral_shift_m: Sideways shift of the walking line over the walk [m] (a dodge).
        heading_change_rad: Total turn of the walk [rad] (a curved path).
        robot: ``"static"``, ``"approaching"`` or ``"crossing"``.
        robot_x_m, robot_y_m, robot_yaw_rad: The robot's start pose in the world.
        robot_speed_mps: Its constant speed [m/s].
        noise_sigma_m: Laser range noise σ [m].
        dropout_probability: Laser dropout [-].
        poles: Clutter poles: (x, y, r) each [m].
        spec: Laser preset.
        seed: The sample's noise seed (from the dataset's seed sequence).
    """

    index: int
    height_m: float
    mass_kg: float
    speed_mps: float
    stride_m: float
    period_s: float
    step_width_m: float
    steps: int
    lateral_shift_m: float
    heading_change_rad: float
    robot: str
    robot_x_m: float
    robot_y_m: float
    robot_yaw_rad: float
    robot_speed_mps: float
    noise_sigma_m: float
    dropout_probability: float
    poles: tuple[tuple[float, float, float], ...]
    spec: str
    seed: int

    def __post_init__(self) -> None:
        check_integer("index", self.index, 0, 10**9)
        check_walker_and_laser(
            height_m=self.height_m, mass_kg=self.mass_kg, stride_m=self.stride_m,
            period_s=self.period_s, steps=self.steps, noise_sigma_m=self.noise_sigma_m,
            spec=self.spec, seed=self.seed,
        )  # fmt: skip
        check_in_range("speed_mps", self.speed_mps, 0.0, 5.0, "m/s", open_low=True)
        check_in_range("step_width_m", self.step_width_m, 0.0, 0.4, "m")
        check_in_range("lateral_shift_m", self.lateral_shift_m, -1.0, 1.0, "m")
        check_in_range("heading_change_rad", self.heading_change_rad, -math.pi, math.pi, "rad")
        if self.robot not in ROBOT_MOTIONS:
            raise ValueError(f"robot must be one of {', '.join(ROBOT_MOTIONS)}, got {self.robot!r}")
        for name in ("robot_x_m", "robot_y_m"):
            check_in_range(name, getattr(self, name), -1e3, 1e3, "m")
        check_in_range("robot_yaw_rad", self.robot_yaw_rad, -2 * math.pi, 2 * math.pi, "rad")
        check_in_range("robot_speed_mps", self.robot_speed_mps, -2.0, 2.0, "m/s")
        check_in_range("dropout_probability", self.dropout_probability, 0.0, 0.999)
        for x, y, r in self.poles:
            check_in_range("pole x", x, -1e3, 1e3, "m")
            check_in_range("pole y", y, -1e3, 1e3, "m")
            check_in_range("pole radius", r, 0.0, 1.0, "m", open_low=True)


def _round(x: float, digits: int = 4) -> float:
    return float(round(float(x), digits))


def sample_parameters(index: int, rng: np.random.Generator, spec: str) -> SampleParameters:
    """Draw one sample's parameters.

    The ``dataset`` population (:data:`biped.population.POPULATIONS`: heights N(1.72, 0.09) m
    clipped to [1.5, 2.0], BMI uniform in [19, 28], speeds N(1.25, 0.15) m/s clipped to
    [0.8, 1.7]) with the normative stride and period (±5 % spread), step width
    0.055 H ± 20 %; straight, curved (up to ±0.3 rad) or dodging (lateral shift up to ±0.4 m)
    paths; the robot static ahead, approaching at up to 0.6 m/s, or crossing; noise σ 5-20 mm,
    dropout up to 5 %, up to 3 clutter poles. Values are rounded (to 0.1 mm, 0.1 ms, 1e-4) so
    that similar walkers share cached swing solutions.
    """
    from biped.gait import GaitParameters
    from biped.population import Population

    height, mass, speed = Population.preset("dataset").draw(rng)
    gait = GaitParameters.normal(height_m=height, speed_mps=speed)
    stride = gait.stride_m * float(rng.uniform(0.95, 1.05))
    period = gait.period_s * float(rng.uniform(0.95, 1.05))
    width = 0.055 * height * float(rng.uniform(0.8, 1.2))
    path = rng.choice(["straight", "curved", "dodge"])
    heading = float(rng.uniform(-0.3, 0.3)) if path == "curved" else 0.0
    shift = float(rng.uniform(-0.4, 0.4)) if path == "dodge" else 0.0
    steps = 8
    robot = str(rng.choice(list(ROBOT_MOTIONS)))
    if robot == "crossing":
        x, y, yaw, v = 2.5, -3.0, math.pi / 2, float(rng.uniform(0.3, 0.8))
    else:
        x, y, yaw = float(rng.uniform(5.0, 7.0)), float(rng.uniform(-0.5, 0.5)), math.pi
        v = float(rng.uniform(0.2, 0.6)) if robot == "approaching" else 0.0
    poles = tuple(
        (
            _round(rng.uniform(1.0, 5.0)),
            _round(rng.uniform(-2.0, 2.0)),
            _round(rng.uniform(0.02, 0.05)),
        )
        for _ in range(int(rng.integers(0, 4)))
    )
    return SampleParameters(
        index=index,
        height_m=_round(height),
        mass_kg=_round(mass, 2),
        speed_mps=_round(stride / period),
        stride_m=_round(stride),
        period_s=_round(period),
        step_width_m=_round(width),
        steps=steps,
        lateral_shift_m=_round(shift),
        heading_change_rad=_round(heading),
        robot=robot,
        robot_x_m=_round(x),
        robot_y_m=_round(y),
        robot_yaw_rad=_round(yaw, 6),
        robot_speed_mps=_round(v),
        noise_sigma_m=_round(rng.uniform(0.005, 0.02)),
        dropout_probability=_round(rng.uniform(0.0, 0.05)),
        poles=poles,
        spec=spec,
        seed=int(rng.integers(0, 2**31 - 1)),
    )


CROWD_ROBOT_MOTIONS = ("static", "driving")
"""How a crowd sample's robot moves: standing at the origin, or driving along +x after the
crowd's lead-in with noisy odometry as its tf."""


@dataclass(frozen=True)
class CrowdSampleParameters:
    """One sample of several walkers in a scene (``pedlab dataset --scene S --walkers N``).

    The walkers walk the scene's crowd routes (:data:`validation.run.crowd.ROUTES`, the first
    ``walkers``), each its own subject; the robot stands at the origin facing +x or drives
    along +x.

    Attributes:
        index: Sample number.
        scene: A preset's name or a scene file.
        subjects: Each walker's (height [m], mass [kg]).
        robot: One of :data:`CROWD_ROBOT_MOTIONS`.
        robot_speed_mps: Its speed once it sets off [m/s] (0 standing).
        noise_sigma_m: Laser range noise σ [m].
        dropout_probability: Laser dropout [-].
        spec: Laser preset.
        seed: The sample's noise seed.
    """

    index: int
    scene: str
    subjects: tuple[tuple[float, float], ...]
    robot: str
    robot_speed_mps: float
    noise_sigma_m: float
    dropout_probability: float
    spec: str
    seed: int

    def __post_init__(self) -> None:
        from validation.run.crowd import check_crowd_scene

        check_integer("index", self.index, 0, 10**9)
        check_crowd_scene(self.scene, len(self.subjects))
        for height, mass in self.subjects:
            check_in_range("height_m", height, *HEIGHT_RANGE_M, "m")
            check_in_range("mass_kg", mass, *MASS_RANGE_KG, "kg")
        check_laser(self.noise_sigma_m, self.spec, self.seed)
        if self.robot not in CROWD_ROBOT_MOTIONS:
            raise ValueError(
                f"robot must be one of {', '.join(CROWD_ROBOT_MOTIONS)}, got {self.robot!r}"
            )
        check_in_range("robot_speed_mps", self.robot_speed_mps, 0.0, 2.0, "m/s")
        check_in_range("dropout_probability", self.dropout_probability, 0.0, 0.999)


def sample_crowd_parameters(
    index: int, rng: np.random.Generator, spec: str, scene: str, walkers: int
) -> CrowdSampleParameters:
    """Draw one crowd sample.

    The walkers from the ``dataset`` population, the robot standing or driving at
    0.3-0.6 m/s (even odds), noise σ 5-20 mm, dropout up to 5 % (rounded as
    :func:`sample_parameters` rounds).
    """
    from biped.population import Population

    population = Population.preset("dataset")
    subjects = []
    for _ in range(walkers):
        height, mass, _ = population.draw(rng)
        subjects.append((_round(height), _round(mass, 2)))
    driving = bool(rng.random() < 0.5)
    speed = float(rng.uniform(0.3, 0.6))
    return CrowdSampleParameters(
        index=index,
        scene=scene,
        subjects=tuple(subjects),
        robot="driving" if driving else "static",
        robot_speed_mps=_round(speed) if driving else 0.0,
        noise_sigma_m=_round(rng.uniform(0.005, 0.02)),
        dropout_probability=_round(rng.uniform(0.0, 0.05)),
        spec=spec,
        seed=int(rng.integers(0, 2**31 - 1)),
    )
