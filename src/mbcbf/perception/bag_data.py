"""The real laser bags in ../shared/data/real (third-party, never copied here): what each holds, how to read it.

Each bag: its laser topics with their mounts in the base frame (the transforms each README.txt says to
supply), the base pose (motion capture for the datmo cars; none for the robots that stand still), the
target's motion capture, and the windows in which robot and world stand still.  Frames are batched as
nodes/obstacle_tracker batches them (:func:`frames`).
"""
import math
import os
from dataclasses import dataclass
from typing import Dict, List, Tuple

import numpy as np

from ..geometry import yaw_from_quaternion

# ../shared/data/real beside the repository (the real file's location: catkin links src/ into its workspace);
# MBCBF_REAL_DATA overrides it
DATA = os.environ.get("MBCBF_REAL_DATA") or os.path.normpath(os.path.join(
    os.path.dirname(os.path.realpath(__file__)), "..", "..", "..", "..", "shared", "data", "real"))


@dataclass(frozen=True)
class Laser:
    """A laser topic and its mount in the base frame (x, y, z [m], yaw [rad]), as the README's static tf."""

    topic: str
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0

    def rotation(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class BagSpec:
    name: str  # folder under the data directory
    file: str
    lasers: Tuple[Laser, ...]
    base_pose_topic: str = ""  # PoseStamped of the base in the fixed frame; "" = the base stands at the origin
    target_topic: str = ""  # PoseStamped of a moving target (motion capture)
    still: Tuple[Tuple[float, float], ...] = ()  # windows [s from the bag's first scan]: robot and world still


BAGS: Dict[str, BagSpec] = {
    "datmo_overtakes": BagSpec("datmo_overtakes", "overtakes.bag", (Laser("/scan", x=-0.12),), "/ego_pose",
                               "/red_pose"),
    "datmo_parallel": BagSpec("datmo_parallel", "parallel.bag", (Laser("/scan", x=-0.12),), "/ego_pose",
                              "/red_pose"),
    "leg_tracker_demo_stationary_simple": BagSpec(
        "leg_tracker_demo_stationary_simple", "demo_stationary_simple_environment.bag", (Laser("/scan"),),
        # a person enters from about 5.7 s: beams 187-201 differ by > 0.15 m from the first 20 scans' median from
        # 5.7 s (10-17 beams by 6.3 s), and a track walks 0.7 m at 0.7-1.0 m/s from 6.3 s (until 2026-12-25 the
        # window was 0-7 s, which counted that person as still-window motion: 0.113 moving tracks a frame, all
        # of them after 6 s)
        still=((0.0, 5.5),)),
    "obstacle_detector_scans_demo": BagSpec(
        "obstacle_detector_scans_demo", "scans_demo.bag",
        (Laser("/front_scan", 0.23565, -0.0005, 0.06795, 0.0),
         Laser("/rear_scan", -0.23832, 0.00542, 0.09888, 3.141592)),
        # the person passes the front laser at 10-16 s; a second one passes 0.5 m behind the rear laser at
        # 6.5-9 s, and one walks 1-2.5 m behind it at 16.5-23.5 s (the rear laser sees motion again after)
        still=((0.0, 6.0),)),
}


def bag_path(spec: BagSpec, data: str = DATA) -> str:
    return os.path.join(data, spec.name, spec.file)


def available(data: str = DATA) -> List[str]:
    return [name for name, spec in BAGS.items() if os.path.exists(bag_path(spec, data))]


def _poses(bag, topic: str):
    t, xyyaw = [], []
    for _, m, _ in bag.read_messages(topics=[topic]):
        p, q = m.pose.position, m.pose.orientation
        t.append(m.header.stamp.to_sec())
        xyyaw.append((p.x, p.y, yaw_from_quaternion(q)))
    order = np.argsort(t)
    poses = np.asarray(xyyaw)[order]
    poses[:, 2] = np.unwrap(poses[:, 2])
    return np.asarray(t)[order], poses


def interp_pose(ts: np.ndarray, poses: np.ndarray, t: float) -> np.ndarray:
    """Pose at t from poses (n, 3) with an unwrapped yaw (as :func:`_poses` returns them)."""
    x = np.interp(t, ts, poses[:, 0])
    y = np.interp(t, ts, poses[:, 1])
    yaw = np.interp(t, ts, poses[:, 2])
    return np.array([x, y, (yaw + math.pi) % (2 * math.pi) - math.pi])


def read(spec: BagSpec, data: str = DATA):
    """Scans [(stamp, topic, msg)] in stamp order, base poses and target poses ((t, (n, 3)) or None)."""
    import rosbag

    with rosbag.Bag(bag_path(spec, data)) as bag:
        topics = [las.topic for las in spec.lasers]
        scans = sorted(((m.header.stamp.to_sec(), topic, m) for topic, m, _ in bag.read_messages(topics=topics)),
                       key=lambda s: s[0])
        base = _poses(bag, spec.base_pose_topic) if spec.base_pose_topic else None
        target = _poses(bag, spec.target_topic) if spec.target_topic else None
    return scans, base, target


def frames(scans, rate: float):
    """Batches of scans as the node's timer takes them: those stamped in each 1/rate interval."""
    if not scans:
        return [], 0.0
    t0, out, cur, edge = scans[0][0], [], [], scans[0][0] + 1.0 / rate
    for s in scans:
        while s[0] >= edge:
            if cur:
                out.append(cur)
                cur = []
            edge += 1.0 / rate
        cur.append(s)
    if cur:
        out.append(cur)
    return out, t0
