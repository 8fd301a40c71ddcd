"""The scene presets: ``empty``, ``corridor`` and ``office``.

Frames as in :mod:`world.scene`: the robot starts at the origin facing +x; the seed's encounter
has the walker start 5 m ahead, so every preset leaves the band |y| < 1.2 m free from x = -1 to
x = 7 (the robot's dodges and the walker's), with furniture beside it, and open behind the
robot, where the walker goes on once it has passed.

``office`` is the south end of an open-plan office, 11 m wide: a row of desks in the open plan
to the north and one along the south wall, their chairs pulled out, a meeting table
with two chairs, cabinets, a pillar, bins, a plant and a coat stand — the things that make the
shared real logs' 20-30 leg-sized clusters a scan. The pieces have real furniture's sizes (see
:mod:`world.items`); their number and places were chosen so that the detector finds as many
leg-sized clusters, as closely spaced, as in those logs (README, "Scenes").
"""

from __future__ import annotations

import math

from world.errors import UnknownScene
from world.items import Box, Chair, Item, Pole, Table, Wall
from world.scene import Scene

__all__ = ["SCENES", "scene"]

_NORTH, _SOUTH = math.pi / 2, -math.pi / 2


def _desk_row(xs: tuple[float, ...], y: float, facing: float) -> list[Item]:
    """Desks 1.6 × 0.8 m along a wall, each with its chair pulled out towards the room."""
    items: list[Item] = []
    side = 1.0 if facing > 0 else -1.0  # the chair sits on the room's side of the desk
    for k, x in enumerate(xs):
        items.append(Table((x, y), (1.6, 0.8)))
        turn = 0.25 * (-1) ** k  # chairs are never quite square to their desks
        items.append(Chair((x + 0.15 * (-1) ** k, y - side * 0.75), facing + turn))
    return items


def _office() -> Scene:
    # The south end of the open plan: a wall with a door, the side walls; to the north the
    # floor goes on past the desks, and to the north-west into a corridor. The west wall has
    # an opening 2.6 m wide into the next room, where the encounter's walker goes on.
    items: list[Item] = [
        Wall((-2.0, -4.0), (7.0, -4.0)),
        Wall((8.1, -4.0), (9.0, -4.0)),
        Wall((9.0, -4.0), (9.0, 14.0)),
        Wall((-2.0, 5.0), (-2.0, 1.3)),
        Wall((-2.0, -1.3), (-2.0, -4.0)),
    ]
    items += _desk_row((0.3, 3.3), 3.4, _NORTH)
    items += _desk_row((4.6,), -3.4, _SOUTH)
    meeting = (7.6, -2.0)
    items.append(Table(meeting, (1.8, 0.9), leg_m=0.06, square_legs=False, inset_m=0.12))
    items.append(Chair((meeting[0], meeting[1] + 0.8), _SOUTH))
    items.append(Chair((meeting[0] + 0.1, meeting[1] - 0.8), _NORTH))
    items += [
        Chair((3.9, 1.75), 0.5),  # left out in the room
        Box((-1.5, 3.7), (0.8, 0.45)),  # cabinets
        Box((1.0, -3.7), (1.2, 0.45)),
        Box((8.7, 2.8), (0.8, 0.45), _NORTH),
        Box((4.0, -2.1), (0.4, 0.4)),  # a pillar
        Pole((1.55, 3.55), 0.15),  # a bin
        Pole((-1.6, -3.6), 0.2),  # a plant
        Pole((8.6, -3.6), 0.025),  # a coat stand
    ]
    return Scene("office", tuple(items))


def _corridor() -> Scene:
    """A corridor 2.6 m wide and 16 m long, with door recesses, a bench and a bin."""
    items: list[Item] = [
        Wall((-2.0, 1.3), (2.0, 1.3)),
        Wall((2.0, 1.3), (2.0, 1.5)),  # a door recess on the left
        Wall((2.0, 1.5), (3.0, 1.5)),
        Wall((3.0, 1.5), (3.0, 1.3)),
        Wall((3.0, 1.3), (14.0, 1.3)),
        Wall((-2.0, -1.3), (6.0, -1.3)),
        Wall((6.0, -1.3), (6.0, -1.5)),  # and one on the right
        Wall((6.0, -1.5), (7.0, -1.5)),
        Wall((7.0, -1.5), (7.0, -1.3)),
        Wall((7.0, -1.3), (14.0, -1.3)),
        Table((4.5, 1.05), (1.2, 0.4), leg_m=0.04, square_legs=False, inset_m=0.08),  # a bench
        Pole((9.0, -1.1), 0.15),  # a bin
        Pole((11.0, 1.2), 0.08),  # a fire extinguisher
    ]
    return Scene("corridor", tuple(items))


SCENES = {
    "empty": lambda: Scene("empty"),
    "corridor": _corridor,
    "office": _office,
}
"""The presets by name (each call builds the scene)."""


def scene(name: str) -> Scene:
    """The preset ``name``.

    Raises:
        UnknownScene: If there is no such preset (the error lists them).
    """
    if name not in SCENES:
        raise UnknownScene(name, SCENES)
    return SCENES[name]()
