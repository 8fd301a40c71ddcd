"""biped.walk: a plan of steps made a whole-body walk, in parts.

:mod:`~biped.walk.placement` (steps and where each swing lands), :mod:`~biped.walk.targets`
(the soles and the trunk from the swings' OCP solutions), :mod:`~biped.walk.timeline` (double
and single supports in turn), :mod:`~biped.walk.whole_body` (placo's IK),
:mod:`~biped.walk.walker` (:class:`Walker`: the whole walk at once) and
:mod:`~biped.walk.live` (:class:`LiveWalk`: decided step by step in a closed loop);
:mod:`~biped.walk.frames` holds their planar geometry.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
