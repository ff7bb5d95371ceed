"""The odometry's child frame -> the robot's base frame (no rospy).

OpenVINS publishes the pose of its IMU in its "global" frame, not the pose of the robot: the
unicycle's [x, y, theta] is the pose of base_link (the point between the tracks, x forward), so the
fixed IMU-to-base transform is applied first.  ``BaseInImu`` is the pose of base_link in the IMU
frame (what ``tf_echo imu base_link`` prints; measure it on the robot or take it from the URDF):

    p_base = p_imu + R(q_imu) t,    q_base = q_imu * r,    theta = yaw(q_base)

and the Odometry's twist (in the child frame, as OpenVINS and the simulated robot publish it)
becomes the base's world velocity, with omega = R(q_imu) w_imu (a rigid body):

    pdot_base = R(q_imu) v_imu + omega x (R(q_imu) t),    thetadot = omega_z

:func:`base_odometry` is the one function that reads a robot pose from an Odometry: the filter, the
intention node (and the bags it learns from), the markers, the simulated sensors and the scripted
pad all call it (through mbcbf.ros.conversions.state_from_odom or
mbcbf.intention.runtime.odometry_msg_inputs), so h(x) and every feature refer to the same point.
The identity (the default) is right for the simulated robot, whose odometry is the base's; its
launch file sets it (launch/sim.launch).
"""
import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from ..config import FromDict
from ..geometry import Quaternion, quaternion_multiply, rotate_by_quaternion, yaw_from_quaternion
from .inputs import BAD_QUATERNION, NAN, BadInput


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

    def odometry(self, position, orientation, linear, angular) -> Tuple[np.ndarray, np.ndarray]:
        """(pose [x, y, z, theta] (4,), world velocity [xdot, ydot, zdot, thetadot] (4,)) of the base.

        position (3,) and orientation (fields x, y, z, w) of the child frame; linear, angular (3,): its
        twist in the child frame.  BadInput on NaN/inf (NAN) or a zero quaternion (BAD_QUATERNION).
        """
        vals = np.array([*position, orientation.x, orientation.y, orientation.z, orientation.w, *linear, *angular],
                        dtype=float)
        if vals.shape != (13,) or not np.all(np.isfinite(vals)):
            raise BadInput(NAN, f"odometry has NaN/inf: {vals.tolist()}")
        try:
            arm = rotate_by_quaternion(orientation, self.xyz)  # R t
            lin, omega = rotate_by_quaternion(orientation, linear), rotate_by_quaternion(orientation, angular)
            q_base = quaternion_multiply(orientation, Quaternion(*self.quaternion))
            theta = yaw_from_quaternion(q_base)
        except ValueError as exc:
            raise BadInput(BAD_QUATERNION, f"odometry: {exc}") from exc
        pose = np.array([vals[0] + arm[0], vals[1] + arm[1], vals[2] + arm[2], theta])
        vel = lin + np.cross(omega, arm)
        return pose, np.array([vel[0], vel[1], vel[2], omega[2]])


IDENTITY = BaseInImu()


def base_odometry(msg, base: BaseInImu = IDENTITY) -> Tuple[np.ndarray, np.ndarray]:
    """THE robot pose of a nav_msgs/Odometry (or any object laid out like one; no ROS import here):
    (pose [x, y, z, theta] (4,), world velocity [xdot, ydot, zdot, thetadot] (4,)) of base_link, with
    ``base`` (the pose of base_link in the odometry's child frame) applied.  BadInput on NaN/inf or a
    zero quaternion; the unicycle state is pose[[0, 1, 3]]."""
    p, q, t = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    return base.odometry((p.x, p.y, p.z), q, (t.linear.x, t.linear.y, t.linear.z),
                         (t.angular.x, t.angular.y, t.angular.z))
