"""The rosbag converter on a small bag written here with rosbag's Python API (mbcbf.intention.training.bags)."""
import math

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")
genpy = pytest.importorskip("genpy")
from geometry_msgs.msg import Twist  # noqa: E402
from mbcbf.msg import BackupLabel, ObstacleArray, SafetyStatus  # noqa: E402
from mbcbf.msg import Obstacle as ObstacleMsg  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402

from mbcbf import Obstacle  # noqa: E402
from mbcbf.intention.config import DatasetConfig, FeatureConfig  # noqa: E402
from mbcbf.intention.features import features  # noqa: E402
from mbcbf.intention.training.bags import BagTopics, episodes_from_bag  # noqa: E402

T0 = 100.0
YAW = math.pi / 2  # the robot heads along +y


def _pose(t):
    return np.array([1.0, 0.5 * t, 0.2, YAW])


def _odom(t):
    m = Odometry()
    m.header.stamp = genpy.Time.from_sec(T0 + t)
    x, y, z, yaw = _pose(t)
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = x, y, z
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    m.twist.twist.linear.x = 0.5  # body frame: forward
    m.twist.twist.angular.z = 0.1
    return m


def _write(path, odom_times, topics=BagTopics()):
    with rosbag.Bag(str(path), "w") as bag:
        stamp = lambda t: genpy.Time.from_sec(T0 + t)  # noqa: E731
        for t in odom_times:
            bag.write(topics.odom, _odom(t), stamp(t))
        for t in np.arange(0.01, odom_times[-1], 0.04):
            cmd = Twist()
            cmd.linear.x, cmd.angular.z = 0.5, 0.1
            bag.write(topics.cmd, cmd, stamp(t))
        for t in (0.0, 1.0):
            arr = ObstacleArray()
            arr.header.stamp = stamp(t)
            arr.obstacles = [ObstacleMsg(x=3.0, y=0.0, vx=0.0, vy=0.2, radius=0.5)]
            bag.write(topics.obstacles, arr, stamp(t))
        for t, b in ((0.5, 1), (1.5, 2)):
            lab = BackupLabel(backup=b, source="test")
            lab.header.stamp = stamp(t)
            bag.write(topics.label, lab, stamp(t))
        for t in np.arange(0.0, odom_times[-1], 0.1):
            st = SafetyStatus(active_backup=1)
            bag.write(topics.status, st, stamp(t))


def test_bag_to_episode(tmp_path):
    path = tmp_path / "run.bag"
    _write(path, np.arange(0.0, 2.0, 0.02))
    (ep,) = episodes_from_bag(str(path), dataset=DatasetConfig(rate=20.0))
    assert ep.name == "run"
    # feature steps: the first odometry at or after each 0.05 s grid point (the grid starts at the first
    # odometry, t = 0); t = 0 itself is dropped because no command has been seen yet (the first at 0.01 s)
    due = sorted({round(math.ceil(round(0.05 * n / 0.02, 6)) * 0.02, 6) for n in range(40)} - {0.0})
    due = [t for t in due if t <= 1.98 + 1e-9]
    np.testing.assert_allclose(ep.t - T0, due, atol=1e-6)
    for k in (0, 10, len(due) - 1):
        t_rel = ep.t[k] - T0
        obs_t0 = 1.0 if t_rel >= 1.0 - 1e-9 else 0.0
        obstacle = Obstacle(3.0, 0.0, 0.0, 0.2, 0.5).at(t_rel - obs_t0)
        # world velocity = the body twist rotated by the heading +y: (0, 0.5), yaw rate 0.1
        expected = features(_pose(t_rel), [0.0, 0.5, 0.0, 0.1], [0.5, 0.1], [obstacle], FeatureConfig())
        np.testing.assert_allclose(ep.gamma[k], expected, atol=1e-6)
    # labels: none before the first press, then held
    t = ep.t - T0
    np.testing.assert_array_equal(ep.label, np.where(t < 0.5, -1, np.where(t < 1.5, 1, 2)))
    assert set(ep.active.tolist()) == {1}


def test_stale_command_counts_as_zero(tmp_path):
    path = tmp_path / "stale.bag"
    with rosbag.Bag(str(path), "w") as bag:
        stamp = lambda t: genpy.Time.from_sec(T0 + t)  # noqa: E731
        cmd = Twist()
        cmd.linear.x = 0.5
        bag.write("/mbcbf/cmd_vel_desired", cmd, stamp(0.0))  # then the driver goes silent
        arr = ObstacleArray(obstacles=[ObstacleMsg(x=3.0, y=0.0, vx=0.0, vy=0.0, radius=0.5)])
        bag.write("/mbcbf/obstacles", arr, stamp(0.0))
        for t in np.arange(0.0, 1.5, 0.02):
            bag.write("/mbcbf/odom", _odom(t), stamp(t))
    (ep,) = episodes_from_bag(str(path))
    t = ep.t - T0
    np.testing.assert_array_equal(ep.gamma[:, 8], np.where(t <= 0.5 + 1e-9, 0.5, 0.0))


def test_gap_splits_episodes_and_missing_topic(tmp_path):
    path = tmp_path / "gap.bag"
    _write(path, np.concatenate([np.arange(0.0, 1.0, 0.02), np.arange(3.0, 4.0, 0.02)]))
    eps = episodes_from_bag(str(path))
    assert [e.name for e in eps] == ["gap#0", "gap#1"]
    assert eps[1].t[0] == pytest.approx(T0 + 3.0)
    with pytest.raises(ValueError, match="no messages on the odom topic"):
        episodes_from_bag(str(path), topics=BagTopics(odom="/other/odom"))
    bad = tmp_path / "bad.bag"
    bad.write_bytes(b"not a bag")
    with pytest.raises(ValueError, match="cannot open bag"):
        episodes_from_bag(str(bad))


def test_obstacle_sources_in_a_bag_are_merged_as_the_filter_merges_them(tmp_path):
    """The map's cone (sent once) and a tracker's person (then an empty array): h is that of their union; the
    tracker's empty array removes only its own person, never the map's cone (issue 20).  rosbag record keeps
    a connection per publisher; rosbag's Python writer only one per topic, so the read is checked on one
    source and the replay on events of two."""
    from mbcbf.intention.training.bags import episodes_from_events, read_events

    path = tmp_path / "sources.bag"
    stamp = lambda t: genpy.Time.from_sec(T0 + t)  # noqa: E731
    header = {"topic": "/mbcbf/obstacles", "type": ObstacleArray._type, "md5sum": ObstacleArray._md5sum,
              "message_definition": ObstacleArray._full_text, "callerid": "/static_obstacles"}
    with rosbag.Bag(str(path), "w") as bag:
        cmd = Twist()
        cmd.linear.x = 0.5
        for t in np.arange(0.0, 2.0, 0.04):
            bag.write("/mbcbf/cmd_vel_desired", cmd, stamp(t))
        cone = ObstacleArray(obstacles=[ObstacleMsg(x=9.0, y=0.0, vx=0.0, vy=0.0, radius=0.5)])
        bag.write("/mbcbf/obstacles", cone, stamp(0.0), connection_header=header)
        for t in np.arange(0.0, 2.0, 0.02):
            bag.write("/mbcbf/odom", _odom(t), stamp(t))
    events, rejected = read_events(str(path))
    obstacle_events = [e for e in events if e[1] == "obstacles"]
    assert rejected == 0 and [(t, v[0]) for t, _, v in obstacle_events] == [(T0, "/static_obstacles")]
    near = [Obstacle(1.0, 1.0, radius=0.5)]
    events += [(T0, "obstacles", ("/obstacle_tracker", near)), (T0 + 1.0, "obstacles", ("/obstacle_tracker", []))]
    events.sort(key=lambda e: (e[0], e[1] == "odom"))
    (ep,) = episodes_from_events("sources", events, dataset=DatasetConfig(rate=20.0))
    t = ep.t - T0
    for k in range(len(t)):
        x, y = _pose(t[k])[:2]
        h_cone = math.hypot(x - 9.0, y) - 0.5
        h_near = math.hypot(x - 1.0, y - 1.0) - 0.5
        want = min(h_cone, h_near) if t[k] < 1.0 - 1e-9 else h_cone
        assert ep.gamma[k, 10] == pytest.approx(min(want, FeatureConfig().h_clip), abs=1e-9), t[k]
    assert (t < 1.0).any() and (t > 1.0).any() and (ep.gamma[:, 10] < FeatureConfig().h_clip).any()
