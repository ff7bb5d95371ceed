"""The odometry's child frame -> the robot's base frame (no rospy).

OpenVINS publishes the pose of its IMU in its "global" frame, not the pose of the robot: the
unicycle's [x, y, theta] is the pose of base_link (the point between the tracks, x forward), so the
fixed IMU-to-base transform is applied first.  ``BaseInImu`` is the pose of base_link in the IMU
frame (what ``tf_echo imu base_link`` prints; measure it on the robot or take it from the URDF):

    p_base = p_imu + R(q_imu) t,    q_base = q_imu * r,    theta = yaw(q_base)

The identity (the default) is right for the simulated robot, whose odometry is the base's.
"""
import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from ..config import FromDict
from ..geometry import Quaternion, quaternion_multiply, rotate_by_quaternion, yaw_from_quaternion


@dataclass(frozen=True)
class BaseInImu(FromDict):
    """The pose of base_link in the odometry's child frame (config/robot.yaml, safety_filter/base_in_imu)."""

    xyz: Sequence[float] = (0.0, 0.0, 0.0)  # t, translation of base_link in the IMU frame [m]
    quaternion: Sequence[float] = (0.0, 0.0, 0.0, 1.0)  # r, rotation of base_link in the IMU frame (x, y, z, w)

    def __post_init__(self):
        t, r = tuple(float(v) for v in self.xyz), tuple(float(v) for v in self.quaternion)
        if len(t) != 3 or not all(math.isfinite(v) for v in t):
            raise ValueError(f"BaseInImu.xyz must be 3 finite numbers [m]; got {self.xyz!r}")
        if len(r) != 4 or not all(math.isfinite(v) for v in r) or abs(math.sqrt(sum(v * v for v in r)) - 1.0) > 1e-3:
            raise ValueError(f"BaseInImu.quaternion must be a unit quaternion [x, y, z, w]; got {self.quaternion!r}")
        object.__setattr__(self, "xyz", t)
        object.__setattr__(self, "quaternion", r)

    def base_pose(self, p, q) -> Tuple[np.ndarray, Quaternion]:
        """Base position (3,) and orientation from the child frame's position p (x, y, z) and quaternion q."""
        p_base = np.array([p.x, p.y, p.z], dtype=float) + rotate_by_quaternion(q, self.xyz)
        return p_base, quaternion_multiply(q, Quaternion(*self.quaternion))

    def state(self, p, q) -> np.ndarray:
        """The unicycle state [x, y, theta] of the base, shape (3,)."""
        p_base, q_base = self.base_pose(p, q)
        return np.array([p_base[0], p_base[1], yaw_from_quaternion(q_base)])
