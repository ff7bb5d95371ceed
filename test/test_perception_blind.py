"""Tracks beside the robot (mbcbf.perception.tracker, ``blind_radius`` / ``blind_time``).

A person who walks up to the robot leaves the depth cameras' view while still there: nearer than a camera's
range_min (0.3 m, the front camera 0.2 m ahead of the base) or in the rear wedge no camera sees.  Dropping their track
at ``lost_time`` told the filter the space was free, and in the sensed corridor (sensed_eval, corridor 3) it drove
at 0.46 m/s into the person it had just seen (true h -0.10 m).  A published track last seen within ``blind_radius``
of the robot's base is kept, still where it was last seen, until ``blind_time`` after its last detection."""
import dataclasses
import math

import numpy as np
import pytest

from mbcbf.config import repo_path
from mbcbf.perception import Tracker, TrackerConfig
from mbcbf.perception.evaluate import sensed_cloud
from mbcbf.perception.pipeline import Perception
from mbcbf.perception.sensed_eval import PERCEPTION_YAML, SIM_STRIDE, _sensors_section, perception_config
from mbcbf.sim.sensors import Cylinder, SensorRig, SimSensorsConfig

RATE = 30.0
BUILDING = perception_config(PERCEPTION_YAML, repo_path("config", "scene_building.yaml")).tracker  # the building's


def _run(config, path, seen_until, end, robot=(0.0, 0.0)):
    """A disc at path(t) detected every frame until seen_until, then never; the published obstacles per frame."""
    tracker, out = Tracker(config), []
    for k in range(int(round(end * RATE)) + 1):
        t = k / RATE
        det = [[*path(t), 0.2]] if t <= seen_until else np.zeros((0, 3))
        tracker.update(t, det, robot=robot)
        out.append((t, [(o.x, o.y, o.vx, o.vy) for o in tracker.obstacles(t)]))
    return out


def _still(t):
    return (0.8, 0.3)


def _published(out, t0, t1):
    return [discs for t, discs in out if t0 <= t <= t1]


def test_a_track_lost_beside_the_robot_is_kept_where_it_was_seen_until_blind_time():
    cfg = BUILDING
    assert cfg.lost_time < 1.0 < cfg.blind_radius + 0.5 and cfg.blind_time > 2.0  # the building profile's
    assert TrackerConfig().blind_radius == cfg.blind_radius == 1.0  # on by default (config/perception.yaml too)
    out = _run(cfg, _still, 1.0, 1.0 + cfg.blind_time + 0.5)
    held = _published(out, 1.0 + cfg.lost_time + 0.1, 1.0 + cfg.blind_time - 0.05)
    assert held and all(len(d) == 1 for d in held)
    assert all(math.hypot(x - 0.8, y - 0.3) < 1e-6 and vx == vy == 0.0 for d in held for x, y, vx, vy in d)
    assert all(d == [] for d in _published(out, 1.0 + cfg.blind_time + 0.05, 99.0))


def test_a_track_kept_beside_the_robot_keeps_the_radius_it_had():
    """What stands beside the robot does not grow while unseen (a chair passed at 0.3 m would otherwise swell by
    max_margin and hold the robot); its covariance still grows, so a new detection of it gates in."""
    cfg = BUILDING
    tracker = Tracker(cfg)
    for k in range(31):
        tracker.update(k / RATE, [[0.8, 0.3, 0.2]], robot=(0.0, 0.0))
    r_seen = tracker.obstacles(1.0)[0].radius
    for k in range(1, 60):
        tracker.update(1.0 + k / RATE, np.zeros((0, 3)), robot=(0.0, 0.0))
    (tr,) = tracker.tracks
    assert tr.blind and tracker.obstacles(2.95)[0].radius <= r_seen + 0.02
    assert tr.sigma > 5 * tr.seen_sigma


@pytest.mark.parametrize("change,robot", [({}, (3.0, 0.0)),  # last seen 2.2 m from the base
                                          ({}, None),  # the robot's position unknown (an old caller)
                                          ({"blind_radius": 0.0}, (0.0, 0.0))])  # the rule off
def test_a_track_lost_away_from_the_robot_is_dropped_at_lost_time(change, robot):
    cfg = dataclasses.replace(BUILDING, **change)
    out = _run(cfg, _still, 1.0, 3.0, robot)
    assert all(len(d) == 1 for d in _published(out, 0.1, 1.0 + cfg.lost_time - 0.05))
    assert all(d == [] for d in _published(out, 1.0 + cfg.lost_time + 0.05, 99.0))


def test_a_mover_lost_beside_the_robot_stands_where_it_was_last_seen_and_is_taken_up_again():
    """Walking at the robot at 1 m/s, lost 0.7 m away: kept still there (without ``blind_walk``: only there, not
    coasting on through the robot); seen again, the same track is corrected and the rule lets it go."""
    assert perception_config(PERCEPTION_YAML).tracker.blind_walk and BUILDING.blind_walk  # on in the live stack's
    cfg = dataclasses.replace(BUILDING, blind_walk=False)

    def walk(t):
        return (max(3.0 - 1.0 * t, 0.7), 0.0)

    tracker = Tracker(cfg)
    for k in range(int(2.3 * RATE) + 1):
        t = k / RATE
        tracker.update(t, [[*walk(t), 0.2]], robot=(0.0, 0.0))
    moving = tracker.obstacles(2.3)
    assert len(moving) == 1 and tracker.tracks[0].moving  # published moving before it is lost
    ident = tracker.tracks[0].id
    for k in range(1, int(1.5 * RATE)):
        tracker.update(2.3 + k / RATE, np.zeros((0, 3)), robot=(0.0, 0.0))
    (o,) = tracker.obstacles(3.8)
    assert tracker.tracks[0].blind and (o.vx, o.vy) == (0.0, 0.0)
    assert math.hypot(o.x - 0.7, o.y) < 0.1  # where last seen, not 1.5 m on (through the robot)
    tracker.update(3.85, [[0.8, 0.0, 0.2]], robot=(0.0, 0.0))  # seen again, a step back
    assert [tr.id for tr in tracker.tracks] == [ident] and not tracker.tracks[0].blind


@pytest.mark.parametrize("walk", [False, True])
def test_a_walker_lost_beside_the_robot_also_walks_on(walk):
    """Still walking at 1 m/s when lost 0.7 m from the robot: kept standing where last seen; with ``blind_walk``
    also walking on from there at the velocity it was published with (the filter cannot see which the person does);
    seen again, the same track is corrected and the walking copy is gone."""
    cfg = dataclasses.replace(BUILDING, blind_walk=walk)
    tracker = Tracker(cfg)
    for k in range(int(2.3 * RATE) + 1):
        t = k / RATE
        tracker.update(t, [[3.0 - 1.0 * t, 0.0, 0.2]], robot=(0.0, 0.0))
    assert tracker.tracks[0].moving
    ident = tracker.tracks[0].id
    for k in range(1, int(1.5 * RATE)):
        tracker.update(2.3 + k / RATE, np.zeros((0, 3)), robot=(0.0, 0.0))
    published = tracker.obstacles(3.8)
    assert len(published) == (2 if walk else 1)
    tr, o = tracker.tracks[0], published[0]
    assert tr.blind and (o.vx, o.vy) == (0.0, 0.0) and math.hypot(o.x - 0.7, o.y) < 0.1  # where last seen
    if walk:  # and walking on from there: 1.5 s at -1 m/s from 0.7 m
        w = published[1]
        assert (w.vx, w.vy) == pytest.approx(tuple(tr.walked)) and tr.walked[0] == pytest.approx(-1.0, abs=0.1)
        assert (w.x, w.y) == pytest.approx((tr.seen_xy[0] + tr.walked[0] * (3.8 - tr.last_seen),
                                            tr.seen_xy[1] + tr.walked[1] * (3.8 - tr.last_seen)), abs=1e-9)
        assert w.x == pytest.approx(0.7 - 1.5, abs=0.15) and w.radius == o.radius
    tracker.update(3.85, [[0.8, 0.0, 0.2]], robot=(0.0, 0.0))  # seen again, a step back
    assert [tr.id for tr in tracker.tracks] == [ident] and not tracker.tracks[0].blind
    assert len(tracker.obstacles(3.85)) == 1 and tracker.tracks[0].walked is None


def test_a_still_track_kept_beside_the_robot_has_no_walking_copy():
    """Only a track published moving when it went unseen walks on: a chair lost beside the robot stands."""
    out = _run(BUILDING, _still, 1.0, 2.5)
    assert all(len(d) == 1 for d in _published(out, 1.0 + BUILDING.lost_time + 0.1, 2.5))


def test_a_walker_passing_beside_the_robot_out_of_view_is_published_walking_on():
    """Sensed room 2 of seed 2 (2026-12-25): a person walking north at 0.33 m/s past the robot's left side was lost
    0.5 m from it, held standing where last seen, and walked into the robot (true h -0.27 m).  With ``blind_walk``
    the filter also gets the person where they are now (within the track's speed error x the time unseen)."""
    def walk(t):
        return (0.0, -1.2 + 0.33 * t)

    out = _run(BUILDING, walk, 2.5, 5.0, robot=(0.45, -0.2))  # lost at (0, -0.375), 0.47 m from the robot's base
    for t, discs in out:
        if 3.2 <= t <= 5.0:
            true = walk(t)
            assert any(math.hypot(x - true[0], y - true[1]) < 0.1 and vy > 0.2 for x, y, vx, vy in discs)
            assert any(vx == vy == 0.0 and abs(y + 0.375) < 0.05 for x, y, vx, vy in discs)  # and standing there


def _steal(held_jump):
    """A person standing 0.6 m beside the robot (r 0.25) and a stool 0.47 m from them (r 0.18), both seen for 0.5 s;
    then the person is out of view (held) for 0.8 s while the stool is seen every frame; then one frame sees only
    the stool, 8 cm off (a noisy detection).  The published discs after that frame."""
    cfg = dataclasses.replace(BUILDING, held_jump=held_jump)
    person, stool, robot = (0.6, 0.0), (0.55, -0.47), (0.0, 0.0)
    tracker = Tracker(cfg)
    for k in range(16):
        tracker.update(k / RATE, [[*person, 0.25], [*stool, 0.18]], robot=robot)
    for k in range(16, 40):
        tracker.update(k / RATE, [[*stool, 0.18]], robot=robot)
    tracker.update(40 / RATE, [[stool[0] + 0.06, stool[1] - 0.05, 0.2]], robot=robot)
    return [(o.x, o.y) for o in tracker.obstacles(40 / RATE)], person


def test_a_track_held_beside_the_robot_is_not_taken_by_a_neighbours_detection():
    """Sensed lab 11 (2026-12-25): the held person's covariance had grown while unseen, so the stool's detection cost
    it less (Mahalanobis) than the stool's own track; the person's track jumped onto the stool and the filter turned
    the robot into the person (true h -0.008 m).  With ``held_jump`` (config/perception.yaml) it is re-acquired only
    where it was last seen; the stool's track keeps the stool."""
    assert perception_config(PERCEPTION_YAML).tracker.held_jump == 0.3  # on in the live stack's config
    discs, person = _steal(0.3)
    assert any(math.hypot(x - person[0], y - person[1]) < 1e-6 for x, y in discs)  # the person still stands there
    assert len(discs) == 2
    before, _ = _steal(0.0)  # the bug: nothing is published where the person stands
    assert not any(math.hypot(x - person[0], y - person[1]) < 0.3 for x, y in before)


@pytest.mark.parametrize("name", ["blind_radius", "blind_time", "held_jump"])
@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf, True])
def test_a_bad_blind_setting_is_refused_by_name(name, value):
    with pytest.raises(ValueError, match=name):
        TrackerConfig(**{name: value})


@pytest.mark.parametrize("value", [1, "true", None])
def test_a_bad_blind_walk_is_refused(value):
    with pytest.raises(ValueError, match="blind_walk"):
        TrackerConfig(blind_walk=value)


def test_a_person_who_walks_up_to_the_cameras_is_still_published_once_out_of_their_view():
    """The simulated rig (three depth cameras, the launch's stride) on a standing robot; a person walks at it at
    0.6 m/s from 4 m and stops 0.55 m ahead of the base (0.1 m from the front camera, inside its range_min): the
    cameras lose them.  With the rule the filter still gets a disc on them 2 s later; without, nothing."""
    cameras = SimSensorsConfig.from_dict(_sensors_section(PERCEPTION_YAML)).camera_configs()

    def person(t):
        x = max(4.0 - 0.6 * t, 0.55)
        return Cylinder(x, 0.0, 0.0, 0.0, radius=0.25, height=1.7)

    def run(blind_radius):
        base = perception_config(PERCEPTION_YAML, None, SIM_STRIDE)
        cfg = dataclasses.replace(base, tracker=dataclasses.replace(base.tracker, blind_radius=blind_radius))
        rig, perception, state = SensorRig(cameras, None, rng=np.random.default_rng(0)), Perception(cfg), np.zeros(3)
        seen, near = [], []
        for k in range(int(9.0 * RATE)):
            t = k / RATE
            pts, edge = sensed_cloud(rig, perception, state, t, [person(t)])
            seen.append(len(perception.frame(t, pts, state, edge)) > 0)
            near.append(any(math.hypot(o.x - person(t).x, o.y) < 0.3 for o in perception.tracker.obstacles(t)))
        return seen, near

    seen, near = run(BUILDING.blind_radius)
    assert any(seen[:int(3 * RATE)]) and not any(seen[int(7 * RATE):])  # seen walking in, unseen once there
    assert all(near[int(7.5 * RATE):int(8.5 * RATE)])  # 2 s after they stopped (5.75 s), still in the filter
    _, near_off = run(0.0)
    assert not any(near_off[int(7.5 * RATE):int(8.5 * RATE)])  # the bug: forgotten
