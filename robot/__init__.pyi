from robot.base import BaseState, DifferentialDrive, DriveLimits, DriveStep
from robot.errors import RobotError, UnknownPreset
from robot.laser import (
    LOGS_LIKE,
    PRESETS,
    Clutter,
    LaserScanner,
    LaserSpec,
    Obstacles,
    Scan,
    cast_rays,
)
from robot.log import (
    LASER_SCAN_MSGDEF,
    TF_MESSAGE_MSGDEF,
    LoggedScan,
    mcap_bytes,
    read_scans,
    write_scans,
)
from robot.model import POWERBOT_URDF, PowerBot
from robot.survey import (
    WalkScan,
    laser_pose,
    out_of_plane_fraction,
    rear_leg_hidden_fraction,
    scan_walk,
    sense_legs,
)

__all__ = [
    "LASER_SCAN_MSGDEF",
    "LOGS_LIKE",
    "POWERBOT_URDF",
    "PRESETS",
    "TF_MESSAGE_MSGDEF",
    "BaseState",
    "Clutter",
    "DifferentialDrive",
    "DriveLimits",
    "DriveStep",
    "LaserScanner",
    "LaserSpec",
    "LoggedScan",
    "Obstacles",
    "PowerBot",
    "RobotError",
    "Scan",
    "UnknownPreset",
    "WalkScan",
    "cast_rays",
    "laser_pose",
    "mcap_bytes",
    "out_of_plane_fraction",
    "read_scans",
    "rear_leg_hidden_fraction",
    "scan_walk",
    "sense_legs",
    "write_scans",
]
