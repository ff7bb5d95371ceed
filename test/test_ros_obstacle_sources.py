"""Obstacle sources, fault kinds and the one robot pose (issue 20), without a ROS master.

- mbcbf.ros.safety.ObstacleSources: the latest array per publisher, their union, a stranger refused by
  name, an empty array is not staleness, a silent source stops the filter, naming it;
- mbcbf.ros.faults.report_dropped: each kind of input fault is named at once;
- mbcbf.ros.frames.base_odometry: with a lever arm and a tilted IMU, the filter's state and the
  intention node's features equal those of the true base (computed here from the rigid-body motion).
"""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor
from mbcbf.obstacles import Segment, pack
from mbcbf.reasons import StopReason
from mbcbf.ros.bridge import Refused
from mbcbf.ros.faults import FaultLog, report_dropped
from mbcbf.ros.inputs import BAD_QUATERNION, BAD_RADIUS, NAN, OUT_OF_RANGE, InputLimits, fault_kind
from mbcbf.ros.safety import LoopConfig, ObstacleSources, SafetyLoop

CONE = Obstacle(3.0, 0.0, radius=0.6)
MAP, TRACKER = "/static_obstacles", "/obstacle_tracker"


@pytest.fixture(scope="module")
def filt():
    return BackupFilter(FilterConfig())


def loop(filt, **kw):
    kw = {"apply_static_obstacles": False, "obstacles_timeout": 0.5, **kw}
    return SafetyLoop(Supervisor(filt), LoopConfig(**kw), [CONE])


def drive(lp, t):
    lp.on_odom([0.0, 0.0, 0.0], t, t)
    lp.on_desired([1.0, 0.0], t)
    return lp.step(t)


# ------------------------------------------------------------------ sources
def test_a_stranger_is_refused_by_name_and_changes_nothing(filt):
    lp = loop(filt)
    lp.on_obstacles([CONE], 10.0, 10.0, MAP)
    for rogue in ([], [Obstacle(0.5 + 0.01 * i, 0.0, radius=0.3) for i in range(500)]):
        with pytest.raises(Refused, match="'/rogue'.*obstacle_sources"):
            lp.on_obstacles(rogue, 10.0, 10.0, "/rogue")
    assert lp.obstacles.at(10.0) == [CONE]
    with pytest.raises(Refused, match="unknown publisher"):
        lp.on_obstacles([], 10.0, 10.0, "")  # a message without a callerid is no source
    out = drive(lp, 10.1)
    assert out.stop_reason is StopReason.NONE and out.h == pytest.approx(2.4)


def test_two_sources_are_merged_and_one_cannot_remove_the_other(filt):
    lp = loop(filt)
    person = Obstacle(5.0, 1.0, vx=-1.0, radius=0.4)
    wall = Segment(-1.0, 2.0, 6.0, 2.0, 0.3)
    lp.on_obstacles([CONE, wall], 10.0, 10.0, MAP)
    lp.on_obstacles([person], 10.2, 10.2, TRACKER)
    assert lp.obstacles.at(10.7) == [person.at(0.5), CONE, wall]  # each moved from its own stamp
    lp.on_obstacles([], 10.4, 10.4, TRACKER)  # the tracker sees nothing now: the map stays
    assert lp.obstacles.at(10.5) == [CONE, wall]
    lp.on_obstacles([person], 10.45, 10.45, TRACKER)
    lp.on_obstacles([], 10.5, 10.5, MAP)  # a map without obstacles leaves the tracker's
    assert lp.obstacles.at(10.45) == [person]


def test_an_empty_array_is_not_staleness_but_silence_is(filt):
    lp = loop(filt)
    assert drive(lp, 10.0).stop_text == f"{StopReason.STALE_OBSTACLES}: no array yet from any of {MAP}, {TRACKER}"
    lp.on_obstacles([CONE], 10.0, 10.0, MAP)
    lp.on_obstacles([], 10.0, 10.0, TRACKER)
    assert drive(lp, 10.3).stop_reason is StopReason.NONE
    lp.on_obstacles([CONE], 10.4, 10.4, MAP)  # the map goes on; the tracker falls silent after 10.0
    out = drive(lp, 10.6)
    assert out.stop_text == f"{StopReason.STALE_OBSTACLES}: {TRACKER} silent for more than 0.5 s"
    assert np.array_equal(out.u, [0.0, 0.0])
    lp.on_obstacles([], 10.65, 10.65, TRACKER)  # it speaks again (nothing seen): the filter drives on
    assert drive(lp, 10.7).stop_reason is StopReason.NONE


def test_a_required_source_must_speak_before_the_robot_moves(filt):
    lp = loop(filt, required_obstacle_sources=[TRACKER])
    lp.on_obstacles([CONE], 10.0, 10.0, MAP)
    assert drive(lp, 10.1).stop_text == f"{StopReason.STALE_OBSTACLES}: no array yet from {TRACKER}"
    lp.on_obstacles([], 10.1, 10.1, TRACKER)
    assert drive(lp, 10.2).stop_reason is StopReason.NONE


def test_any_source_and_timeout_off():
    src = ObstacleSources([CONE], ("*",), 0.0)
    src.update([Obstacle(1.0, 1.0)], 0.0, 0.0, "/anyone")
    assert src.stale(100.0) == "" and len(src.at(1.0)) == 2


@pytest.mark.parametrize("kw, match", [
    ({"obstacle_sources": []}, "non-empty list"),
    ({"obstacle_sources": "/static_obstacles"}, "list of node names"),
    ({"required_obstacle_sources": ["/tracker"]}, "not in obstacle_sources"),
    ({"required_obstacle_sources": ["*"]}, "'\\*' is not one"),
])
def test_bad_source_lists_fail_naming_the_key(kw, match):
    with pytest.raises(ValueError, match=match):
        LoopConfig(**kw)


# ------------------------------------------------------------------ fault kinds
def test_each_kind_of_fault_is_named_at_once():
    conv = pytest.importorskip("mbcbf.ros.conversions")
    from mbcbf.msg import Obstacle as ObstacleMsg
    from mbcbf.msg import ObstacleArray
    from nav_msgs.msg import Odometry

    lines, now = [], [0.0]
    faults = FaultLog(lines.append, every=10.0, clock=lambda: now[0])

    def drop(msg, decode):
        try:
            decode(msg)
        except ValueError as exc:
            report_dropped(faults, "safety_filter", type(msg).__name__, exc, "/x")
            return fault_kind(exc)
        raise AssertionError("not dropped")

    def array(*o):
        return ObstacleArray(obstacles=[ObstacleMsg(*o)])

    def decode(m):
        return conv.obstacles_from_msg(m, InputLimits())

    assert drop(array(math.nan, 0.0, 0.0, 0.0, 0.5), decode) == NAN
    assert drop(array(math.nan, 0.0, 0.0, 0.0, 0.5), decode) == NAN  # a repeat: counted, not logged
    assert drop(array(1.0, 0.0, 0.0, 0.0, -0.5), decode) == BAD_RADIUS  # a new kind on the same topic
    assert drop(array(1e308, 0.0, 0.0, 0.0, 0.5), decode) == OUT_OF_RANGE
    odom = Odometry()  # all zero: the quaternion has no orientation
    assert drop(odom, conv.state_from_odom) == BAD_QUATERNION
    assert len(lines) == 4, lines
    assert [k in line for k, line in zip((NAN, BAD_RADIUS, OUT_OF_RANGE, BAD_QUATERNION), lines)] == [True] * 4
    now[0] = 10.5
    drop(array(math.nan, 0.0, 0.0, 0.0, 0.5), decode)
    assert len(lines) == 5 and "(1 more since the last report)" in lines[-1]
    for t in (11.0, 12.0, 13.0):  # NaN repeats, then stops: its count comes with the flush 10 s after its line
        now[0] = t
        drop(array(math.nan, 0.0, 0.0, 0.0, 0.5), decode)
    now[0] = 20.0
    assert faults.flush() == 0 and len(lines) == 5  # 9.5 s after the line: not yet
    now[0] = 21.0
    assert faults.flush() == 1 and "(3 more in the last 10 s)" in lines[-1] and NAN in lines[-1]
    now[0] = 40.0
    assert faults.flush() == 0 and len(lines) == 6  # nothing repeated since: nothing to say


# ------------------------------------------------------------------ one robot pose
def test_intention_features_equal_those_of_the_filters_state_with_a_lever_arm_and_a_tilted_imu():
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    conv = pytest.importorskip("mbcbf.ros.conversions")
    from nav_msgs.msg import Odometry

    from mbcbf.intention.config import FeatureConfig
    from mbcbf.intention.features import features
    from mbcbf.intention.runtime import odometry_msg_inputs, sim_odometry
    from mbcbf.ros.frames import BaseInImu

    t_base = np.array([0.32, -0.11, -0.25])  # base_link in the IMU frame [m]
    r_base = Rotation.from_euler("xyz", [0.12, -0.2, 0.4])  # the IMU is mounted tilted and turned
    base = BaseInImu(xyz=list(t_base), quaternion=list(r_base.as_quat()))
    obstacles = [CONE, Obstacle(4.0, 2.0, vx=-0.3, radius=0.5)]
    cfg = FeatureConfig()
    checked = 0
    for x, y, theta, v, w in [(0.0, 0.0, 0.0, 0.8, 0.0), (1.5, -0.4, 0.6, 0.5, -1.2), (2.0, 1.0, -2.9, -0.4, 0.9)]:
        R_base = Rotation.from_euler("z", theta)
        R_imu = R_base * r_base.inv()  # T_world_imu = T_world_base inv(T_imu_base)
        p_imu = np.array([x, y, 0.0]) - R_imu.apply(t_base)
        omega = np.array([0.0, 0.0, w])
        v_imu = np.array([v * math.cos(theta), v * math.sin(theta), 0.0]) + np.cross(omega, p_imu - [x, y, 0.0])
        msg = Odometry()
        p, q, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
        p.x, p.y, p.z = p_imu
        q.x, q.y, q.z, q.w = R_imu.as_quat()
        tw.linear.x, tw.linear.y, tw.linear.z = R_imu.inv().apply(v_imu)  # the twist in the IMU frame
        tw.angular.x, tw.angular.y, tw.angular.z = R_imu.inv().apply(omega)
        msg.header.stamp.secs = 1
        state, _ = conv.state_from_odom(msg, base)  # the filter's state
        np.testing.assert_allclose(state, [x, y, theta], atol=1e-12)
        node = features(*odometry_msg_inputs(msg, base), [v, w], obstacles, cfg)  # the intention node's
        np.testing.assert_allclose(node, features(*sim_odometry(state, [v, w]), [v, w], obstacles, cfg), atol=1e-9)
        unapplied = features(*odometry_msg_inputs(msg), [v, w], obstacles, cfg)  # the bug: the IMU's own pose
        assert np.max(np.abs(unapplied - node)) > 0.05
        checked += 1
    assert checked == 3


# ------------------------------------------------------------------ the vectorized decoders
def _array(n_discs=500, n_segments=3, seed=1):
    from mbcbf.msg import Obstacle as ObstacleMsg
    from mbcbf.msg import ObstacleArray
    from mbcbf.msg import Segment as SegmentMsg

    rng = np.random.default_rng(seed)
    msg = ObstacleArray(
        obstacles=[ObstacleMsg(*rng.uniform(-20, 20, 2), *rng.uniform(-1, 1, 2), rng.uniform(0.1, 1.0))
                   for _ in range(n_discs)],
        segments=[SegmentMsg(*rng.uniform(-20, 20, 4), 0.2) for _ in range(n_segments)])
    msg.header.frame_id, msg.header.stamp.secs, msg.header.stamp.nsecs = "global", 12, 345678901
    return msg


def _bytes(msg):
    import io

    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


def test_decoders_equal_the_checked_construction_one_by_one():
    conv = pytest.importorskip("mbcbf.ros.conversions")
    msg = _array()
    ref = [Obstacle(o.x, o.y, o.vx, o.vy, o.radius) for o in msg.obstacles] + \
        [Segment(s.x1, s.y1, s.x2, s.y2, s.margin) for s in msg.segments]  # the dataclasses' own checks
    obs, stamp = conv.obstacles_from_msg(msg)
    assert obs == ref and hash(tuple(obs)) == hash(tuple(ref)) and stamp == msg.header.stamp.to_sec()
    raw_obs, raw_stamp, frame = conv.obstacles_from_bytes(_bytes(msg))
    assert raw_obs == ref and raw_stamp == stamp and frame == "global"
    assert [type(o) for o in raw_obs] == [type(o) for o in ref]
    assert obs[0].at(2.0) == ref[0].at(2.0)
    # the filter packs what the decoders made (their objects skip __post_init__): the same array as the checked ones
    np.testing.assert_array_equal(pack(obs), pack(ref))
    np.testing.assert_array_equal(pack(raw_obs), pack(ref))
    with pytest.raises(Exception, match="cannot assign"):
        obs[0].x = 1.0  # still frozen
    empty = _array(0, 0)
    assert conv.obstacles_from_bytes(_bytes(empty))[0] == []


@pytest.mark.parametrize("field, value, kind", [
    ("x", math.nan, NAN), ("radius", -0.5, BAD_RADIUS), ("radius", 0.0, BAD_RADIUS), ("vx", 1e308, OUT_OF_RANGE),
    ("y", 2e4, OUT_OF_RANGE)])
def test_decoders_reject_one_bad_disc_among_500_naming_it(field, value, kind):
    conv = pytest.importorskip("mbcbf.ros.conversions")
    msg = _array()
    setattr(msg.obstacles[321], field, value)
    for decode in (conv.obstacles_from_msg, lambda m: conv.obstacles_from_bytes(_bytes(m))):
        with pytest.raises(ValueError, match="obstacle 321") as info:
            decode(msg)
        assert info.value.kind == kind


def test_byte_decoder_refuses_malformed_buffers_and_other_types():
    conv = pytest.importorskip("mbcbf.ros.conversions")
    from mbcbf.ros.inputs import MALFORMED, WRONG_TYPE

    raw = _bytes(_array(5, 1))
    for bad in (raw[:-8], raw + b"\0", raw[:10]):
        with pytest.raises(ValueError, match="malformed") as info:
            conv.obstacles_from_bytes(bad)
        assert info.value.kind == MALFORMED

    class Any:
        _buff = raw
        _connection_header = {"md5sum": "0" * 32, "type": "nav_msgs/Odometry", "callerid": "/x"}

    with pytest.raises(ValueError, match="nav_msgs/Odometry is no mbcbf/ObstacleArray") as info:
        conv.obstacles_from_any(Any())
    assert info.value.kind == WRONG_TYPE
    from mbcbf.msg import ObstacleArray
    Any._connection_header = {"md5sum": ObstacleArray._md5sum, "type": "mbcbf/ObstacleArray", "callerid": "/x"}
    assert len(conv.obstacles_from_any(Any())[0]) == 6
