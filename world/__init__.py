"""world: the static scene the robot and the walkers share — walls and furniture.

:mod:`world.items` (walls, tables, chairs, boxes, poles: their footprints 0.1 m above the
floor), :mod:`world.scene` (:class:`Scene`: the items, their circles and segments for the
laser, which item a beam hit, clearance, scene files) and :mod:`world.presets` (``empty``,
``corridor``, ``office``). It lies below :mod:`biped` and :mod:`robot` and imports numpy and
:mod:`common` only, so walkers can avoid what the laser sees without an import running upward.
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
