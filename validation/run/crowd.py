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

__all__ = [
    "ENCOUNTER_ROUTES",
    "LEAD_IN_S",
    "ROUTES",
    "Route",
    "check_crowd",
    "check_crowd_scene",
    "check_encounter_crowd",
    "crowd_walks",
    "encounter_walks",
    "route_walks",
    "scan_crowd_in",
]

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

ENCOUNTER_ROUTES: dict[str, tuple[Route, ...]] = {
    # The robot drives from the origin to (5, 0) and the head-on walker comes from (5, 0); the
    # others keep out of the band |y| < 1.2 m where those two dodge, but to cross it.
    "office": (
        # Across the robot's path 3-4 m ahead once the head-on walker has passed, then past
        # the desk chair on the south side within 0.5 m.
        Route("crossing ahead", (5.5, 2.6), _SOUTH, 1.3, 7, delay_s=2.5),
        # The robot's way, beside it on its right, faster: it overtakes the robot, past the
        # pillar within 0.5 m.
        Route("overtaking the robot", (0.3, -1.5), _EAST, 0.9, 6, delay_s=0.5),
    ),
    "corridor": (
        # Ahead, walking away from the robot on its left.
        Route("walking away", (6.0, 0.7), _EAST, 1.2, 8),
        # Out of the door recess on the right beyond the goal, across to the far wall.
        Route("out of a door", (6.5, -1.35), _NORTH, 1.0, 3, delay_s=3.0),
    ),
}
"""The routes of the walkers beside an encounter's head-on pedestrian, by scene: ``walkers =
N`` takes the first N - 1. A scene file's walkers take the ``empty`` routes (the office's)."""
ENCOUNTER_ROUTES["empty"] = ENCOUNTER_ROUTES["office"]


def check_crowd(scene: str, walkers: int) -> None:
    """Refuse a scene without routes, or more walkers than it has routes.

    Raises:
        ValueError: Naming the value and the valid ones.
    """
    if scene not in ROUTES:
        raise ValueError(f"scene must be one of {', '.join(sorted(ROUTES))}, got {scene!r}")
    check_integer("walkers", walkers, 1, len(ROUTES[scene]))


def _check_scene(scene: str) -> None:
    from pathlib import Path

    from world.presets import SCENES

    if not isinstance(scene, str) or (scene not in SCENES and not Path(scene).is_file()):
        raise ValueError(
            f"scene must be one of {', '.join(sorted(SCENES))} or a scene file, got {scene!r}"
        )


def check_crowd_scene(scene: str, walkers: int) -> None:
    """Refuse a scene that is neither a preset nor a file, or too many walkers for its routes.

    A scene file walks the ``empty`` crowd routes.

    Raises:
        ValueError: Naming the value and the valid ones.
    """
    _check_scene(scene)
    check_integer("walkers", walkers, 1, len(ROUTES.get(scene, ROUTES["empty"])))


def check_encounter_crowd(scene: str, walkers: int) -> None:
    """Refuse a scene that is neither a preset nor a file, or too many walkers for its routes.

    Raises:
        ValueError: Naming the value and the valid ones.
    """
    _check_scene(scene)
    routes = ENCOUNTER_ROUTES.get(scene, ENCOUNTER_ROUTES["empty"])
    check_integer("walkers", walkers, 1, 1 + len(routes))


def encounter_walks(
    scene: str, walkers: int, rng: np.random.Generator, *, cache: SwingCache | None = None
) -> list[PlacedWalk]:
    """The walkers beside an encounter's head-on pedestrian (``walkers - 1`` of them).

    Each walks its route (:data:`ENCOUNTER_ROUTES`) from its delay after the encounter's start,
    standing at its start before and at its end after; each is one of five subjects of the
    ``report`` population, chosen by ``rng`` (:data:`_SUBJECTS`).

    Raises:
        ValueError: As :func:`check_encounter_crowd`.
    """
    check_encounter_crowd(scene, walkers)
    routes = ENCOUNTER_ROUTES.get(scene, ENCOUNTER_ROUTES["empty"])[: walkers - 1]
    placed = []
    for route in routes:
        height, mass = _SUBJECTS[int(rng.integers(len(_SUBJECTS)))]
        key = (route, height, mass)
        if key not in _WALKS:
            _WALKS[key] = _walk_route(route, height, mass, cache, lead_in_s=0.0)
        placed.append(_WALKS[key])
    return placed


def _subjects(count: int) -> tuple[tuple[float, float], ...]:
    rng = np.random.default_rng(20_261_216)
    population = Population.preset("report")
    subjects = []
    for _ in range(count):
        height = population.height(rng)
        subjects.append((height, population.mass(rng, height)))
    return tuple(subjects)


_SUBJECTS = _subjects(5)
"""The walkers beside an encounter's pedestrian are drawn from these five subjects (height [m],
mass [kg]; the ``report`` population, a fixed seed), so that an evaluation builds each of their
walks once per process (:data:`_WALKS`) while the head-on pedestrian is new at every trial."""

_WALKS: dict[tuple[Route, float, float], PlacedWalk] = {}


def crowd_walks(
    scene: str, walkers: int, rng: np.random.Generator, *, cache: SwingCache | None = None
) -> list[PlacedWalk]:
    """The first ``walkers`` routes of a scene, each walked by a subject drawn from ``rng``.

    Raises:
        ValueError: If there are not that many routes for the scene.
    """
    check_crowd(scene, walkers)
    return _walk_routes(ROUTES[scene][:walkers], rng, cache, lead_in_s=LEAD_IN_S)


def route_walks(
    scene: str, subjects: tuple[tuple[float, float], ...], *, cache: SwingCache | None = None
) -> list[PlacedWalk]:
    """The first ``len(subjects)`` routes of a scene, walked by these (height, mass) subjects.

    Each from :data:`LEAD_IN_S` plus its route's delay; a scene file walks the ``empty``
    routes.

    Raises:
        ValueError: If there are not that many routes.
    """
    check_crowd_scene(scene, len(subjects))
    routes = ROUTES.get(scene, ROUTES["empty"])
    return [
        _walk_route(route, height, mass, cache, lead_in_s=LEAD_IN_S)
        for route, (height, mass) in zip(routes, subjects, strict=False)
    ]


def _walk_routes(
    routes: tuple[Route, ...],
    rng: np.random.Generator,
    cache: SwingCache | None,
    *,
    lead_in_s: float,
) -> list[PlacedWalk]:
    """Each route walked by a subject drawn from ``rng``, from ``lead_in_s`` plus its delay."""
    population = Population.preset("report")
    placed = []
    for route in routes:
        height = population.height(rng)
        mass = population.mass(rng, height)
        placed.append(_walk_route(route, height, mass, cache, lead_in_s=lead_in_s))
    return placed


def _walk_route(
    route: Route, height: float, mass: float, cache: SwingCache | None, *, lead_in_s: float
) -> PlacedWalk:
    """One subject walking a route, from ``lead_in_s`` plus the route's delay."""
    human = HumanModel.for_subject(height, mass)
    gait = GaitParameters.normal(height_m=height, speed_mps=route.speed_mps)
    walk = Walker(human, gait, cache=cache).walk(route.steps)
    pose = (route.start[0], route.start[1], route.heading_rad)
    return PlacedWalk(walk, pose, lead_in_s + route.delay_s)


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
