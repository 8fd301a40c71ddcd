"""control: voluntary guidance (seed eqs. 17-24), speed control and the baselines.

Every controller takes a :class:`Situation` — time, the robot's :class:`~robot.base.BaseState`,
the goal, the tracker's :class:`~estimation.tracker.PedestrianEstimate` of every person and the
scan's static returns (:mod:`control.obstacles`) — and returns a
:class:`Command` (v, ω) clipped to the base's limits, logging its decisions as
:class:`ControlEvent` objects. :mod:`control.geometry` holds the collision possibility of eqs.
17-18 (ψ, φa, φb) and the corridor; :class:`VoluntaryGuidance` turns at the pedestrian's
landing by eq. 20 or 22 (printed or corrected), holds for one cycle and recovers by eq. 24;
:class:`SpeedControl` keeps the path and changes the speed (seed ref. [3]). Baselines:
:class:`ImmediateTurn`, :class:`SpeedOnly`, :class:`PotentialField`, :class:`NoAvoidance`,
all by name through :data:`CONTROLLERS` and :func:`make_controller`.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
