"""control: voluntary guidance (seed eqs. 17-24), speed control and the baselines.

Every controller takes a :class:`Situation` — time, the robot's :class:`~robot.base.BaseState`,
the goal and the tracker's :class:`~estimation.tracker.PedestrianEstimate` — and returns a
:class:`Command` (v, ω) clipped to the base's limits, logging its decisions as
:class:`ControlEvent` objects. :mod:`control.geometry` holds the collision possibility of eqs.
17-18 (ψ, φa, φb) and the corridor; :class:`VoluntaryGuidance` turns at the pedestrian's
landing by eq. 20 or 22 (printed or corrected), holds for one cycle and recovers by eq. 24;
:class:`SpeedControl` keeps the path and changes the speed (seed ref. [3]). Baselines:
:class:`ImmediateTurn`, :class:`SpeedOnly`, :class:`PotentialField`, :class:`NoAvoidance`,
all by name through :data:`CONTROLLERS` and :func:`make_controller`.
"""

from control.baselines import (
    CONTROLLERS,
    ImmediateTurn,
    NoAvoidance,
    PotentialField,
    PotentialFieldParameters,
    SpeedOnly,
    make_controller,
)
from control.controller import (
    EVENT_KINDS,
    Command,
    ControlEvent,
    Controller,
    CruiseParameters,
    Situation,
    goal_heading_error,
)
from control.errors import ControlError, SituationOutOfOrder, UnknownController
from control.geometry import (
    CollisionCheck,
    collision_check,
    in_corridor,
    lateral_offset,
    relative_velocity_direction,
    tangent_directions,
    wrap_angle,
)
from control.guidance import (
    GuidanceMode,
    GuidanceParameters,
    Trigger,
    TurnForm,
    VoluntaryGuidance,
    turn_rate,
)
from control.speed import SpeedControl, SpeedParameters, choose_speed, minimum_distance

__all__ = [
    "CONTROLLERS",
    "EVENT_KINDS",
    "CollisionCheck",
    "Command",
    "ControlError",
    "ControlEvent",
    "Controller",
    "CruiseParameters",
    "GuidanceMode",
    "GuidanceParameters",
    "ImmediateTurn",
    "NoAvoidance",
    "PotentialField",
    "PotentialFieldParameters",
    "Situation",
    "SituationOutOfOrder",
    "SpeedControl",
    "SpeedOnly",
    "SpeedParameters",
    "Trigger",
    "TurnForm",
    "UnknownController",
    "VoluntaryGuidance",
    "choose_speed",
    "collision_check",
    "goal_heading_error",
    "in_corridor",
    "lateral_offset",
    "make_controller",
    "minimum_distance",
    "relative_velocity_direction",
    "tangent_directions",
    "turn_rate",
    "wrap_angle",
]
