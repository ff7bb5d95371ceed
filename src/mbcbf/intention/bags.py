"""Episodes from rosbags recorded on the robot (Debian's python3-rosbag; no rospy node needed).

Topics (``BagTopics``, configurable; defaults as recorded by launch/collect.launch):

=====================  ============================  ===================================================
/mbcbf/odom            nav_msgs/Odometry             pose [x, y, z, yaw]; twist in the child (body) frame,
                                                     rotated by the orientation into the world frame
/mbcbf/cmd_vel_desired geometry_msgs/Twist           the driver's u_des = [linear.x, angular.z]
/mbcbf/obstacles       mbcbf/ObstacleArray           obstacles at the message time, moved on at their velocity
/mbcbf/backup_label    mbcbf/BackupLabel             button presses: the label is held until the next press
/mbcbf/safety_status   mbcbf/SafetyStatus            the active backup kappa(t) (kept in Episode.active)
=====================  ============================  ===================================================

All times are the bag's record times.  The run is resampled to the feature rate on a grid that
starts once odometry, a command and obstacles have all been seen, by zero-order hold; a command
older than ``cmd_timeout`` counts as zero (stale input means stop).  A gap in the odometry longer
than ``max_gap`` splits the bag into several episodes (named ``<bag>#<k>``).
"""
import math
import os
from dataclasses import dataclass
from typing import Dict, List, Sequence

import numpy as np

from ..obstacles import Obstacle
from .config import DatasetConfig, FeatureConfig
from .dataset import NO_LABEL, Episode, labels_from_presses
from .features import N_FEATURES, features


@dataclass(frozen=True)
class BagTopics:
    odom: str = "/mbcbf/odom"
    cmd: str = "/mbcbf/cmd_vel_desired"
    obstacles: str = "/mbcbf/obstacles"
    label: str = "/mbcbf/backup_label"
    status: str = "/mbcbf/safety_status"
    cmd_timeout: float = 0.5  # [s]
    max_gap: float = 1.0  # [s]


def quat_yaw(q) -> float:
    """Yaw of a quaternion with fields x, y, z, w [rad]."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quat_rotate(q, v: np.ndarray) -> np.ndarray:
    """v (3,) rotated by the unit quaternion q (body -> world)."""
    u = np.array([q.x, q.y, q.z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + q.w * v)


def odom_sample(msg):
    """(pose [x, y, z, yaw] (4,), world velocity [xdot, ydot, zdot, yawdot] (4,)) of a nav_msgs/Odometry."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    lin = quat_rotate(q, np.array([msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z]))
    ang = quat_rotate(q, np.array([msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z]))
    return np.array([p.x, p.y, p.z, quat_yaw(q)]), np.array([lin[0], lin[1], lin[2], ang[2]])


def read_series(path: str, topics: BagTopics = BagTopics()) -> Dict[str, list]:
    """Every message of the five topics as (t, value) lists, keyed odom, cmd, obstacles, label, status."""
    import rosbag

    names = {topics.odom: "odom", topics.cmd: "cmd", topics.obstacles: "obstacles", topics.label: "label",
             topics.status: "status"}
    out: Dict[str, list] = {k: [] for k in names.values()}
    try:
        bag = rosbag.Bag(path)
    except Exception as exc:  # rosbag raises ROSBagException, IOError, ...
        raise ValueError(f"cannot open bag {path!r}: {exc}") from exc
    with bag:
        for topic, msg, stamp in bag.read_messages(topics=list(names)):
            t, key = stamp.to_sec(), names[topic]
            if key == "odom":
                out[key].append((t, odom_sample(msg)))
            elif key == "cmd":
                out[key].append((t, np.array([msg.linear.x, msg.angular.z])))
            elif key == "obstacles":
                out[key].append((t, [Obstacle(o.x, o.y, o.vx, o.vy, o.radius) for o in msg.obstacles]))
            elif key == "label":
                out[key].append((t, int(msg.backup)))
            else:
                out[key].append((t, int(msg.active_backup)))
    return out


def _latest(times: np.ndarray, t: float) -> int:
    return int(np.searchsorted(times, t + 1e-9, side="right")) - 1


def episodes_from_series(name: str, s: Dict[str, list], topics: BagTopics = BagTopics(),
                         dataset: DatasetConfig = DatasetConfig(), feat: FeatureConfig = FeatureConfig()
                         ) -> List[Episode]:
    """Resample the series of one bag to the feature rate and compute gamma (see the module docstring)."""
    for key in ("odom", "cmd", "obstacles"):
        if not s[key]:
            raise ValueError(f"bag {name!r} has no messages on the {key} topic "
                             f"({getattr(topics, key)!r}); found: { {k: len(v) for k, v in s.items()} }")
    tt = {k: np.array([t for t, _ in v]) for k, v in s.items()}
    start = max(tt["odom"][0], tt["cmd"][0], tt["obstacles"][0])
    cuts = np.flatnonzero(np.diff(tt["odom"]) > topics.max_gap)
    bounds = [tt["odom"][0]] + [tt["odom"][c + 1] for c in cuts]
    ends = [tt["odom"][c] for c in cuts] + [tt["odom"][-1]]
    episodes = []
    for k, (lo, hi) in enumerate(zip(bounds, ends)):
        lo = max(lo, start)
        if hi - lo < 1.0 / dataset.rate:
            continue
        grid = lo + np.arange(int(math.floor((hi - lo) * dataset.rate + 1e-9)) + 1) / dataset.rate
        gamma = np.empty((len(grid), N_FEATURES))
        active = np.full(len(grid), NO_LABEL, dtype=np.int64)
        for i, t in enumerate(grid):
            pose, vel = s["odom"][_latest(tt["odom"], t)][1]
            j = _latest(tt["cmd"], t)
            u = s["cmd"][j][1] if t - tt["cmd"][j] <= topics.cmd_timeout else np.zeros(2)
            j = _latest(tt["obstacles"], t)
            obs = [o.at(t - tt["obstacles"][j]) for o in s["obstacles"][j][1]]
            gamma[i] = features(pose, vel, u, obs, feat)
            if len(tt["status"]) and tt["status"][0] <= t + 1e-9:
                active[i] = s["status"][_latest(tt["status"], t)][1]
        label = labels_from_presses(grid, tt["label"], [b for _, b in s["label"]])
        ep = Episode(f"{name}#{k}" if len(bounds) > 1 else name, grid, gamma, label)
        ep.active = active
        episodes.append(ep)
    return episodes


def episodes_from_bag(path: str, topics: BagTopics = BagTopics(), dataset: DatasetConfig = DatasetConfig(),
                      feat: FeatureConfig = FeatureConfig()) -> List[Episode]:
    """The episodes of one bag file."""
    name = os.path.splitext(os.path.basename(path))[0]
    return episodes_from_series(name, read_series(path, topics), topics, dataset, feat)


def episodes_from_bags(paths: Sequence[str], **kwargs) -> List[Episode]:
    """The episodes of several bags, in order."""
    out: List[Episode] = []
    for p in paths:
        out.extend(episodes_from_bag(p, **kwargs))
    return out
