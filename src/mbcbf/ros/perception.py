"""ROS messages <-> numpy for the perception nodes (nodes/obstacle_tracker, nodes/sim_sensors).

- PointCloud2 -> organized (H, W, 3) or (N, 3) float arrays straight from the message buffer
  (np.frombuffer on the x, y, z fields), and back for the simulated cameras;
- LaserScan + its tf2 transform -> mbcbf.perception.scan.Scan in the base frame with numpy
  (:func:`scan_to_base`: beam directions rotated, the ranges kept in beam order for segmentation);
  :func:`scan_points` (laser_geometry's LaserProjection, then tf2_sensor_msgs' do_transform_cloud, per
  point in Python) is the reference it is tested against;
- geometry_msgs/TransformStamped (from a tf2 lookup) -> rotation (3, 3) and translation (3,), applied to
  a depth cloud with numpy.  tf2_sensor_msgs.do_transform_cloud transforms point by point in Python
  (PyKDL), about 1000x too slow for 3 x 640 x 480 points at 30 Hz, so clouds take the tf2 transform
  this way;
- the tracks as rviz markers: the obstacle as published (radius with buffer and margin), the
  position uncertainty (2-sigma ellipse), and a velocity arrow.
"""
import math
from dataclasses import dataclass, field
from typing import List, Sequence, Tuple

import numpy as np
from geometry_msgs.msg import Point, TransformStamped
from sensor_msgs.msg import LaserScan, PointCloud2, PointField
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker

from ..geometry import rotate_by_quaternion, yaw_from_quaternion
from ..perception.tracker import Track, Tracker

_TYPES = {PointField.FLOAT32: "f4", PointField.FLOAT64: "f8"}


@dataclass(frozen=True)
class TrackerNodeConfig:
    """Params of nodes/obstacle_tracker other than its segmenter and tracker (config/perception.yaml)."""

    frame_id: str = "global"  # the filter's frame
    base_frame: str = "base_link"  # the height band is applied in this frame
    rate: float = 30.0  # tracker frames per second [Hz]
    sensor_timeout: float = 0.5  # sensor messages older than this are not used [s]
    tf_timeout: float = 0.05  # wait for a transform at most this long [s]
    cloud_topics: Tuple[str, ...] = ()  # sensor_msgs/PointCloud2 topics
    scan_topics: Tuple[str, ...] = ()  # sensor_msgs/LaserScan topics, each with its own frame
    markers: bool = True  # publish the tracks as rviz markers on ~markers
    static_obstacles: list = field(default_factory=list)  # merged into every array (params.obstacles form)

    def __post_init__(self):
        for name in ("rate", "sensor_timeout", "tf_timeout"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"obstacle_tracker {name} must be a finite number > 0; got {value!r}")
        for name in ("cloud_topics", "scan_topics"):
            value = getattr(self, name)
            if isinstance(value, str) or not all(isinstance(t, str) and t for t in value):
                raise ValueError(f"obstacle_tracker {name} must be a list of topic names; got {value!r}")
            object.__setattr__(self, name, tuple(value))
        if not self.cloud_topics and not self.scan_topics:
            raise ValueError("obstacle_tracker needs cloud_topics or scan_topics")
        both = set(self.cloud_topics) & set(self.scan_topics)
        if both:
            raise ValueError(f"obstacle_tracker: topics {sorted(both)} are in both cloud_topics and scan_topics")
        if not self.frame_id or not self.base_frame:
            raise ValueError("obstacle_tracker frame_id and base_frame must be frame names")


# ------------------------------------------------------------------ clouds
def cloud_to_array(msg: PointCloud2, stride: int = 1) -> np.ndarray:
    """x, y, z of a PointCloud2 as float64: (H, W, 3) when organized (height > 1), else (N, 3).

    ``stride`` > 1 keeps every stride-th row and column of an organized cloud (every stride**2-th
    point of a flat one) before anything is copied.  ValueError when x, y or z is missing or not a
    float field.
    """
    fields = {f.name: f for f in msg.fields}
    names, formats, offsets = [], [], []
    for name in "xyz":
        f = fields.get(name)
        if f is None or f.datatype not in _TYPES or f.count != 1:
            raise ValueError(f"PointCloud2 needs float fields x, y, z; got {[f.name for f in msg.fields]}")
        names.append(name)
        formats.append((">" if msg.is_bigendian else "<") + _TYPES[f.datatype])
        offsets.append(f.offset)
    dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": msg.point_step})
    n = msg.width * msg.height
    if n == 0:
        return np.zeros((0, 3))
    if msg.row_step == msg.width * msg.point_step:
        rec = np.frombuffer(msg.data, dtype=dtype, count=n)
    else:  # padded rows
        buf = np.frombuffer(msg.data, dtype=np.uint8).reshape(msg.height, msg.row_step)[:, :msg.width * msg.point_step]
        rec = np.frombuffer(np.ascontiguousarray(buf).tobytes(), dtype=dtype, count=n)
    if msg.height > 1:
        rec = rec.reshape(msg.height, msg.width)[::stride, ::stride]
    else:
        rec = rec[:: stride * stride]
    return np.stack([rec["x"], rec["y"], rec["z"]], axis=-1).astype(float)


def array_to_cloud(points: np.ndarray, header) -> PointCloud2:
    """An organized (H, W, 3) or (N, 3) array as a float32 x, y, z PointCloud2 (NaN for no return)."""
    p = np.asarray(points, dtype=np.float32)
    h, w = (p.shape[0], p.shape[1]) if p.ndim == 3 else (1, p.reshape(-1, 3).shape[0])
    msg = PointCloud2()
    msg.header = header
    msg.height, msg.width = h, w
    msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    msg.is_bigendian, msg.point_step, msg.row_step = False, 12, 12 * w
    msg.is_dense = bool(np.isfinite(p).all())
    msg.data = np.ascontiguousarray(p.reshape(-1, 3)).tobytes()
    return msg


def scan_msg(ranges: np.ndarray, angle_min: float, angle_increment: float, range_min: float, range_max: float,
             header) -> LaserScan:
    msg = LaserScan()
    msg.header = header
    msg.angle_min, msg.angle_increment = float(angle_min), float(angle_increment)
    msg.angle_max = float(angle_min + angle_increment * (len(ranges) - 1))
    msg.range_min, msg.range_max = float(range_min), float(range_max)
    msg.ranges = [float(r) for r in ranges]
    return msg


def scan_points(msg: LaserScan, tf: TransformStamped, projector) -> np.ndarray:
    """A scan's returns in the transform's target frame (N, 3): laser_geometry's LaserProjection, then
    tf2_sensor_msgs' do_transform_cloud (per point in Python; fine for a scan's few hundred points)."""
    from tf2_sensor_msgs.tf2_sensor_msgs import do_transform_cloud

    pts = cloud_to_array(do_transform_cloud(projector.projectLaser(msg), tf)).reshape(-1, 3)
    return pts[np.isfinite(pts).all(axis=1)]


def scan_to_base(msg: LaserScan, tf: TransformStamped):
    """A LaserScan in the base frame (mbcbf.perception.scan.Scan) by its sensor's tf2 transform (numpy)."""
    from ..perception.scan import scan_from_laser

    R, t = rigid(tf)
    return scan_from_laser(msg.ranges, msg.angle_min, msg.angle_increment, R, t, msg.range_min)


# ------------------------------------------------------------------ transforms
def rigid(tf: TransformStamped) -> Tuple[np.ndarray, np.ndarray]:
    """Rotation (3, 3) and translation (3,) of a tf2 transform (ValueError on a zero/NaN quaternion)."""
    q, t = tf.transform.rotation, tf.transform.translation
    R = np.column_stack([rotate_by_quaternion(q, v) for v in np.eye(3)])
    tr = np.array([t.x, t.y, t.z], dtype=float)
    if not np.all(np.isfinite(tr)):
        raise ValueError(f"transform {tf.header.frame_id} <- {tf.child_frame_id} has a non-finite translation")
    return R, tr


def planar_pose(tf: TransformStamped) -> np.ndarray:
    """[x, y, yaw] of the child frame in the parent frame (base_link in the filter's frame)."""
    t = tf.transform.translation
    pose = np.array([t.x, t.y, yaw_from_quaternion(tf.transform.rotation)], dtype=float)
    if not np.all(np.isfinite(pose)):
        raise ValueError("the base pose is not finite")
    return pose


def nan_fraction(points: np.ndarray) -> float:
    """Fraction of the points with a NaN/inf coordinate (1.0 for an empty cloud)."""
    p = np.asarray(points).reshape(-1, 3)
    return 1.0 if len(p) == 0 else float(1.0 - np.isfinite(p).all(axis=1).mean())


# ------------------------------------------------------------------ rviz
def track_markers(frame: str, tracker: Tracker, t: float, lifetime: float = 0.3, segments=()) -> List[Marker]:
    """Per confirmed track: the published obstacle disc, its 2-sigma position ellipse, a velocity arrow and its
    id; and the segments (M, 4) as one line list."""
    out = []
    for tr in tracker.confirmed():
        out += _track(frame, tr, tracker.radius(tr), t, lifetime)
    seg = np.asarray(segments, dtype=float).reshape(-1, 4)
    if len(seg):
        m = _marker(frame, "segments", 0, Marker.LINE_LIST, (1.0, 0.4, 0.1, 1.0), (0.04, 0.0, 0.0), lifetime)
        m.points = [Point(float(a), float(b), 0.05) for x1, y1, x2, y2 in seg for a, b in ((x1, y1), (x2, y2))]
        out.append(m)
    return out


def _marker(frame, ns, ident, kind, color, scale, lifetime) -> Marker:
    m = Marker()
    m.header.frame_id, m.ns, m.id, m.type, m.action = frame, ns, ident, kind, Marker.ADD
    m.scale.x, m.scale.y, m.scale.z = scale
    m.color = ColorRGBA(*color)
    m.pose.orientation.w = 1.0
    m.lifetime.secs, m.lifetime.nsecs = int(lifetime), int((lifetime % 1.0) * 1e9)
    return m


def _track(frame: str, tr: Track, radius: float, t: float, lifetime: float) -> Sequence[Marker]:
    dt = max(t - tr.t, 0.0)
    x, y = tr.s[0] + tr.s[2] * dt, tr.s[1] + tr.s[3] * dt
    disc = _marker(frame, "track_obstacle", tr.id, Marker.CYLINDER, (0.2, 0.6, 1.0, 0.3),
                   (2 * radius, 2 * radius, 0.04), lifetime)
    disc.pose.position = Point(x, y, 0.02)
    w, V = np.linalg.eigh(tr.P[:2, :2])
    yaw = math.atan2(V[1, 1], V[0, 1])
    sig = 2.0 * np.sqrt(np.maximum(w, 0.0))
    ell = _marker(frame, "track_uncertainty", tr.id, Marker.CYLINDER, (1.0, 1.0, 0.2, 0.6),
                  (max(2 * sig[1], 0.01), max(2 * sig[0], 0.01), 0.06), lifetime)
    ell.pose.position = Point(x, y, 0.05)
    ell.pose.orientation.z, ell.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    arrow = _marker(frame, "track_velocity", tr.id, Marker.ARROW, (0.1, 0.9, 0.9, 1.0), (0.05, 0.1, 0.1), lifetime)
    arrow.points = [Point(x, y, 0.6), Point(x + tr.s[2], y + tr.s[3], 0.6)]
    label = _marker(frame, "track_id", tr.id, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.2), lifetime)
    label.pose.position = Point(x, y, 0.9)
    label.text = f"#{tr.id} {math.hypot(tr.s[2], tr.s[3]):.2f} m/s"
    return [disc, ell, arrow, label]
