"""The odometry's child frame -> the robot's base frame, for the ROS edge: :mod:`mbcbf.frames` (core).

``BaseInImu`` (config/robot.yaml ``base_in_imu``, the global param /base_in_imu) and
:func:`base_odometry`, the one function that reads a robot pose from a nav_msgs/Odometry, live in the
core so that the intention inference layer uses them too; they are re-exported here.
"""
from ..frames import IDENTITY, BaseInImu, base_odometry

__all__ = ["IDENTITY", "BaseInImu", "base_odometry"]
