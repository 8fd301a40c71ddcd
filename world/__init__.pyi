from world.errors import SceneError, UnknownScene, WorldError
from world.items import ITEM_TYPES, Box, Chair, Item, Pole, Table, Wall
from world.presets import SCENES, scene
from world.scene import Scene

__all__ = [
    "ITEM_TYPES",
    "SCENES",
    "Box",
    "Chair",
    "Item",
    "Pole",
    "Scene",
    "SceneError",
    "Table",
    "UnknownScene",
    "Wall",
    "WorldError",
    "scene",
]
