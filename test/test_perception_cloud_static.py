"""The cloud path's structure rules (mbcbf.perception.pipeline.Perception.frame, mbcbf.perception.segment step 7).

A side wall seen by the depth cameras while the robot drives along it breaks, past ~2.5 m, into small pieces at
fixed bearings (the front camera's columns hit it at a grazing angle farther apart than the cluster tolerance):
each slides with the robot and touches no image edge.  Two rules keep them still: the camera clusters use the local
static map in the fixed frame as the laser's returns do (a piece that slides along the wall stays on the wall's
cells), and a cluster whose bearing end has a nearer point just beyond it is hidden (occluded).  With both off
(main's cloud path) the pieces are published moving at the robot's speed; a person walking toward the robot in the
corridor is still published moving at their velocity."""
import dataclasses
import math
import os

import numpy as np
import pytest

from mbcbf.config import REPO_ROOT
from mbcbf.perception.cloud_cuts import hidden_end
from mbcbf.perception.evaluate import sensed_cloud
from mbcbf.perception.pipeline import Perception
from mbcbf.perception.segment import SegmenterConfig, detect_cloud, detect_parts
from mbcbf.perception.sensed_eval import PERCEPTION_YAML, _sensors_section, perception_config
from mbcbf.perception.staticmap import StaticMapConfig
from mbcbf.sim.sensors import Cylinder, Panel, SensorRig, SimSensorsConfig

BUILDING = os.path.join(REPO_ROOT, "config", "scene_building.yaml")
CAMERAS = SimSensorsConfig.from_dict(_sensors_section(PERCEPTION_YAML)).camera_configs()  # 160 x 120, 87 deg


def _polar(bearings, ranges):
    b, r = np.asarray(bearings, dtype=float), np.asarray(ranges, dtype=float)
    return np.column_stack([r * np.cos(b), r * np.sin(b)])


def _hidden(xy, members, angle, gap):
    """hidden_end on points given in xy (its polar coordinates computed here from xy)."""
    return hidden_end((np.arctan2(xy[:, 1], xy[:, 0]), np.hypot(xy[:, 0], xy[:, 1])), members, angle, gap)


@pytest.mark.parametrize("bearing,rng,expected", [
    (0.15, 3.0, True),  # just beyond the upper end, 1 m nearer: hidden
    (-0.05, 3.0, True),  # just beyond the lower end
    (0.15, 3.8, False),  # nearer by 0.2 m only (gap 0.3)
    (0.15, 5.0, False),  # farther: the background, not an occluder
    (0.25, 3.0, False),  # 0.15 rad beyond the end (angle 0.1)
    (0.05, 3.0, False),  # inside the cluster's own extent: in front of it, not beside an end
])
def test_a_cluster_end_is_hidden_only_by_a_nearer_point_just_beyond_it(bearing, rng, expected):
    cluster = _polar(np.linspace(0.0, 0.1, 6), np.full(6, 4.0))
    xy = np.vstack([cluster, _polar([bearing], [rng]), _polar([1.5], [1.0])])  # and a near point far off in bearing
    assert _hidden(xy, np.arange(6), 0.1, 0.3) is expected
    assert _hidden(xy, np.arange(6), 0.0, 0.3) is False  # angle 0: the rule is off


def test_the_hidden_end_rule_measures_bearings_across_the_rear():
    cluster = _polar([3.10, 3.12, -3.13, -3.11], np.full(4, 4.0))  # straddles +-pi
    assert _hidden(np.vstack([cluster, _polar([-3.05], [2.0])]), np.arange(4), 0.1, 0.3)
    assert not _hidden(np.vstack([cluster, _polar([-3.05], [6.0])]), np.arange(4), 0.1, 0.3)


def test_detect_cloud_gives_each_circle_its_cluster_points_and_the_same_discs():
    rng = np.random.default_rng(0)
    a = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    posts = [np.column_stack([x + 0.2 * np.cos(a), y + 0.2 * np.sin(a), rng.uniform(0.1, 1.5, 40)])
             for x, y in ((2.0, 0.0), (0.0, 2.5))]
    wall = np.column_stack([np.linspace(-2.0, 2.0, 60), np.full(60, 4.0), np.full(60, 0.5)])
    pts = np.vstack(posts + [wall, [[0.0, 0.0, 3.0]]])  # one point above the band
    cfg = SegmenterConfig(max_radius=0.6)
    found = detect_cloud(pts, cfg)
    circles, segments = detect_parts(pts, dataclasses.replace(cfg, hidden_end_angle=0.0))
    assert np.array_equal(found.circles, circles) and np.array_equal(found.segments, segments)
    assert len(found.returns) == 140 and len(found.member_index) == len(circles) == 2
    for (cx, cy, r), m in zip(found.circles, found.members):
        post = min(posts, key=lambda p: math.hypot(p[0, 0] - 0.2 - cx, p[0, 1] - cy))
        assert sorted(map(tuple, m)) == sorted(map(tuple, post[:, :2]))  # exactly that post's band points
        assert np.hypot(m[:, 0] - cx, m[:, 1] - cy).max() <= r + 1e-12


@pytest.mark.parametrize("kwargs,name", [({"hidden_end_angle": -0.1}, "hidden_end_angle"),
                                         ({"hidden_end_gap": math.nan}, "hidden_end_gap"),
                                         ({"hidden_end_angle": True}, "hidden_end_angle")])
def test_a_bad_hidden_end_setting_is_refused_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        SegmenterConfig(**kwargs)


def test_a_bad_clouds_switch_is_refused_and_the_yaml_documents_the_defaults():
    with pytest.raises(ValueError, match="clouds"):
        StaticMapConfig(clouds="yes")
    cfg = perception_config(PERCEPTION_YAML)
    seg, default = cfg.segmenter, SegmenterConfig()
    assert (seg.hidden_end_angle, seg.hidden_end_gap) == (default.hidden_end_angle, default.hidden_end_gap)
    # the map for clouds is off by default (a slow walker became structure: rostest perception_sensed); the
    # hidden-end rule is on
    assert cfg.static_map.clouds is StaticMapConfig().clouds is False and default.hidden_end_angle > 0


OLD_SHAPES = {"max_radius": 0.6, "round_discs": False, "bearing_step": 0.0}  # session 9's cloud shapes


def _config(stride, rules):
    """The building profile's perception at ``stride``; ``rules`` False: session 9's cloud path (no map, no hidden
    end, and its shapes: without the profile's max_radius 0.4 and round_discs no wall piece is a disc at all)."""
    cfg = perception_config(PERCEPTION_YAML, BUILDING)
    seg = dataclasses.replace(cfg.segmenter, stride=stride,
                              **({} if rules else dict(OLD_SHAPES, hidden_end_angle=0.0)))
    return dataclasses.replace(cfg, segmenter=seg, static_map=dataclasses.replace(cfg.static_map, clouds=rules))


def _drive(stride, rules, x_at, frames, scene_at, panels):
    """Per frame: the published discs (x, y, vx, vy) and segments of a robot at (x_at(t), 0, 0), all cameras."""
    rig = SensorRig(CAMERAS, None, rng=np.random.default_rng(0))
    perception = Perception(_config(stride, rules))
    out = []
    for k in range(frames):
        t = k / 30.0
        state = np.array([x_at(t), 0.0, 0.0])
        pts, edge = sensed_cloud(rig, perception, state, t, scene_at(t), panels)
        perception.frame(t, pts, state, edge)
        out.append(([(o.x, o.y, o.vx, o.vy) for o in perception.tracker.obstacles(t)], len(perception.segments)))
    return out


def _reverse(t):  # /tmp/i18c/wall.py: reversing at 1 m/s from the first frame
    return -t


def _there_and_back(t):  # stands 1 s, drives at 1 m/s for 2 s, reverses at 1 m/s
    return 0.0 if t < 1.0 else (t - 1.0 if t < 3.0 else 2.0 - (t - 3.0))


@pytest.mark.parametrize("stride,wall_y", [(8, 0.8), (2, 0.6)])  # sensed_eval's stride at 160 x 120; the launch's
@pytest.mark.parametrize("motion,frames", [(_reverse, 90), (_there_and_back, 150)])
def test_a_side_wall_seen_while_driving_along_it_and_reversing_is_never_published_moving(stride, wall_y, motion,
                                                                                         frames):
    """All three cameras, the grazing far pieces of the front camera included.  Without the rules (main's cloud
    path) a disc slides with the robot in most frames (78 of 90 at stride 8 reversing); with them none moves."""
    wall = [Panel(-30.0, wall_y, 30.0, wall_y, 2.0)]
    before = _drive(stride, False, motion, frames, lambda t: [], wall)
    after = _drive(stride, True, motion, frames, lambda t: [], wall)
    speeds = [[math.hypot(vx, vy) for _, _, vx, vy in discs] for discs, _ in before]
    assert sum(any(s > 0.5 for s in f) for f in speeds) > 0.5 * frames  # the bug: pieces chase the robot
    assert all(vx == vy == 0.0 for discs, _ in after for _, _, vx, vy in discs)
    assert sum(len(discs) + segs > 0 for discs, segs in after) > 0.9 * frames  # the wall is still there
    assert all(abs(y - wall_y) < 0.7 for discs, _ in after for _, y, _, _ in discs)


def test_a_person_walking_toward_the_robot_in_a_corridor_is_published_moving_at_their_velocity():
    """A 1.6 m corridor; the robot drives at 0.5 m/s, a person (0.25 m, 1.7 m tall) walks toward it at 1 m/s from
    6 m ahead (the launch's stride 2).  From 1.2 s on, every frame publishes a moving disc on the person within
    0.2 m/s of their velocity, and no other disc moves (without the rules, wall pieces did in most frames)."""
    walls = [Panel(-30.0, 0.8, 30.0, 0.8, 2.0), Panel(-30.0, -0.8, 30.0, -0.8, 2.0)]
    person = Cylinder(6.0, -0.2, -1.0, 0.0, radius=0.25, height=1.7)

    def run(rules):
        frames = _drive(2, rules, lambda t: 0.5 * t, 90, lambda t: [person], walls)
        on, ghosts = [], 0
        for k, (discs, _) in enumerate(frames):
            c = person.centre(k / 30.0)
            d = [math.hypot(x - c[0], y - c[1]) for x, y, _, _ in discs]
            near = [disc for disc, dk in zip(discs, d) if dk < 0.5]
            ghosts += any(dk > 0.6 and (vx or vy) for (_, _, vx, vy), dk in zip(discs, d))
            on.append(min(near, key=lambda o: math.hypot(o[0] - c[0], o[1] - c[1])) if near else None)
        return on, ghosts

    on, ghosts = run(True)
    late = on[36:]  # t >= 1.2 s: the person 3.6 m to 1.6 m ahead
    assert all(o is not None and (o[2] or o[3]) for o in late), late
    assert max(math.hypot(o[2] + 1.0, o[3]) for o in late) <= 0.2
    assert ghosts == 0
    assert run(False)[1] > 0  # main's cloud path publishes wall pieces moving here too
