"""robot: the PowerBot, its differential drive, and a laser that sees the legs at 0.1 m.

:class:`PowerBot` reads the shipped URDF (footprint, laser mount and height);
:class:`DifferentialDrive` clips commands to the limits and integrates exact arcs;
:class:`LaserScanner` casts a :class:`LaserSpec`'s beams against the legs' outlines and
clutter, with noise, dropout and range limits; :func:`scan_walk` scans a recorded walk; scans
go to and from MCAP as ROS 2 ``sensor_msgs/msg/LaserScan`` (:func:`write_scans`,
:func:`read_scans`).
"""

from common.lazy import attach_stub

__getattr__, __dir__, __all__ = attach_stub(__name__, __file__)
