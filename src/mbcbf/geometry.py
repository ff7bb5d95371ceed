"""Planar geometry shared by every layer: quaternions and body-to-world rotations (no rospy, no numba).

A quaternion is anything with fields x, y, z, w (geometry_msgs/Quaternion, or a namedtuple).
Readings are normalised first, so a non-unit quaternion gives the yaw it stands for; a zero or
non-finite one has no orientation and raises ValueError (the caller drops the message and logs).
"""
import math
from collections import namedtuple

import numpy as np

Quaternion = namedtuple("Quaternion", "x y z w")


def wrap_angle(a: float) -> float:
    """a wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def quaternion_norm(q) -> float:
    """|q| (1 for a valid orientation)."""
    return math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)


def _unit(q):
    n = quaternion_norm(q)
    if not math.isfinite(n) or n < 1e-9:
        raise ValueError(f"quaternion has no orientation (|q| = {n!r}): {[q.x, q.y, q.z, q.w]}")
    return q.x / n, q.y / n, q.z / n, q.w / n


def yaw_from_quaternion(q) -> float:
    """theta, the rotation about z of the normalised q [rad] (roll and pitch ignored)."""
    x, y, z, w = _unit(q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def rotate_by_quaternion(q, v) -> np.ndarray:
    """v (3,) rotated by the normalised q (body -> world), shape (3,)."""
    x, y, z, w = _unit(q)
    u, v = np.array([x, y, z]), np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def quaternion_multiply(a, b) -> Quaternion:
    """The Hamilton product a * b (apply b, then a), normalised; zero or non-finite raises ValueError."""
    ax, ay, az, aw = _unit(a)
    bx, by, bz, bw = _unit(b)
    return Quaternion(aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                      aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def quaternion_from_yaw(theta: float):
    """(x, y, z, w) of a rotation by theta about z."""
    return 0.0, 0.0, math.sin(0.5 * theta), math.cos(0.5 * theta)
