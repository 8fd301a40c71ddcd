"""biped.pedestrian: how the walker perceives the robot and decides its steps.

:mod:`~biped.pedestrian.reactive` holds the seed's decision model, :class:`ReactivePedestrian`:
it decides at its landings whether and which way to dodge a robot it sees
(:class:`RobotSighting`), logs :class:`PedestrianDecision` objects and walks them as a
:class:`~biped.walk.LiveWalk`. :mod:`~biped.pedestrian.steering` holds the walker steered by a
decision model (:class:`SteeringPedestrian`: an intent of heading and speed, carried out a step
ahead with trims at toe-off), and :mod:`~biped.pedestrian.mpd` the minimal predicted distance
regulation (:class:`MpdModel`, Olivier et al.). Every walker perceives the robot through
:class:`Perception`, after its latency. :func:`make_pedestrian` builds the one named by
:attr:`PedestrianParameters.model`.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
