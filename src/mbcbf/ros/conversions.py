"""ROS message <-> numpy/core conversions: the only module of src/mbcbf that imports rospy and msgs.

Every ``*_from_msg`` function raises ValueError on NaN/inf (and a zero quaternion, or an absurd
obstacle beyond :class:`~mbcbf.ros.inputs.InputLimits`), so a node drops the message with one
``except ValueError`` and a rate-limited warning.  Quaternions go through :mod:`mbcbf.geometry`
(normalised; zero or non-finite raises).
"""
import math
import struct
from typing import Sequence, Tuple, Union

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TransformStamped, Twist
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import Joy
from std_msgs.msg import Float64MultiArray

from mbcbf.msg import BackupRewards, ObstacleArray, SafetyStatus
from mbcbf.msg import Obstacle as ObstacleMsg
from mbcbf.msg import Segment as SegmentMsg

from ..geometry import quaternion_from_yaw
from ..obstacles import Obstacle, Segment
from ..reasons import Fallback, qp_status_text
from ..supervisor import LEAST_INTERVENTION
from .frames import IDENTITY, BaseInImu, base_odometry
from .inputs import MALFORMED, NAN, WRONG_TYPE, BadInput, InputLimits
from .safety import StepOutput


def _finite(name: str, values) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise BadInput(NAN, f"{name} has NaN/inf: {arr.tolist()}")
    return arr


def stamp_or_now(stamp) -> float:
    """A header stamp in seconds; a zero stamp means 'now'."""
    return stamp.to_sec() if not stamp.is_zero() else rospy.get_time()


def callerid(msg) -> str:
    """The publisher of a received message (its connection header's callerid; "" when it has none)."""
    return str(getattr(msg, "_connection_header", None) and msg._connection_header.get("callerid", "") or "")


# ------------------------------------------------------------------ pose / odometry
def set_yaw(q, theta: float):
    q.x, q.y, q.z, q.w = quaternion_from_yaw(theta)


def state_from_odom(msg: Odometry, base: BaseInImu = IDENTITY) -> Tuple[np.ndarray, float]:
    """The base's [x, y, theta] (3,) and the stamp [s] of an Odometry (OpenVINS or the simulated robot).

    ``base`` is the pose of base_link in the odometry's child frame (OpenVINS: the IMU); the pose is
    mbcbf.ros.frames.base_odometry's, the one every node uses.  BadInput (a ValueError) on NaN/inf or
    a zero quaternion.
    """
    pose, _ = base_odometry(msg, base)
    return pose[[0, 1, 3]], stamp_or_now(msg.header.stamp)


def odom_from_state(state, u, stamp: rospy.Time, frame_id: str, child_frame_id: str) -> Odometry:
    """Odometry of a planar robot at state [x, y, theta] with body twist u = [v, w]."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame_id, child_frame_id
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(state[0]), float(state[1])
    set_yaw(msg.pose.pose.orientation, float(state[2]))
    msg.twist.twist = twist_from_u(u)
    return msg


def transform_from_state(state, stamp: rospy.Time, frame_id: str, child_frame_id: str) -> TransformStamped:
    tf = TransformStamped()
    tf.header.stamp, tf.header.frame_id, tf.child_frame_id = stamp, frame_id, child_frame_id
    tf.transform.translation.x, tf.transform.translation.y = float(state[0]), float(state[1])
    set_yaw(tf.transform.rotation, float(state[2]))
    return tf


# ------------------------------------------------------------------ requested backup (std_msgs/Int8)
WIRE_LEAST_INTERVENTION = -1  # on /mbcbf/requested_backup: the least-intervention selector (the core's string)


def request_from_wire(data: int) -> Union[int, str]:
    """An Int8 request: a backup index (checked by the receiver), or -1 -> mbcbf.LEAST_INTERVENTION."""
    return LEAST_INTERVENTION if int(data) == WIRE_LEAST_INTERVENTION else int(data)


def request_to_wire(request: Union[int, str]) -> int:
    """A backup index or mbcbf.LEAST_INTERVENTION as the Int8 value."""
    if request == LEAST_INTERVENTION:
        return WIRE_LEAST_INTERVENTION
    if isinstance(request, bool) or not isinstance(request, int) or request < 0:
        raise ValueError(f"a request is a backup index >= 0 or {LEAST_INTERVENTION!r}; got {request!r}")
    return request


# ------------------------------------------------------------------ commands
def u_from_twist(msg: Twist) -> np.ndarray:
    """[v, w] = [linear.x, angular.z], shape (2,)."""
    return _finite("twist", [msg.linear.x, msg.angular.z])


def twist_from_u(u) -> Twist:
    msg = Twist()
    msg.linear.x, msg.angular.z = float(u[0]), float(u[1])
    return msg


def tracks_msg(v_left: float, v_right: float) -> Float64MultiArray:
    return Float64MultiArray(data=[float(v_left), float(v_right)])


def joy_msg(axes: Sequence[float], buttons: Sequence[int], stamp: rospy.Time) -> Joy:
    msg = Joy(axes=[float(a) for a in axes], buttons=[int(b) for b in buttons])
    msg.header.stamp = stamp
    return msg


# ------------------------------------------------------------------ obstacles
def obstacles_from_msg(msg: ObstacleArray, limits: InputLimits = InputLimits()) -> Tuple[list, float]:
    """Core obstacles -- the discs (Obstacle), then the segments (Segment) -- and the stamp [s] they were seen
    at; BadInput (a ValueError) on NaN/inf, beyond ``limits`` or a bad radius, ValueError on a segment shorter
    than MIN_SEGMENT_LENGTH.  The checks run on whole arrays (InputLimits.check_discs/check_segments): a
    500-obstacle array costs one numpy pass plus the 500 dataclasses."""
    discs = np.array([(o.x, o.y, o.vx, o.vy, o.radius) for o in msg.obstacles], dtype=float).reshape(-1, 5)
    segments = np.array([(s.x1, s.y1, s.x2, s.y2, s.margin) for s in msg.segments], dtype=float).reshape(-1, 5)
    limits.check_discs(discs)  # finite, within the limits, radius > 0: what Obstacle.__post_init__ checks, and more
    limits.check_segments(segments)
    out = _checked(Obstacle, DISC_FIELDS, discs)
    out.extend(Segment(*row) for row in segments.tolist())  # ValueError on zero length
    return out, stamp_or_now(msg.header.stamp)


DISC_FIELDS = ("x", "y", "vx", "vy", "radius")
_U32 = struct.Struct("<I")
_HEADER = struct.Struct("<III")  # std_msgs/Header: seq, stamp.secs, stamp.nsecs (then frame_id)


def obstacles_from_any(msg, limits: InputLimits = InputLimits()) -> Tuple[list, float, str]:
    """obstacles_from_bytes of a rospy.AnyMsg whose publisher declared mbcbf/ObstacleArray (BadInput
    WRONG_TYPE otherwise: AnyMsg takes any type, so the connection header's md5sum is checked here)."""
    header = getattr(msg, "_connection_header", None) or {}
    if header.get("md5sum") != ObstacleArray._md5sum:
        raise BadInput(WRONG_TYPE, f"a {header.get('type', 'message of unknown type')} is no mbcbf/ObstacleArray")
    return obstacles_from_bytes(msg._buff, limits)


def obstacles_from_bytes(buff: bytes, limits: InputLimits = InputLimits()) -> Tuple[list, float, str]:
    """obstacles_from_msg of a serialized ObstacleArray (rospy.AnyMsg's ``_buff``), plus its frame_id.

    The wire layout (ROS 1, little-endian): Header (uint32 seq, uint32 secs, uint32 nsecs, uint32 length +
    frame_id), uint32 n + n discs of 5 float64 (x, y, vx, vy, radius), uint32 m + m segments of 5 float64
    (x1, y1, x2, y2, margin).  The two blocks are read with np.frombuffer in one pass each, without genpy's
    500 message objects; the checks and the result are obstacles_from_msg's.  BadInput on a malformed buffer.
    """
    try:
        _, secs, nsecs = _HEADER.unpack_from(buff, 0)
        (n_frame,) = _U32.unpack_from(buff, 12)
        frame_id = bytes(buff[16:16 + n_frame]).decode("utf-8")
        off = 16 + n_frame
        blocks = []
        for _ in range(2):
            (n,) = _U32.unpack_from(buff, off)
            blocks.append(np.frombuffer(buff, dtype="<f8", count=5 * n, offset=off + 4).reshape(n, 5))
            off += 4 + 40 * n
    except (struct.error, ValueError, UnicodeDecodeError) as exc:
        raise BadInput(MALFORMED, f"malformed ObstacleArray ({len(buff)} bytes): {exc}") from exc
    if off != len(buff):
        raise BadInput(MALFORMED, f"malformed ObstacleArray: {len(buff) - off} bytes beyond its segments")
    discs, segments = blocks
    limits.check_discs(discs)
    limits.check_segments(segments)
    out = _checked(Obstacle, DISC_FIELDS, discs)
    out.extend(Segment(*row) for row in segments.tolist())  # ValueError on zero length
    stamp = float(secs) + float(nsecs) / 1e9 if secs or nsecs else rospy.get_time()  # a zero stamp means now
    return out, stamp, frame_id


def _checked(cls, fields: Sequence[str], rows: np.ndarray) -> list:
    """``[cls(*row) for row in rows]`` for rows that have passed a superset of cls's own checks as a whole: the
    frozen dataclasses are filled without re-running their per-field checks (10 us -> 1 us each; a
    500-obstacle array at 50 Hz).  test_ros_obstacle_sources holds them equal to the checked construction."""
    out = []
    new = object.__new__
    for row in rows.tolist():
        o = new(cls)
        o.__dict__.update(zip(fields, row))
        out.append(o)
    return out


def obstacles_msg(obstacles: Sequence, stamp: rospy.Time, frame_id: str) -> ObstacleArray:
    """ObstacleArray of core discs (Obstacle) and segments (Segment), each kept in its own array."""
    msg = ObstacleArray(
        obstacles=[ObstacleMsg(o.x, o.y, o.vx, o.vy, o.radius) for o in obstacles if isinstance(o, Obstacle)],
        segments=[SegmentMsg(o.x1, o.y1, o.x2, o.y2, o.margin) for o in obstacles if isinstance(o, Segment)])
    unknown = [type(o).__name__ for o in obstacles if not isinstance(o, (Obstacle, Segment))]
    if unknown:
        raise TypeError(f"obstacles must be Obstacle or Segment; got {unknown}")
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    return msg


# ------------------------------------------------------------------ filter outputs
def status_msg(out: StepOutput, frame_id: str, solve_time: float) -> SafetyStatus:
    """SafetyStatus of one filter step.  A stop (u = 0) names its StopReason in ``stop_reason`` and has empty
    per-backup arrays, ``qp_status`` "" and ``fallback`` false; a filtered step has ``stop_reason`` "", the
    OSQP status or fallback rule in ``qp_status`` (mbcbf.reasons.qp_status_text) and ``fallback`` true when
    the requested backup could not be used as asked (Fallback.is_fallback)."""
    msg = SafetyStatus()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(out.stamp), frame_id
    msg.h, msg.tanh_h = float(out.h), math.tanh(out.h)
    msg.active_backup, msg.requested_backup = int(out.active), int(out.requested)
    msg.u_des, msg.u, msg.solve_time = twist_from_u(out.u_des), twist_from_u(out.u), float(solve_time)
    msg.intervention = float(np.linalg.norm(out.u - out.u_des))
    msg.stop_reason = out.stop_text
    res = out.result
    if res is None:
        msg.qp_status, msg.fallback = "", False
        return msg
    msg.in_backup_set = [bool(d.in_ce) for d in res.backups]
    msg.min_h_flow = [float(d.min_h) for d in res.backups]
    msg.terminal_h_b = [float(d.h_b) for d in res.backups]
    fallback = Fallback(res.fallback)
    msg.qp_status, msg.fallback, msg.n_active = qp_status_text(fallback, res.qp_status), fallback.is_fallback, \
        len(res.active)
    return msg


def path_msg(flow: np.ndarray, stamp: rospy.Time, frame_id: str) -> Path:
    """nav_msgs/Path of one backup flow phi(tau_i), flow shape (N+1, 3)."""
    msg = Path()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    for x, y, th in flow:
        pose = PoseStamped()
        pose.header = msg.header
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        set_yaw(pose.pose.orientation, float(th))
        msg.poses.append(pose)
    return msg


def rewards_msg(rewards: Sequence[float], chosen: int, stamp: rospy.Time) -> BackupRewards:
    msg = BackupRewards(rewards=[float(r) for r in rewards], chosen=int(chosen))
    msg.header.stamp = stamp
    return msg
