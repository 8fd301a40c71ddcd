from common.checks import check_in_range, check_integer, check_interval
from common.files import replace_folder, write_atomic
from common.lazy import attach_stub
from common.motion import closest_approach

__all__ = [
    "attach_stub",
    "check_in_range",
    "check_integer",
    "check_interval",
    "closest_approach",
    "replace_folder",
    "write_atomic",
]
