"""The late-label check (mbcbf.intention.training.dataset.late_labels): a press that comes well after the
motion it labels began, on hand-made episodes and on a small rosbag (through ``bag_windows``)."""
import math

import numpy as np
import pytest

from mbcbf.intention.config import IntentConfig, LabelCheckConfig, load_config
from mbcbf.intention.features import FEATURE_NAMES, N_FEATURES
from mbcbf.intention.training.dataset import Episode, late_labels, motion_class

RATE = 10.0
V = FEATURE_NAMES.index("v_des")


def _episode(v_des, label, name="hand"):
    n = len(v_des)
    gamma = np.zeros((n, N_FEATURES))
    gamma[:, V] = v_des
    return Episode(name, np.arange(n) / RATE, gamma, np.asarray(label, dtype=np.int64))


def test_motion_class_by_hand():
    v = np.array([0.5, 0.5, 0.1, -0.1, -0.5, -0.5])
    np.testing.assert_array_equal(motion_class(v, RATE, LabelCheckConfig(smooth=0.0)), [1, 1, 0, 0, -1, -1])
    # smoothed over 0.3 s = 3 steps (one each side): [0.5, 0.367, 0.167, -0.167, -0.367, -0.5]
    np.testing.assert_array_equal(motion_class(v, RATE, LabelCheckConfig(smooth=0.2)), [1, 1, 1, -1, -1, -1])


def test_late_press_after_reversing_and_after_stopping_is_flagged():
    t = np.arange(100) / RATE
    v = np.where(t < 3.0, 0.5, -0.5)  # forward, then reverses from t = 3 s
    late = np.where(t < 5.0, 0, 2)  # the back-away press comes at t = 5 s: 2 s late
    exact = LabelCheckConfig(smooth=0.0)
    (flag,) = late_labels(_episode(v, late), exact)
    assert (flag.t_press, flag.t_motion, flag.label, flag.previous) == (5.0, 3.0, 2, 0)
    assert flag.lag == pytest.approx(2.0) and "2.00 s after" in str(flag)
    # the default smoothing (0.3 s, centred) moves the motion's start by one step: 1.9 s
    (flag,) = late_labels(_episode(v, late))
    assert flag.lag == pytest.approx(1.9)
    # on time (0.5 s after) or before the motion (the driver presses, then reverses): not flagged
    assert late_labels(_episode(v, np.where(t < 3.5, 0, 2)), exact) == []
    assert late_labels(_episode(v, np.where(t < 2.5, 0, 2)), exact) == []
    # a stop: forward until 4 s, then still; the stop-near press at 6 s is late, at 4.5 s it is not
    v = np.where(t < 4.0, 0.6, 0.0)
    (flag,) = late_labels(_episode(v, np.where(t < 6.0, 0, 1)), exact)
    assert flag.lag == pytest.approx(2.0) and flag.label == 1
    assert late_labels(_episode(v, np.where(t < 4.5, 0, 1)), exact) == []
    # the limit is config: 2.5 s lets the 2 s press pass
    assert late_labels(_episode(v, np.where(t < 6.0, 0, 1)), LabelCheckConfig(smooth=0.0, max_lag=2.5)) == []
    # a first press after driving forward for 3 s is late too (label -1 before it)
    (flag,) = late_labels(_episode(np.full(50, 0.5), np.where(np.arange(50) < 30, -1, 0)), exact)
    assert flag.previous == -1 and flag.lag == pytest.approx(3.0)


def test_config_section():
    cfg = load_config()
    assert isinstance(cfg, IntentConfig) and cfg.label_check == LabelCheckConfig()
    with pytest.raises(ValueError, match="motion"):
        LabelCheckConfig(motion=("forward", "sideways"))


rosbag = pytest.importorskip("rosbag")
genpy = pytest.importorskip("genpy")
from geometry_msgs.msg import Twist  # noqa: E402
from mbcbf.msg import BackupLabel, ObstacleArray  # noqa: E402
from mbcbf.msg import Obstacle as ObstacleMsg  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402


def test_bag_windows_report_a_late_press(tmp_path):
    """A bag: forward at 0.5 m/s for 2 s, then reverses; the back-away press comes at 4 s (2 s late)."""
    from mbcbf.intention.training.pipeline import bag_windows

    path, t0 = tmp_path / "late.bag", 100.0
    stamp = lambda t: genpy.Time.from_sec(t0 + t)  # noqa: E731
    v = lambda t: 0.5 if t < 2.0 else -0.5  # noqa: E731
    with rosbag.Bag(str(path), "w") as bag:
        x = 0.0
        for t in np.arange(0.0, 6.0, 0.02):
            m = Odometry()
            m.header.stamp = stamp(t)
            m.pose.pose.position.x, m.pose.pose.orientation.w = x, 1.0
            m.twist.twist.linear.x = v(t)
            bag.write("/mbcbf/odom", m, stamp(t))
            x += v(t) * 0.02
            cmd = Twist()
            cmd.linear.x = v(t)
            bag.write("/mbcbf/cmd_vel_desired", cmd, stamp(t + 0.01))
        arr = ObstacleArray()
        arr.header.stamp = stamp(0.0)
        arr.obstacles = [ObstacleMsg(x=5.0, y=0.0, vx=0.0, vy=0.0, radius=0.5)]
        bag.write("/mbcbf/obstacles", arr, stamp(0.0))
        for t, b in ((0.1, 0), (4.0, 2)):
            lab = BackupLabel(backup=b, source="test")
            lab.header.stamp = stamp(t)
            bag.write("/mbcbf/backup_label", lab, stamp(t))
    ws = bag_windows([str(path)], load_config())
    (text,) = ws.info["late_labels"]
    assert "label 0 -> 2" in text
    lag = float(text.split(", ")[1].split(" s after")[0])
    assert math.isclose(lag, 2.0, abs_tol=0.25)
