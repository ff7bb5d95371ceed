"""The cloud path's field-of-view edges (mbcbf.perception.segment step 6): a cluster with a point in the outermost
image columns of its camera's subsampled organized cloud is cut by the view and goes to the tracker as occluded, so
it cannot make a track moving.  A wall seen by a side camera while the robot drives along it is a piece that slides
with the robot; without the flags it is published moving at the robot's speed (the corridor collisions of
mbcbf.perception.sensed_eval --no-map), with them it is published still.  A person walking inside the view gives
the same tracks as without the flags."""
import dataclasses
import importlib.machinery
import importlib.util
import math
import os
import threading

import numpy as np
import pytest

from mbcbf.config import REPO_ROOT
from mbcbf.perception.evaluate import sensed_cloud
from mbcbf.perception.pipeline import Perception, PerceptionConfig
from mbcbf.perception.segment import SegmenterConfig, detect_cloud, detect_parts, organized_subsample, subsample_edges
from mbcbf.perception.sensed_eval import PERCEPTION_YAML, _sensors_section, perception_config
from mbcbf.sim.sensors import Cylinder, Panel, SensorRig, SimSensorsConfig, mount_rotation

BUILDING = os.path.join(REPO_ROOT, "config", "scene_building.yaml")
CAMERAS = SimSensorsConfig.from_dict(_sensors_section(PERCEPTION_YAML)).camera_configs()  # 160 x 120, 87 deg


def _pixel_cloud(h=13, w=17):
    """An organized cloud whose point at (row i, column j) is (j, i, 1): its pixel can be read back."""
    i, j = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    return np.stack([j, i, np.ones_like(i)], axis=-1).astype(float)


@pytest.mark.parametrize("stride,columns,rows", [(1, 1, 0), (3, 1, 0), (4, 2, 1), (8, 1, 1), (5, 0, 0), (3, 9, 0)])
def test_the_edge_flags_are_the_outermost_columns_and_rows_after_the_subsampling(stride, columns, rows):
    cloud = _pixel_cloud()
    pts, edge = subsample_edges(cloud, stride, columns, rows)
    assert np.array_equal(pts, organized_subsample(cloud, stride))  # the same points, in the same order
    kept_cols, kept_rows = list(range(0, 17, stride)), list(range(0, 13, stride))
    for p, e in zip(pts, edge):  # brute force: the pixel's place among the kept columns and rows
        c, r = kept_cols.index(int(p[0])), kept_rows.index(int(p[1]))
        on = (c < columns or c >= len(kept_cols) - columns) or (r < rows or r >= len(kept_rows) - rows)
        assert e == on, (p, e)
    flat, flat_edge = subsample_edges(cloud.reshape(-1, 3), stride, columns, rows)
    assert np.array_equal(flat, organized_subsample(cloud.reshape(-1, 3), stride)) and not flat_edge.any()


@pytest.mark.parametrize("subsampled", [False, True])
def test_prepare_cloud_gives_prepare_s_points_and_the_flags_of_the_points_it_keeps(subsampled):
    rng = np.random.default_rng(3)
    cloud = _pixel_cloud(24, 32)
    cloud[..., 2] = rng.uniform(0.5, 9.0, cloud.shape[:2])  # some beyond range_max
    cloud[rng.random(cloud.shape[:2]) < 0.1] = np.nan
    perception = Perception(PerceptionConfig(SegmenterConfig(stride=4, range_max=20.0)))
    R, t = mount_rotation(CAMERAS[1]), np.array([0.01, 0.2, 0.3])
    pts, edge = perception.prepare_cloud(cloud, R, t, subsampled)
    assert np.array_equal(pts, perception.prepare(cloud, R, t, subsampled))
    stride = 1 if subsampled else 4
    sub = cloud[::stride, ::stride]
    keep = np.isfinite(sub).all(axis=-1) & (np.linalg.norm(np.nan_to_num(sub, nan=1e9), axis=-1) <= 20.0)
    cols = np.broadcast_to(np.arange(sub.shape[1]), sub.shape[:2])
    assert np.array_equal(edge, ((cols == 0) | (cols == sub.shape[1] - 1))[keep])


def _two_posts():
    rng = np.random.default_rng(0)
    a = np.linspace(0, 2 * np.pi, 40, endpoint=False)

    def post(x, y):
        return np.column_stack([x + 0.2 * np.cos(a), y + 0.2 * np.sin(a), rng.uniform(0.1, 1.5, 40)])

    wall = np.column_stack([np.linspace(-2.0, 2.0, 60), np.full(60, 4.0), np.full(60, 0.5)])
    return np.vstack([post(2.0, 0.0), post(0.0, 2.5), wall, [[np.nan, 0.0, 0.5]]])


def test_detect_cloud_without_flags_is_detect_parts_and_flags_only_the_cut_cluster():
    cfg = SegmenterConfig(max_radius=0.6)
    pts = _two_posts()
    circles, segments = detect_parts(pts, cfg)
    plain = detect_cloud(pts, cfg)
    assert np.array_equal(plain.circles, circles) and np.array_equal(plain.segments, segments)
    assert len(circles) == 2 and len(segments) >= 1 and not plain.truncated.any()
    edge = np.zeros(len(pts), dtype=bool)
    edge[5] = True  # one point of the post at (2, 0) is on a view's edge
    edge[-2] = True  # and one of the wall (a segment: no flag to carry)
    flagged = detect_cloud(pts, cfg, edge=edge)
    assert np.array_equal(flagged.circles, circles) and np.array_equal(flagged.segments, segments)
    at_2_0 = np.hypot(circles[:, 0] - 2.0, circles[:, 1]) < 0.1
    assert np.array_equal(flagged.truncated, at_2_0) and at_2_0.sum() == 1
    with pytest.raises(ValueError, match="one flag per point"):
        detect_cloud(pts, cfg, edge=edge[:-1])


@pytest.mark.parametrize("key,value", [("edge_columns", -1), ("edge_rows", 1.5), ("edge_columns", True)])
def test_a_bad_edge_setting_is_refused_by_name(key, value):
    with pytest.raises(ValueError, match=key):
        SegmenterConfig(**{key: value})


def test_the_yaml_documents_the_edge_defaults():
    seg = perception_config(PERCEPTION_YAML).segmenter
    assert (seg.edge_columns, seg.edge_rows) == (SegmenterConfig().edge_columns, SegmenterConfig().edge_rows) == (1, 0)


def _speeds(frames):
    """The largest published speed per frame [m/s] (0 when nothing is published)."""
    return [max([math.hypot(vx, vy) for _, _, vx, vy in f] or [0.0]) for f in frames]


def _drive(cameras, stride, speed, scene_at, panels, edges, frames=90, rate=30.0):
    """Published discs per frame [(x, y, vx, vy)] of a robot driving along x at ``speed`` through the cloud path."""
    cfg = perception_config(PERCEPTION_YAML, BUILDING)  # with session 9's shapes: the wall piece is a disc (the
    # building profile's max_radius 0.4 and round_discs make it segments, which never move: the edge rule alone here)
    cfg = dataclasses.replace(cfg, segmenter=dataclasses.replace(cfg.segmenter, stride=stride, max_radius=0.6,
                                                                 round_discs=False, bearing_step=0.0))
    rig = SensorRig(cameras, None, rng=np.random.default_rng(0))
    perception = Perception(cfg)
    out = []
    for k in range(frames):
        t = k / rate
        state = np.array([speed * t, 0.0, 0.0])
        pts, edge = sensed_cloud(rig, perception, state, t, scene_at(t), panels)
        perception.frame(t, pts, state, edge if edges else None)
        out.append([(o.x, o.y, o.vx, o.vy) for o in perception.tracker.obstacles(t)])
    return out


@pytest.mark.parametrize("stride,wall_y", [(8, 0.8), (2, 0.6)])  # sensed_eval's stride at 160 x 120; the launch's
def test_a_wall_seen_by_a_side_camera_while_the_robot_drives_along_it_is_not_published_moving(stride, wall_y):
    """The left camera sees the side wall between its field-of-view edges: a piece (one disc) that slides with the
    robot reversing at 1 m/s.  Without the flags (main's cloud path) it is published moving at ~1 m/s; with them
    it is seen as the same disc, published still."""
    left = [c for c in CAMERAS if c.name == "cam_left"]
    wall = [Panel(-30.0, wall_y, 30.0, wall_y, 2.0)]
    before = _drive(left, stride, -1.0, lambda t: [], wall, edges=False)
    after = _drive(left, stride, -1.0, lambda t: [], wall, edges=True)
    assert max(_speeds(before)) > 0.8  # the bug: the wall chases the robot
    assert sum(s > 0 for s in _speeds(before)) > 0.5 * len(before)
    assert max(_speeds(after)) == 0.0
    assert sum(len(f) > 0 for f in after) > 0.5 * len(after)  # the wall is still there, as a still disc
    assert all(abs(y - wall_y) < 0.7 for f in after for _, y, _, _ in f)


@pytest.mark.parametrize("start,velocity", [((3.5, -1.0), (0.0, 0.6)), ((1.0, 4.0), (0.0, -0.6))])
def test_a_person_walking_inside_the_view_becomes_moving_as_without_the_flags(start, velocity):
    """A person (0.25 m, 1.7 m tall) crossing 3.5 m ahead of the front camera, or walking at the robot in the left
    camera's view, touches no edge column: the tracks are those without the flags, frame by frame, and moving."""
    person = Cylinder(start[0], start[1], velocity[0], velocity[1], radius=0.25, height=1.7)
    before = _drive(CAMERAS, 2, 0.0, lambda t: [person], [], edges=False, frames=75)
    after = _drive(CAMERAS, 2, 0.0, lambda t: [person], [], edges=True, frames=75)
    assert after == before
    x, y, vx, vy = after[-1][0]
    truth = person.centre(74 / 30.0)
    assert len(after[-1]) == 1 and math.hypot(x - truth[0], y - truth[1]) < 0.2
    assert math.hypot(vx - velocity[0], vy - velocity[1]) < 0.15  # published moving, at its velocity


def test_a_person_leaving_the_view_through_its_edge_keeps_moving():
    """A track already moving stays as the motion module decides: a person who walks out of the front camera's
    view through its edge columns is still published moving while its cut piece is seen."""
    person = Cylinder(2.0, -0.6, 0.0, 0.9, radius=0.25, height=1.7)  # reaches the edge (y = 2 tan 43.5) near 2.6 s
    front = [c for c in CAMERAS if c.name == "cam_front"]
    frames = _drive(front, 2, 0.0, lambda t: [person], [], edges=True, frames=87)
    assert frames[45] and math.hypot(*frames[45][0][2:]) > 0.5  # moving before the edge (1.5 s)
    assert frames[-1] and math.hypot(*frames[-1][0][2:]) > 0.5  # and at the edge (2.9 s, its piece cut)


def _load_node():
    loader = importlib.machinery.SourceFileLoader("obstacle_tracker_edges", os.path.join(REPO_ROOT, "nodes",
                                                                                         "obstacle_tracker"))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def test_the_node_concatenates_each_cloud_s_edge_flags_as_it_concatenates_the_clouds(monkeypatch):
    rospy = pytest.importorskip("rospy", reason="the node's code needs rospy (the catkin environment)")
    from geometry_msgs.msg import TransformStamped
    from std_msgs.msg import Header
    from test_perception_node import Recorder  # the publishers' fake, shared with the node's own tests

    from mbcbf.ros import perception as rp
    from mbcbf.ros.faults import FaultLog
    from mbcbf.sim.sensors import quaternion_from_matrix

    mod = _load_node()
    topics = ["cam_left", "cam_right"]
    node = object.__new__(mod.ObstacleTrackerNode)
    node.config = rp.TrackerNodeConfig(cloud_topics=topics, markers=False)
    node.static, node.warnings = [], []
    node.perception = Perception(PerceptionConfig(SegmenterConfig(stride=2)))
    node.faults = FaultLog(node.warnings.append)
    node.lock, node.latest, node.fresh = threading.Lock(), {}, {t: None for t in topics}
    node.started = rospy.Time(100.0)
    mounts = {f"{c.name}_frame": c for c in CAMERAS}

    class Tf:
        def lookup_transform(self, target, source, stamp, timeout):
            tf = TransformStamped()
            c = mounts.get(source)
            if c is not None:  # a camera in base_link; base_link in the filter's frame: identity
                tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = c.x, c.y, c.z
                q = quaternion_from_matrix(mount_rotation(c))
            else:
                q = (0.0, 0.0, 0.0, 1.0)
            r = tf.transform.rotation
            r.x, r.y, r.z, r.w = q
            return tf

    node.tf, node.pub, node.pub_markers = Tf(), Recorder(), Recorder()
    clock = [rospy.Time(100.1)]
    monkeypatch.setattr(mod.rospy.Time, "now", lambda: clock[0])
    seen = []
    frame = node.perception.frame
    monkeypatch.setattr(node.perception, "frame", lambda t, p, pose, edge=None: (seen.append((p, edge)),
                                                                                 frame(t, p, pose, edge))[1])
    rig = SensorRig([mounts["cam_left_frame"], mounts["cam_right_frame"]], None, rng=np.random.default_rng(1))
    wall = [Panel(-30.0, 0.8, 30.0, 0.8, 2.0), Panel(-30.0, -0.8, 30.0, -0.8, 2.0)]
    clouds = rig.clouds(np.zeros(3), 0.0, [], wall)
    for topic, cloud in zip(topics, clouds):
        msg = rp.array_to_cloud(cloud, Header(stamp=rospy.Time(100.1), frame_id=f"{topic}_frame"))
        node.on_message(msg, topic)
    node.on_timer(None)
    assert len(seen) == 1 and len(node.pub.messages) == 1
    points, edge = seen[0]
    reference = [node.perception.prepare_cloud(c[::2, ::2], mount_rotation(cam), (cam.x, cam.y, cam.z),
                                               subsampled=True) for c, cam in zip(clouds, rig.cameras)]
    assert np.allclose(points, np.concatenate([p for p, _ in reference]), atol=1e-5)  # float32 in the message
    assert np.array_equal(edge, np.concatenate([e for _, e in reference])) and edge.any() and not edge.all()
