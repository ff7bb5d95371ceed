"""The perception nodes' ROS edge: message <-> numpy conversions, tf2 transforms, markers, node configs,
and the filter loop's obstacle rules for sensed obstacles (one publisher, stale obstacles stop)."""
import math

import numpy as np
import pytest
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Header

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor
from mbcbf.perception import Tracker
from mbcbf.reasons import StopReason
from mbcbf.ros import perception as rp
from mbcbf.ros.safety import LoopConfig, SafetyLoop
from mbcbf.sim.sensors import LaserConfig, mount_rotation, quaternion_from_matrix, three_cameras


def test_cloud_roundtrip_organized_and_flat(rng):
    pts = rng.normal(size=(6, 5, 3)).astype(np.float32)
    pts[2, 3] = np.nan
    msg = rp.array_to_cloud(pts, Header(frame_id="cam"))
    assert (msg.height, msg.width, msg.point_step, msg.is_dense) == (6, 5, 12, False)
    back = rp.cloud_to_array(msg)
    assert back.shape == (6, 5, 3) and np.array_equal(back, pts.astype(float), equal_nan=True)
    flat = rp.cloud_to_array(rp.array_to_cloud(pts.reshape(-1, 3), Header()))
    assert flat.shape == (30, 3)
    strided = rp.cloud_to_array(msg, stride=2)  # decoded at every 2nd row and column only
    assert np.array_equal(strided, pts[::2, ::2].astype(float), equal_nan=True)


def test_cloud_with_extra_fields_padding_and_bad_fields():
    """x, y, z at offsets 0/4/8 of a 32-byte point (as RealSense: + rgb), rows padded to 4 points + 16 bytes."""
    h, w, step = 2, 3, 32
    rec = np.zeros((h, w * step // 4 + 4), np.float32)
    for r in range(h):
        for c in range(w):
            rec[r, c * 8:c * 8 + 3] = (r, c, r + c)
    msg = PointCloud2(header=Header(), height=h, width=w, point_step=step, row_step=w * step + 16,
                      fields=[PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
                      + [PointField("rgb", 16, PointField.FLOAT32, 1)], data=rec.tobytes())
    out = rp.cloud_to_array(msg)
    assert out.shape == (2, 3, 3) and np.array_equal(out[1, 2], [1.0, 2.0, 3.0])
    msg.fields = msg.fields[:2]
    with pytest.raises(ValueError, match="x, y, z"):
        rp.cloud_to_array(msg)


def test_rigid_and_planar_pose_from_tf():
    for cfg in three_cameras(4, 3) + [LaserConfig(yaw=-40.0)]:
        R = mount_rotation(cfg)
        tf = TransformStamped()
        q = quaternion_from_matrix(R)
        r = tf.transform.rotation
        r.x, r.y, r.z, r.w = q
        tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = cfg.x, cfg.y, cfg.z
        Rt, t = rp.rigid(tf)
        assert np.allclose(Rt, R, atol=1e-12) and np.allclose(t, [cfg.x, cfg.y, cfg.z])
    tf = TransformStamped()
    tf.transform.translation.x, tf.transform.translation.y = 1.0, 2.0
    tf.transform.rotation.z, tf.transform.rotation.w = math.sin(0.35), math.cos(0.35)
    assert np.allclose(rp.planar_pose(tf), [1.0, 2.0, 0.7])
    tf.transform.rotation.z = tf.transform.rotation.w = 0.0
    with pytest.raises(ValueError):
        rp.rigid(tf)


def test_track_markers_and_nan_fraction():
    tr = Tracker()
    for k in range(5):
        tr.update(k / 30, [[2.0 + 0.01 * k, 0.0, 0.2]])
    markers = rp.track_markers("global", tr, 5 / 30)
    assert [m.ns for m in markers] == ["track_obstacle", "track_uncertainty", "track_velocity", "track_id"]
    assert markers[0].scale.x == pytest.approx(2 * tr.radius(tr.confirmed()[0]))
    with_walls = rp.track_markers("global", tr, 5 / 30, segments=[[0.0, 1.0, 2.0, 1.0]])
    assert with_walls[-1].ns == "segments" and [(p.x, p.y) for p in with_walls[-1].points] == [(0.0, 1.0), (2.0, 1.0)]
    assert rp.nan_fraction(np.zeros((0, 3))) == 1.0
    assert rp.nan_fraction(np.array([[np.nan, 0, 0], [1, 1, 1]])) == 0.5


def test_tracker_node_config_validates():
    cfg = rp.TrackerNodeConfig(cloud_topics=["a", "b"])
    assert cfg.cloud_topics == ("a", "b")
    with pytest.raises(ValueError, match="cloud_topics or scan_topics"):
        rp.TrackerNodeConfig()
    with pytest.raises(ValueError, match="list of topic names"):
        rp.TrackerNodeConfig(cloud_topics="a")
    with pytest.raises(ValueError, match="scan_topics must be a list"):
        rp.TrackerNodeConfig(scan_topics="/scan")
    assert rp.TrackerNodeConfig(scan_topics=["/front_scan", "/rear_scan"]).scan_topics == ("/front_scan", "/rear_scan")
    with pytest.raises(ValueError, match="both"):
        rp.TrackerNodeConfig(cloud_topics=["/a"], scan_topics=["/a"])


def loop(**kw):
    return SafetyLoop(Supervisor(BackupFilter(FilterConfig())), LoopConfig(**kw), [Obstacle(3.0, 0.0)])


def test_static_obstacles_not_applied_when_one_publisher_carries_them():
    assert loop().obstacles.at(0.0) == [Obstacle(3.0, 0.0)]
    assert loop(apply_static_obstacles=False).obstacles.at(0.0) == []


def test_stale_obstacle_topic_stops_the_robot():
    lp = loop(apply_static_obstacles=False, obstacles_timeout=0.5)
    lp.on_odom([0.0, 0.0, 0.0], 10.0, 10.0)
    lp.on_desired([1.0, 0.0], 10.0)
    assert lp.step(10.0).stop_reason is StopReason.STALE_OBSTACLES  # none received yet
    lp.on_obstacles([Obstacle(3.0, 0.0, vx=-0.3)], 10.0, 10.0)
    out = lp.step(10.1)
    assert out.stop_reason is StopReason.NONE and out.u[0] > 0
    lp.on_odom([0.0, 0.0, 0.0], 10.7, 10.7)
    out = lp.step(10.7)
    assert out.stop_reason is StopReason.STALE_OBSTACLES and np.array_equal(out.u, [0.0, 0.0])
    with pytest.raises(ValueError, match="obstacles_timeout"):
        LoopConfig(obstacles_timeout=-1.0)


def test_scan_points_through_laser_geometry_and_tf2():
    """A simulated scan of a cylinder, projected and moved into the base frame by the Debian packages,
    lands on the cylinder's surface (as the ray caster put it there)."""
    from laser_geometry import LaserProjection

    from mbcbf.sim.sensors import Cylinder, SensorRig

    laser = LaserConfig(x=0.1, y=-0.05, z=0.25, yaw=30.0, noise=0.0, dropout=0.0, beams=360)
    rig = SensorRig([], laser)
    cyl = Cylinder(2.0, 0.5, radius=0.3)
    ranges = rig.scan([0.0, 0.0, 0.0], 0.0, [cyl])
    a = laser.angles
    msg = rp.scan_msg(ranges, a[0], a[1] - a[0], laser.range_min, laser.range_max, Header(frame_id="laser"))
    tf = TransformStamped()
    tf.header.frame_id, tf.child_frame_id = "base_link", "laser"
    tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = laser.x, laser.y, laser.z
    r = tf.transform.rotation
    r.x, r.y, r.z, r.w = quaternion_from_matrix(mount_rotation(laser))
    pts = rp.scan_points(msg, tf, LaserProjection())
    assert len(pts) == np.isfinite(ranges).sum() > 5
    assert np.allclose(np.hypot(pts[:, 0] - 2.0, pts[:, 1] - 0.5), 0.3, atol=1e-4)  # float32 cloud
    assert np.allclose(pts[:, 2], laser.z, atol=1e-6)
    # the node's numpy path (scan_to_base) against laser_geometry + tf2 as the reference
    scan = rp.scan_to_base(msg, tf)
    keep = scan.valid(laser.range_max)
    assert np.allclose(scan.points(keep), pts[:, :2], atol=1e-4)
    assert np.allclose(scan.origin, [laser.x, laser.y])
