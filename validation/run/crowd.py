"""Several walkers in a scene: their routes, their walks, their scans.

Each preset scene has a list of routes (:data:`ROUTES`); ``walkers = N`` takes the first N.
Together they cross the robot's view, overtake one another and walk side by side, some within
0.5 m of furniture, and none within 0.6 m of another (their centres) or of the robot's
footprint. Every walker is its own subject (height and mass from the ``report`` population,
:mod:`biped.population`) walking its route at its own speed with the normative stride.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.population import Population
from biped.swing import SwingCache
from biped.trajectory import PlacedWalk
from biped.walk import Walker
from common.checks import check_in_range, check_integer
from robot.base import BaseState
from robot.laser import LaserSpec
from robot.survey import CrowdScan, OdometryNoise, scan_crowd
from world.scene import Scene

__all__ = ["LEAD_IN_S", "ROUTES", "Route", "check_crowd", "crowd_walks", "scan_crowd_in"]

LEAD_IN_S = 2.0
"""The scans start this long before the first walker steps in [s]: a robot's map has been
running when people come, and 2 s is more than the background needs to learn the furniture."""


@dataclass(frozen=True)
class Route:
    """Where one walker of a crowd goes.

    Attributes:
        name: What it does (``"crossing"``, ``"overtaking"``, …).
        start: Where it starts standing [m].
        heading_rad: Which way it walks [rad].
        speed_mps: How fast [m/s].
        steps: How many steps.
        delay_s: When it steps in after the first walker [s] (who steps in after
            :data:`LEAD_IN_S`).
    """

    name: str
    start: tuple[float, float]
    heading_rad: float
    speed_mps: float
    steps: int
    delay_s: float = 0.0

    def __post_init__(self) -> None:
        check_in_range("route speed_mps", self.speed_mps, 0.5, 2.0, "m/s")
        check_integer("route steps", self.steps, 2, 40)
        check_in_range("route delay_s", self.delay_s, 0.0, 60.0, "s")


_EAST, _WEST, _NORTH, _SOUTH = 0.0, math.pi, math.pi / 2, -math.pi / 2

ROUTES: dict[str, tuple[Route, ...]] = {
    "office": (
        # Across the view through the gap between the desks, past a bin within 0.5 m.
        Route("crossing", (2.0, -2.6), _NORTH, 1.3, 8),
        # Along the room, one overtaking the other, past a chair left out within 0.5 m.
        Route("overtaken", (1.5, 1.1), _EAST, 0.9, 8),
        Route("overtaking", (0.9, 0.45), _EAST, 1.45, 8, delay_s=0.3),
        # Towards the robot side by side, from beside the meeting table.
        Route("side by side, left", (6.6, -0.45), _WEST, 1.1, 6, delay_s=1.0),
        Route("side by side, right", (6.6, -1.1), _WEST, 1.1, 6, delay_s=1.0),
    ),
    "corridor": (
        Route("towards", (8.0, 0.6), _WEST, 1.3, 9),
        Route("overtaken", (1.5, -0.75), _EAST, 0.9, 8),
        Route("overtaking", (0.9, -0.1), _EAST, 1.45, 9, delay_s=0.5),
        # Towards the robot side by side, once the overtaking walker is gone.
        Route("side by side, left", (12.5, 0.6), _WEST, 1.1, 8, delay_s=4.0),
        Route("side by side, right", (12.5, -0.05), _WEST, 1.1, 8, delay_s=4.0),
    ),
}
ROUTES["empty"] = ROUTES["office"]


def check_crowd(scene: str, walkers: int) -> None:
    """Refuse a scene without routes, or more walkers than it has routes.

    Raises:
        ValueError: Naming the value and the valid ones.
    """
    if scene not in ROUTES:
        raise ValueError(f"scene must be one of {', '.join(sorted(ROUTES))}, got {scene!r}")
    check_integer("walkers", walkers, 1, len(ROUTES[scene]))


def crowd_walks(
    scene: str, walkers: int, rng: np.random.Generator, *, cache: SwingCache | None = None
) -> list[PlacedWalk]:
    """The first ``walkers`` routes of a scene, each walked by a subject drawn from ``rng``.

    Raises:
        ValueError: If there are not that many routes for the scene.
    """
    check_crowd(scene, walkers)
    population = Population.preset("report")
    placed = []
    for route in ROUTES[scene][:walkers]:
        height = population.height(rng)
        mass = population.mass(rng, height)
        human = HumanModel.for_subject(height, mass)
        gait = GaitParameters.normal(height_m=height, speed_mps=route.speed_mps)
        walk = Walker(human, gait, cache=cache).walk(route.steps)
        pose = (route.start[0], route.start[1], route.heading_rad)
        placed.append(PlacedWalk(walk, pose, LEAD_IN_S + route.delay_s))
    return placed


def scan_crowd_in(
    scene: Scene,
    walks: list[PlacedWalk],
    spec: LaserSpec,
    rng: np.random.Generator,
    *,
    robot_speed_mps: float = 0.0,
    odometry: OdometryNoise | None = None,
) -> list[CrowdScan]:
    """Scan a crowd from a robot at the origin facing +x, standing or driving straight.

    A driving robot stands for the lead-in (:data:`LEAD_IN_S`) and then sets off.
    """
    return scan_crowd(
        walks,
        spec,
        BaseState(v_mps=robot_speed_mps),
        rng,
        scene=scene,
        odometry=odometry,
        depart_s=LEAD_IN_S,
    )
