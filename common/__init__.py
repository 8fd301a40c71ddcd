"""common: what every pedlab package uses and nothing of the lab's domain.

:mod:`common.checks` (the range check behind every parameter class's message),
:mod:`common.files` (writes that never leave a file half-written), :mod:`common.lazy`
(package faces whose names load on first use, so importing the tracker does not load the body
simulator) and :mod:`common.motion` (two bodies at constant velocities: their closest
approach) and :mod:`common.planar` (poses and rigid transforms in the plane). They import the
standard library and numpy only.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
