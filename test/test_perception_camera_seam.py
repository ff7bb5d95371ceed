"""One body, one disc (mbcbf.perception.segment step 9, ``segmenter.join_overlap``; cloud_cuts.overlapping_groups).

The front camera's and a side camera's views (config/perception.yaml's mounts, 87 deg each) meet at +-43.5 deg, but
their rays along the seam are parallel and 0.28 m apart: a blind strip.  A person in it is seen as two arcs, two
clusters on their cameras' view edges, whose circles are nearly the same.  Without the join the tracker had two
tracks of one person, each fed detections cut by the view (no evidence of motion): a person walking at the robot
along the seam is never published moving (sensed corridor 10, seed 1: published standing for 2.8 s, the robot
drove into them, h -0.39 m).  References: the true cylinder (centre, radius, velocity) and brute-force geometry of
the camera mounts.
"""
import dataclasses
import math
import os

import numpy as np
import pytest

from mbcbf.config import REPO_ROOT
from mbcbf.perception.cloud_cuts import overlapping_groups
from mbcbf.perception.evaluate import sensed_cloud
from mbcbf.perception.pipeline import Perception
from mbcbf.perception.segment import SegmenterConfig, detect_cloud
from mbcbf.perception.sensed_eval import PERCEPTION_YAML, SIM_STRIDE, _sensors_section, perception_config
from mbcbf.sim.sensors import Cylinder, SensorRig, SimSensorsConfig

BUILDING = os.path.join(REPO_ROOT, "config", "scene_building.yaml")
CAMERAS = SimSensorsConfig.from_dict(_sensors_section(PERCEPTION_YAML)).camera_configs()
FRONT, RIGHT = CAMERAS[0], CAMERAS[2]


def _seam():
    """(a point on the strip's mid-line, its unit direction, its width [m]) between the front camera's right view edge
    and the right camera's left one (both at -43.5 deg)."""
    a = math.radians(FRONT.yaw - 0.5 * FRONT.hfov)
    assert math.isclose(a, math.radians(RIGHT.yaw + 0.5 * RIGHT.hfov))  # the views meet: parallel edge rays
    d = np.array([math.cos(a), math.sin(a)])
    off = np.array([RIGHT.x - FRONT.x, RIGHT.y - FRONT.y])
    return np.array([FRONT.x, FRONT.y]) + 0.5 * off, d, abs(float(d[0] * off[1] - d[1] * off[0]))


def _config(join):
    cfg = perception_config(PERCEPTION_YAML, BUILDING, SIM_STRIDE)
    return dataclasses.replace(cfg, segmenter=dataclasses.replace(cfg.segmenter, join_overlap=join))


def test_the_front_and_side_views_leave_a_strip_wider_than_the_cluster_tolerance():
    width = _seam()[2]
    assert width == pytest.approx(0.275, abs=0.005)
    assert width > _config(True).segmenter.cluster_tolerance  # so a body in it is two clusters


@pytest.mark.parametrize("distance", [1.0, 1.3, 2.0])
def test_a_person_in_the_strip_is_two_cut_discs_without_the_join_and_one_whole_disc_with_it(distance):
    base, d, _ = _seam()
    centre = base + distance * d
    person = Cylinder(centre[0], centre[1], 0.0, 0.0, radius=0.25, height=1.7)
    found = {}
    for join in (False, True):
        perception = Perception(_config(join))
        pts, edge = sensed_cloud(SensorRig(CAMERAS, None, rng=np.random.default_rng(0)), perception, np.zeros(3),
                                 0.0, [person])
        found[join] = detect_cloud(pts, perception.config.segmenter, perception.config.scan, edge)
    before, after = found[False], found[True]
    assert len(before.circles) == 2 and before.truncated.all()  # two arcs, each on its camera's view edge
    assert len(after.circles) == 1 and not after.truncated.any()  # seen on both sides of the cut
    cx, cy, r = after.circles[0]
    assert math.hypot(cx - centre[0], cy - centre[1]) <= 0.03
    assert 0.25 <= r <= 0.3  # covers the body (the circle never is smaller than its points' reach)


def test_a_person_walking_at_the_robot_along_the_seam_is_one_track_published_moving():
    """The robot stands; a person walks 0.78 m/s toward it along the strip's mid-line from 3.2 m to 1.3 m.  From
    1 s on, with the join every frame publishes a moving disc on them within 0.3 m/s of their velocity and there is
    one track; without it none is published moving."""
    base, d, _ = _seam()
    start, v = base + 3.2 * d, -0.78 * d

    def run(join):
        perception = Perception(_config(join))
        rig = SensorRig(CAMERAS, None, rng=np.random.default_rng(0))
        person = Cylinder(start[0], start[1], v[0], v[1], radius=0.25, height=1.7)
        errors = []
        for k in range(75):
            t = k / 30.0
            pts, edge = sensed_cloud(rig, perception, np.zeros(3), t, [person])
            perception.frame(t, pts, np.zeros(3), edge)
            c = person.centre(t)
            moving = [o for o in perception.tracker.obstacles(t)
                      if math.hypot(o.x - c[0], o.y - c[1]) < 0.5 and (o.vx or o.vy)]
            if k >= 30:
                errors.append(min((math.hypot(o.vx - v[0], o.vy - v[1]) for o in moving), default=math.inf))
        return errors, len(perception.tracker.confirmed())

    errors, tracks = run(True)
    assert max(errors) <= 0.3 and tracks == 1
    assert all(e == math.inf for e in run(False)[0])  # the bug: never moving


@pytest.mark.parametrize("distance, turn", [(1.2, 0.0), (1.5, 0.785), (2.0, 0.4)])
def test_a_crate_in_the_strip_is_detected_as_without_the_join(distance, turn):
    """A 0.45 m crate on the seam: its flat faces are segments (round_discs), and only clusters that are discs alone
    are joined, so the join changes nothing.  (Joining every small cluster merged a face's piece into the corner's
    disc at 2.0 m / 0.4 rad: a disc where the faces had been, and in sensed lab 15 a 0.41 m circle round a crate held
    the robot 2 cm inside it for 8 s.)"""
    from mbcbf.sim.sensors import Panel

    base, d, _ = _seam()
    c, a = base + distance * d, math.atan2(d[1], d[0]) + turn
    corners = [c + 0.225 * np.array([math.cos(a + k * math.pi / 2) - math.sin(a + k * math.pi / 2),
                                     math.sin(a + k * math.pi / 2) + math.cos(a + k * math.pi / 2)]) for k in range(4)]
    panels = [Panel(*corners[k], *corners[(k + 1) % 4], 0.7) for k in range(4)]
    found = []
    for join in (False, True):
        perception = Perception(_config(join))
        pts, edge = sensed_cloud(SensorRig(CAMERAS, None, rng=np.random.default_rng(0)), perception, np.zeros(3),
                                 0.0, [], panels)
        found.append(detect_cloud(pts, perception.config.segmenter, perception.config.scan, edge))
    assert np.array_equal(found[0].circles, found[1].circles) and np.array_equal(found[0].segments, found[1].segments)
    assert len(found[1].segments) >= 1


def test_overlapping_groups_joins_circles_that_contain_each_others_centres_transitively():
    circles = np.array([[0.0, 0.0, 0.3], [0.2, 0.0, 0.25],  # centres 0.2 apart, radius 0.3: one body
                        [0.42, 0.0, 0.25],  # within 0.25 of the second only: joined through it
                        [2.0, 0.0, 0.3], [2.55, 0.0, 0.25],  # 0.55 apart: two bodies side by side
                        [5.0, 0.0, 0.9], [5.1, 0.0, 0.2]])  # a wall's circle (> max_radius) is never joined
    assert overlapping_groups(circles, 0.4) == [[0, 1, 2], [3], [4], [5], [6]]
    assert overlapping_groups(np.zeros((0, 3)), 0.4) == []


def test_two_people_side_by_side_stay_two_discs_with_the_join():
    """Bodies 0.2 m apart (two clusters), radius 0.25: their circles never contain each other's centres."""
    a = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    pts = np.vstack([np.column_stack([x + 0.25 * np.cos(a), 0.25 * np.sin(a), np.full(60, 0.5)])
                     for x in (2.0, 2.7)])
    found = detect_cloud(pts, SegmenterConfig(max_radius=0.4, join_overlap=True))
    assert len(found.circles) == 2
    assert sorted(np.round(found.circles[:, 0], 2)) == pytest.approx([2.0, 2.7], abs=0.01)


def test_a_bad_join_switch_is_refused_by_name():
    with pytest.raises(ValueError, match="join_overlap"):
        SegmenterConfig(join_overlap="yes")
