"""biped.pedestrian: how the walker perceives the robot and decides its steps.

:mod:`~biped.pedestrian.reactive` holds today's decision model, :class:`ReactivePedestrian`: it
decides at its landings whether and which way to dodge a robot it sees
(:class:`RobotSighting`), logs :class:`PedestrianDecision` objects and walks them as a
:class:`~biped.walk.LiveWalk`. Other decision models go beside it.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
