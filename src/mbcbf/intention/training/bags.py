"""Episodes from rosbags recorded on the robot (Debian's python3-rosbag; no rospy node needed).

Topics (``BagTopics``, configurable; defaults as recorded by launch/collect.launch):

=====================  ============================  ===================================================
/mbcbf/odom            nav_msgs/Odometry             pose [x, y, z, yaw]; twist in the child (body) frame,
                                                     rotated by the orientation into the world frame
/mbcbf/cmd_vel_desired geometry_msgs/Twist           the driver's u_des = [linear.x, angular.z]
/mbcbf/obstacles       mbcbf/ObstacleArray           each publisher's latest array (callerid), their union, each
                                                     moved on at its velocity from its own time (the filter's)
/mbcbf/backup_label    mbcbf/BackupLabel             button presses: the label is held until the next press
/mbcbf/safety_status   mbcbf/SafetyStatus            the active backup kappa(t) (kept in Episode.active)
=====================  ============================  ===================================================

All times are the bag's record times.  The bag is replayed, message by message in record order
(odometry last among messages of the same time), through mbcbf.intention.runtime.FeatureStream,
exactly as nodes/intention_node receives them: gamma_t is computed on the feature-rate grid at the
odometry messages, with the latest command (one older than ``cmd_timeout`` counts as zero: stale
input means stop) and the latest obstacles moved on to the odometry's time.  Steps before a
command and obstacles have both been seen are dropped.  A gap in the odometry longer than
``max_gap`` splits the bag into several episodes (named ``<bag>#<k>``).  The odometry twist is
rotated into the world by runtime.odometry_msg_inputs (mbcbf.geometry.rotate_by_quaternion), the
node's own conversion, with ``BagTopics.base`` (config/robot.yaml's base_in_imu, the filter's) applied;
a message it rejects is skipped and counted in a warning.

A recorder killed mid-run (SIGKILL, power loss) leaves a bag without its index (``<name>.bag.active``
while ``rosbag record`` runs): it cannot be read until ``rosbag reindex`` rebuilds the index from
the chunks on disk, which recovers every message up to the last chunk written.  Such a bag is
refused with the exact command to run (:func:`reindex_hint`); nothing is changed behind the user's back.
"""
import os
import shlex
import warnings
from dataclasses import dataclass
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from ...obstacles import Obstacle
from ...ros.frames import IDENTITY, BaseInImu
from ...ros.safety import ObstacleSources
from ..config import DatasetConfig, FeatureConfig
from ..features import N_FEATURES
from ..runtime import FeatureStream, odometry_msg_inputs
from .dataset import NO_LABEL, Episode, labels_from_presses

Event = Tuple[float, str, Any]  # (record time [s], "odom" | "cmd" | "obstacles" | "label" | "status", value);
# an obstacles value is (callerid, [Obstacle]) (a bare list: one unnamed source)


@dataclass(frozen=True)
class BagTopics:
    odom: str = "/mbcbf/odom"
    cmd: str = "/mbcbf/cmd_vel_desired"
    obstacles: str = "/mbcbf/obstacles"
    label: str = "/mbcbf/backup_label"
    status: str = "/mbcbf/safety_status"
    cmd_timeout: float = 0.5  # [s]
    max_gap: float = 1.0  # [s]
    base: BaseInImu = IDENTITY  # base_link in the odometry's child frame (config/robot.yaml base_in_imu)


def reindex_hint(path: str) -> str:
    """What to run to make the unindexed bag ``path`` readable (a recorder killed before it closed it)."""
    q = shlex.quote(path)
    if path.endswith(".bag.active"):
        done = shlex.quote(path[:-len(".active")])
        return (f"bag {path!r} has no index: its recorder was killed before closing it.  Recover the messages up "
                f"to its last chunk with:  rosbag reindex {q} && mv {q} {done}   then pass {done}")
    return (f"bag {path!r} has no index: its recorder was killed before closing it.  Recover the messages up to "
            f"its last chunk with:  rosbag reindex {q}   (the original is kept as "
            f"{shlex.quote(os.path.splitext(path)[0] + '.orig.bag')}), then pass {q} again")


def _value(key: str, msg, topics: BagTopics):
    if key == "odom":
        return odometry_msg_inputs(msg, topics.base)
    if key == "cmd":
        u = np.array([msg.linear.x, msg.angular.z], dtype=float)
        if not np.all(np.isfinite(u)):
            raise ValueError(f"command has NaN/inf: {u.tolist()}")
        return u
    if key == "obstacles":
        vals = [(o.x, o.y, o.vx, o.vy, o.radius) for o in msg.obstacles]
        if not np.all(np.isfinite(np.array(vals, dtype=float))):
            raise ValueError("obstacles have NaN/inf")
        return [Obstacle(*v) for v in vals]  # (segments: the features read discs only, as at run time)
    return int(msg.backup) if key == "label" else int(msg.active_backup)


def read_events(path: str, topics: BagTopics = BagTopics()) -> Tuple[List[Event], int]:
    """The bag's messages on the five topics as events in replay order, and the number of rejected messages."""
    import rosbag

    names = {topics.odom: "odom", topics.cmd: "cmd", topics.obstacles: "obstacles", topics.label: "label",
             topics.status: "status"}
    events: List[Event] = []
    rejected = 0
    try:
        bag = rosbag.Bag(path)
    except rosbag.ROSBagUnindexedException as exc:
        raise ValueError(reindex_hint(path)) from exc
    except Exception as exc:  # rosbag raises ROSBagException, IOError, ...
        raise ValueError(f"cannot open bag {path!r}: {exc}") from exc
    with bag:
        for topic, msg, stamp, header in bag.read_messages(topics=list(names), return_connection_header=True):
            try:
                value = _value(names[topic], msg, topics)
            except ValueError:
                rejected += 1
                continue
            if names[topic] == "obstacles":  # per source (the recorder keeps a connection per publisher)
                source = (header or {}).get("callerid", b"")
                value = (source.decode() if isinstance(source, bytes) else str(source), value)
            events.append((stamp.to_sec(), names[topic], value))
    events.sort(key=lambda e: (e[0], e[1] == "odom"))  # stable: bag order within a time, odometry last
    return events, rejected


def episodes_from_events(name: str, events: Sequence[Event], topics: BagTopics = BagTopics(),
                         dataset: DatasetConfig = DatasetConfig(), feat: FeatureConfig = FeatureConfig()
                         ) -> List[Episode]:
    """Replay one bag's events through a FeatureStream (see the module docstring)."""
    counts: Dict[str, int] = {k: 0 for k in ("odom", "cmd", "obstacles", "label", "status")}
    for _, key, _ in events:
        counts[key] += 1
    for key in ("odom", "cmd", "obstacles"):
        if not counts[key]:
            raise ValueError(f"bag {name!r} has no messages on the {key} topic ({getattr(topics, key)!r}); "
                             f"found: {counts}")
    stream = FeatureStream(feat, dataset.rate, topics.cmd_timeout)
    sources = ObstacleSources()  # every publisher in the bag, each its own source (the union is what the filter used)
    segments: List[List[Tuple[float, np.ndarray, int]]] = [[]]
    press_t, press_b = [], []
    active, last_odom = NO_LABEL, None
    for t, key, value in events:
        if key == "cmd":
            stream.command(t, value)
        elif key == "obstacles":
            source, obstacles = value if isinstance(value, tuple) else ("", value)
            sources.update(obstacles, t, t, source)
            stream.obstacles(t, sources.at(t))
        elif key == "label":
            press_t.append(t)
            press_b.append(value)
        elif key == "status":
            active = value
        else:
            if last_odom is not None and t - last_odom > topics.max_gap and segments[-1]:
                segments.append([])
            last_odom = t
            gamma = stream.odometry(t, *value)
            if gamma is not None and stream.ready:
                segments[-1].append((t, gamma, active))
    segments = [s for s in segments if len(s) >= 2]
    episodes = []
    for k, seg in enumerate(segments):
        grid = np.array([t for t, _, _ in seg])
        ep = Episode(f"{name}#{k}" if len(segments) > 1 else name, grid,
                     np.array([g for _, g, _ in seg]).reshape(-1, N_FEATURES),
                     labels_from_presses(grid, press_t, press_b))
        ep.active = np.array([a for _, _, a in seg], dtype=np.int64)
        episodes.append(ep)
    return episodes


def episodes_from_bag(path: str, topics: BagTopics = BagTopics(), dataset: DatasetConfig = DatasetConfig(),
                      feat: FeatureConfig = FeatureConfig()) -> List[Episode]:
    """The episodes of one bag file."""
    name = os.path.splitext(os.path.basename(path))[0]
    events, rejected = read_events(path, topics)
    if rejected:
        warnings.warn(f"bag {path!r}: skipped {rejected} messages with NaN/inf or no orientation", stacklevel=2)
    return episodes_from_events(name, events, topics, dataset, feat)


def episodes_from_bags(paths: Sequence[str], **kwargs) -> List[Episode]:
    """The episodes of several bags, in order."""
    out: List[Episode] = []
    for p in paths:
        out.extend(episodes_from_bag(p, **kwargs))
    return out
