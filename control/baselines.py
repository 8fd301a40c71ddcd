"""The controllers voluntary guidance is measured against, and the registry of all of them.

- :class:`NoAvoidance`: straight for the goal at cruise speed, ω = c1 θ_g.
- :class:`PotentialField`: the artificial potential field the seed criticises. The force is an
  attraction k_att ê_goal toward the goal plus, within ρ0 of each person's body, the
  repulsion η (1/ρ - 1/ρ0) / ρ² ê_away (ρ the distance to the person [m]), plus the same
  from the nearest static obstacle point (walls, furniture: ``Situation.obstacles``) within
  ρ0_obstacle of the robot's centre (Khatib's nearest-point form, so a wall repels as one
  obstacle however many returns it gives); the robot steers toward the force, ω = k_θ
  wrap(θ_F - yaw), at v = v_cruise max(0, cos(θ_F - yaw)).
- :class:`ImmediateTurn`: voluntary guidance that turns as soon as a collision is possible
  instead of waiting for a landing (:attr:`~control.guidance.Trigger.DETECTION`).
- :class:`SpeedOnly`: speed control everywhere, inside the corridor too.

:data:`CONTROLLERS` maps each registry name (``Controller.name``) to its class;
:func:`make_controller` builds one by name.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from common.checks import check_in_range
from control.cone import ConeGuidance
from control.controller import Command, Controller, CruiseParameters, Situation
from control.errors import UnknownController
from control.geometry import wrap_angle
from control.guidance import GuidanceParameters, Trigger, VoluntaryGuidance
from control.speed import SpeedControl

__all__ = [
    "CONTROLLERS",
    "ImmediateTurn",
    "NoAvoidance",
    "PotentialField",
    "PotentialFieldParameters",
    "SpeedOnly",
    "make_controller",
]

_NEAREST_M = 1e-3


class NoAvoidance(Controller):
    """Drives to the goal at cruise speed and ignores persons and obstacles: ω = c1 θ_g.

    Args:
        cruise: Cruise speed, goal gain and limits.
    """

    name = "none"

    def _command(self, situation: Situation) -> Command:
        return Command(self.cruise.speed_mps, self.goal_seeking_omega(situation))


@dataclass(frozen=True)
class PotentialFieldParameters:
    """The potential field's gains.

    Attributes:
        k_att: Attraction's magnitude (a unit vector toward the goal times k_att) [1], in
            (0, 100].
        eta: Repulsion gain η [m³], in [0, 100].
        rho0_m: ρ0, the distance beyond which a person does not repel [m], in (0, 20].
        obstacle_rho0_m: ρ0 of the static obstacles, from the robot's centre [m], in [0, 20]
            (0: they do not repel); the footprint's half length (0.45 m) and a margin.
        k_heading: Heading gain, ω = k_θ (θ_F - yaw) [1/s], in (0, 100].
    """

    k_att: float = 1.0
    eta: float = 1.0
    rho0_m: float = 2.0
    obstacle_rho0_m: float = 1.0
    k_heading: float = 2.0

    def __post_init__(self) -> None:
        check_in_range("k_att", self.k_att, 0.0, 100.0, open_low=True)
        check_in_range("eta", self.eta, 0.0, 100.0, "m³")
        check_in_range("rho0_m", self.rho0_m, 0.0, 20.0, "m", open_low=True)
        check_in_range("obstacle_rho0_m", self.obstacle_rho0_m, 0.0, 20.0, "m")
        check_in_range("k_heading", self.k_heading, 0.0, 100.0, "1/s", open_low=True)


class PotentialField(Controller):
    """Artificial potential field: attraction to the goal, repulsion from persons and obstacles.

    A source closer than 1 mm repels as if at 1 mm, away from the robot's heading.

    Args:
        parameters: The field's gains.
        cruise: Cruise speed, tolerance and limits (c1 is not used).

    Attributes:
        parameters: As given.
        force: The last total force (x, y) in the world [1], ``None`` before the first call.
    """

    name = "potential-field"

    def __init__(
        self,
        parameters: PotentialFieldParameters | None = None,
        cruise: CruiseParameters | None = None,
    ) -> None:
        super().__init__(cruise)
        self.parameters = parameters if parameters is not None else PotentialFieldParameters()
        self.force: np.ndarray | None = None

    def _reset(self) -> None:
        self.force = None

    def total_force(self, situation: Situation) -> np.ndarray:
        """Attraction plus repulsion at the robot's centre (world (x, y)) [1]."""
        p = self.parameters
        robot = situation.robot
        here = np.array([robot.x_m, robot.y_m])
        to_goal = situation.goal_xy - here
        distance = float(np.hypot(*to_goal))
        force = p.k_att * to_goal / distance if distance > 0.0 else np.zeros(2)
        sources = [(np.asarray(q.body_position, dtype=float), p.rho0_m) for q in situation.persons]
        obstacles = situation.obstacles
        if len(obstacles) and p.obstacle_rho0_m > 0.0:
            nearest = obstacles[int(np.argmin(np.hypot(*(obstacles - here).T)))]
            sources.append((nearest, p.obstacle_rho0_m))
        for where, rho0 in sources:
            away = here - where
            rho = float(np.hypot(*away))
            if rho < rho0:
                if rho < _NEAREST_M:
                    rho = _NEAREST_M
                    away = -np.array([math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)])
                else:
                    away = away / rho
                force = force + p.eta * (1.0 / rho - 1.0 / rho0) / rho**2 * away
        return force

    def _command(self, situation: Situation) -> Command:
        self.force = self.total_force(situation)
        if not np.any(self.force):
            return Command(0.0, 0.0)
        error = wrap_angle(math.atan2(self.force[1], self.force[0]) - situation.robot.yaw_rad)
        speed = self.cruise.speed_mps * max(0.0, math.cos(error))
        return Command(speed, self.parameters.k_heading * error)


class ImmediateTurn(VoluntaryGuidance):
    """Voluntary guidance that turns at detection: t_avo is the first collision-possible scan.

    The same controller as :class:`~control.guidance.VoluntaryGuidance` with ``trigger``
    forced to :attr:`~control.guidance.Trigger.DETECTION`; after a hold with a collision still
    possible it turns again at once.

    Args:
        parameters: As :class:`~control.guidance.VoluntaryGuidance`'s; ``trigger`` is replaced.
    """

    name = "immediate-turn"

    def __init__(self, parameters: GuidanceParameters | None = None) -> None:
        base = parameters if parameters is not None else GuidanceParameters()
        super().__init__(replace(base, trigger=Trigger.DETECTION))


class SpeedOnly(SpeedControl):
    """Speed control everywhere (seed ref. [3] alone): the path is never changed."""

    name = "speed-only"


CONTROLLERS: Mapping[str, Callable[..., Controller]] = MappingProxyType(
    {
        cls.name: cls
        for cls in (
            VoluntaryGuidance,
            ConeGuidance,
            ImmediateTurn,
            SpeedOnly,
            PotentialField,
            NoAvoidance,
        )
    }
)
"""Registry name → controller class (read-only): "guidance" (the seed's), "cone-guidance"
(the sound variant, :mod:`control.cone`), "immediate-turn", "speed-only", "potential-field",
"none". Each builds with no arguments."""


def make_controller(name: str, **kwargs: object) -> Controller:
    """A new controller by registry name.

    Args:
        name: One of :data:`CONTROLLERS`' keys.
        **kwargs: Passed to the controller's constructor (e.g. ``parameters=...``).

    Raises:
        UnknownController: If the name is not registered; it lists the valid names.
    """
    try:
        factory = CONTROLLERS[name]
    except KeyError:
        raise UnknownController(name, tuple(sorted(CONTROLLERS))) from None
    return factory(**kwargs)
