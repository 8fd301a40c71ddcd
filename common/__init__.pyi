from common.checks import check_in_range, check_integer, check_interval
from common.files import replace_folder, write_atomic
from common.lazy import attach_stub
from common.motion import closest_approach
from common.planar import Pose, compose, invert, point_to_world, rotation, to_frame, to_world

__all__ = [
    "Pose",
    "attach_stub",
    "check_in_range",
    "check_integer",
    "check_interval",
    "closest_approach",
    "compose",
    "invert",
    "point_to_world",
    "replace_folder",
    "rotation",
    "to_frame",
    "to_world",
    "write_atomic",
]
