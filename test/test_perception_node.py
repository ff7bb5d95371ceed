"""nodes/obstacle_tracker's frame rule without a ROS master: the node's own on_timer / scan code with a
fake tf buffer, fake publishers and a set clock.  An all-NaN laser gives no fresh data: after
sensor_timeout the source is stale, named in a warning, and nothing is published (the filter's obstacle
timeout stops the robot); two lasers, each through its own transform, land in one base frame."""
import importlib.machinery
import importlib.util
import math
import os
import threading

import numpy as np
import pytest

rospy = pytest.importorskip("rospy", reason="the node's code needs rospy (the catkin environment)")
from geometry_msgs.msg import TransformStamped  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402

from mbcbf.perception import Perception, PerceptionConfig  # noqa: E402
from mbcbf.ros import perception as rp  # noqa: E402
from mbcbf.ros.faults import FaultLog  # noqa: E402

NODE = os.path.join(os.path.dirname(__file__), "..", "nodes", "obstacle_tracker")
ANGLES = np.deg2rad(np.arange(-135.0, 135.0, 0.5))


def load_node():
    loader = importlib.machinery.SourceFileLoader("obstacle_tracker_node", NODE)
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


class FakeTf:
    """lookup_transform(target, source, ...) from planar mounts {(target, source): (x, y, yaw)}."""

    def __init__(self, mounts):
        self.mounts = mounts

    def lookup_transform(self, target, source, stamp, timeout):
        x, y, yaw = self.mounts[(target, source)]
        tf = TransformStamped()
        tf.header.frame_id, tf.child_frame_id, tf.header.stamp = target, source, stamp
        tf.transform.translation.x, tf.transform.translation.y = x, y
        tf.transform.rotation.z, tf.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        return tf


class Recorder:
    def __init__(self):
        self.messages = []

    def publish(self, msg):
        self.messages.append(msg)


def make_node(monkeypatch, mounts, clock):
    mod = load_node()
    node = object.__new__(mod.ObstacleTrackerNode)
    node.config = rp.TrackerNodeConfig(scan_topics=[topic for topic, _ in mounts], markers=False)
    node.static, node.warnings = [], []
    node.perception = Perception(PerceptionConfig())
    node.faults = FaultLog(node.warnings.append)
    node.lock, node.latest = threading.Lock(), {}
    node.fresh = {topic: None for topic, _ in mounts}
    node.started = rospy.Time(100.0)
    tfs = {("base_link", f"{topic}_frame"): m for topic, m in mounts}
    tfs[("global", "base_link")] = (0.0, 0.0, 0.0)
    node.tf, node.pub, node.pub_markers = FakeTf(tfs), Recorder(), Recorder()
    monkeypatch.setattr(mod.rospy.Time, "now", lambda: clock[0])
    return node


def scan_msg(topic, t, ranges):
    msg = LaserScan(angle_min=float(ANGLES[0]), angle_increment=float(ANGLES[1] - ANGLES[0]), range_min=0.05,
                    range_max=8.0, ranges=list(ranges))
    msg.header.frame_id, msg.header.stamp = f"{topic}_frame", rospy.Time(t)
    return msg


def post_ranges(x, y, r=0.1):
    """Exact ranges from a laser at its origin to a post (circle) at (x, y) in its frame; inf elsewhere."""
    d = np.column_stack([np.cos(ANGLES), np.sin(ANGLES)])
    b = d @ np.array([x, y])
    disc = b * b - (x * x + y * y - r * r)
    return np.where((disc >= 0) & (b > 0), b - np.sqrt(np.maximum(disc, 0.0)), np.inf)


def frame(node, clock, t, msgs):
    clock[0] = rospy.Time(t)
    for m in msgs:
        node.on_message(m, m.header.frame_id[:-len("_frame")])
    before = len(node.pub.messages)
    node.on_timer(None)
    return node.pub.messages[before:]


def test_all_nan_scan_goes_stale_and_nothing_is_published(monkeypatch):
    clock = [rospy.Time(100.0)]
    node = make_node(monkeypatch, [("scan", (0.0, 0.0, 0.0))], clock)
    nan = np.full(len(ANGLES), np.nan)
    assert frame(node, clock, 100.2, [scan_msg("scan", 100.2, nan)]) == []
    assert any("NaN" in w and "scan" in w for w in node.warnings)
    assert not any("publishing nothing" in w for w in node.warnings)  # not yet older than sensor_timeout
    assert frame(node, clock, 100.7, [scan_msg("scan", 100.7, nan)]) == []
    assert any("no usable data" in w and "scan" in w for w in node.warnings)  # stale, by name
    good = [frame(node, clock, 100.75 + 0.05 * k, [scan_msg("scan", 100.75 + 0.05 * k, post_ranges(2.0, 0.5))])
            for k in range(4)]
    assert all(len(g) == 1 for g in good)  # fresh again: published every frame
    assert any(abs(o.x - 2.0) < 0.1 and abs(o.y - 0.5) < 0.1 for o in good[-1][0].obstacles)


def test_two_lasers_each_through_its_own_transform(monkeypatch):
    """A front laser at x = +0.24 and a rear one at x = -0.24 turned by pi (as obstacle_detector's robot): a
    post 1 m ahead of each lands at x = +1.24 and x = -1.24 in base_link; the rear going blind is stale."""
    clock = [rospy.Time(100.0)]
    node = make_node(monkeypatch, [("front", (0.24, 0.0, 0.0)), ("rear", (-0.24, 0.0, math.pi))], clock)
    out = []
    for k in range(5):
        t = 100.05 + 0.05 * k
        out = frame(node, clock, t, [scan_msg("front", t, post_ranges(1.0, 0.0)),
                                     scan_msg("rear", t, post_ranges(1.0, 0.0))])
        assert len(out) == 1
    xs = sorted(o.x for o in out[0].obstacles)
    assert len(xs) == 2 and xs[0] == pytest.approx(-1.24, abs=0.12) and xs[1] == pytest.approx(1.24, abs=0.12)
    nan = np.full(len(ANGLES), np.nan)
    for k in range(12):  # the rear laser returns nothing usable for 0.6 s
        t = 100.3 + 0.05 * k
        out = frame(node, clock, t, [scan_msg("front", t, post_ranges(1.0, 0.0)), scan_msg("rear", t, nan)])
    assert out == [] and any("no usable data" in w and "rear" in w and "front" not in w.split("from")[-1]
                             for w in node.warnings)
