"""Laser scans -> segments and objects, the static map and the tracker's static/moving, box and coasting
rules (mbcbf.perception.scan, staticmap, tracker) against geometry worked out exactly."""
import math

import numpy as np
import pytest

from mbcbf.perception import Perception, PerceptionConfig, Tracker, TrackerConfig
from mbcbf.perception.scan import (
    BOX,
    ROUND,
    Scan,
    ScanConfig,
    detect_scan,
    free_space,
    groups,
    kasa,
    lshape,
    scan_from_laser,
    split,
)
from mbcbf.perception.segment import SegmenterConfig, detect_parts
from mbcbf.perception.staticmap import StaticMap, StaticMapConfig


def ray_cast(origin, angles, walls=(), circles=(), boxes=()):
    """Exact ranges from origin (2,) along angles: walls ((x1, y1, x2, y2)), circles ((cx, cy, r)),
    boxes ((cx, cy, L, W), axis-aligned) as four walls.  inf where nothing is hit."""
    o = np.asarray(origin, dtype=float)
    segs = list(walls)
    for cx, cy, L, W in boxes:
        x0, x1, y0, y1 = cx - L / 2, cx + L / 2, cy - W / 2, cy + W / 2
        segs += [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]
    out = np.full(len(angles), np.inf)
    for k, a in enumerate(angles):
        d = np.array([math.cos(a), math.sin(a)])
        for x1, y1, x2, y2 in segs:
            e = np.array([x2 - x1, y2 - y1])
            m = np.array([[d[0], -e[0]], [d[1], -e[1]]])
            if abs(np.linalg.det(m)) < 1e-12:
                continue
            s, u = np.linalg.solve(m, np.array([x1, y1]) - o)
            if s > 0 and 0 <= u <= 1:
                out[k] = min(out[k], s)
        for cx, cy, r in circles:
            f = o - (cx, cy)
            b, c = f @ d, f @ f - r * r
            disc = b * b - c
            if disc >= 0 and -b - math.sqrt(disc) > 0:
                out[k] = min(out[k], -b - math.sqrt(disc))
    return out


ANGLES = np.deg2rad(np.arange(-180.0, 180.0, 0.5))


def laser(ranges, angles=ANGLES, origin=(0.0, 0.0)):
    return Scan(angles, np.asarray(ranges, dtype=float), np.asarray(origin, dtype=float),
                full_circle=True, increment=float(angles[1] - angles[0]))


def test_wall_becomes_a_segment_leg_a_circle_and_car_a_box():
    ranges = ray_cast((0, 0), ANGLES, walls=[(3.0, -2.0, 3.0, 2.0)], circles=[(-1.5, 1.0, 0.06)],
                      boxes=[(0.0, -1.5, 0.44, 0.2)])
    det = detect_scan(laser(ranges), ScanConfig())
    (seg,) = det.segments
    assert np.allclose(seg[[0, 2]], 3.0, atol=1e-9)  # on the wall's line
    assert sorted([seg[1], seg[3]])[0] < -1.9 and sorted([seg[1], seg[3]])[1] > 1.9
    order = np.argsort(det.objects[:, 1])
    (car, leg) = det.objects[order]
    assert det.shape[order][1] == ROUND and np.allclose(leg[:2], (-1.5, 1.0), atol=1e-6) and leg[2] == pytest.approx(
        0.06, abs=1e-6)
    assert det.shape[order][0] == BOX
    yaw, l1, l2, _ = det.boxes[order][0]
    # seen from above: the near face only (y = -1.4), 0.44 long; centre on that face
    assert max(l1, l2) == pytest.approx(0.44, abs=0.03) and min(l1, l2) < 0.01  # within a beam spacing at each end
    assert car[1] == pytest.approx(-1.4, abs=1e-6) and car[0] == pytest.approx(0.0, abs=0.02)


def test_groups_split_at_range_jumps_and_join_across_the_scan_seam():
    cfg = ScanConfig()
    ranges = ray_cast((0, 0), ANGLES, walls=[(-2.0, -1.0, -2.0, 1.0)])  # spans the +-180 deg seam
    s = laser(ranges)
    keep = s.valid(cfg.range_max)
    gs = groups(s.points(keep), s.ranges[keep], cfg, True, s.increment, np.flatnonzero(keep))
    assert len(gs) == 1 and len(gs[0]) == keep.sum()
    two = ray_cast((0, 0), ANGLES, walls=[(2.0, -1.0, 2.0, 0.0), (3.0, 0.0, 3.0, 1.0)])
    s = laser(two)
    keep = s.valid(cfg.range_max)
    assert len(groups(s.points(keep), s.ranges[keep], cfg, True, s.increment, np.flatnonzero(keep))) == 2


def test_split_and_merge_find_a_corner():
    a = np.linspace(0, 1, 30)
    p = np.vstack([np.column_stack([2.0 + 0 * a, -1 + a]), np.column_stack([2.0 + a, 0 * a])[1:]])
    pieces = split(p, ScanConfig())
    assert len(pieces) == 2 and pieces[0].stop - 1 == pieces[1].start == 29  # the corner ends one and starts the other


def test_kasa_and_lshape_are_exact():
    t = np.linspace(-1.0, 1.2, 20)
    cx, cy, r = kasa(np.column_stack([1.0 + 0.3 * np.cos(t), -2.0 + 0.3 * np.sin(t)]))
    assert (cx, cy, r) == pytest.approx((1.0, -2.0, 0.3), abs=1e-9)
    u = np.linspace(0, 1, 20)
    corner = np.vstack([np.column_stack([u * 0.4, 0 * u]), np.column_stack([0 * u, u * 0.2])])  # yaw 0 box corner
    centre, yaw, l1, l2, side, res = lshape(corner + (1.0, 1.0), np.zeros(2))
    assert np.allclose(centre, (1.2, 1.1)) and yaw == 0.0 and (l1, l2) == pytest.approx((0.4, 0.2))
    assert side == 0 and res == pytest.approx(0.0, abs=1e-12)  # the sensor is on the low side of both axes


def test_scan_from_laser_matches_trigonometry_for_a_flipped_mount():
    yaw = math.pi
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    r = np.array([1.0, 2.0, np.nan, 3.0])
    s = scan_from_laser(r, -0.5, 0.1, R, (-0.2, 0.1, 0.3))
    a = -0.5 + 0.1 * np.arange(4) + yaw
    keep = s.valid(10.0)
    assert np.allclose(s.points(keep), np.column_stack([-0.2 + r * np.cos(a), 0.1 + r * np.sin(a)])[keep])
    assert keep.tolist() == [True, True, False, True]


def test_free_space_only_where_a_beam_returns_beyond():
    ranges = np.full(len(ANGLES), 5.0)
    ranges[(np.abs(ANGLES - math.pi / 2) < 0.1)] = np.nan  # no information up there
    s = laser(ranges)
    q = np.array([[2.0, 0.0], [4.9, 0.0], [0.0, 2.0], [6.0, 0.0]])
    assert free_space([s], q, 0.3, 8.0).tolist() == [True, False, False, False]


def test_static_map_tells_still_from_moving():
    m = StaticMap(StaticMapConfig(cell=0.1, static_age=0.8, forget=2.5))
    wall = np.column_stack([np.full(20, 3.0), np.linspace(-1, 1, 20)])
    for k in range(12):
        t = k * 0.1
        mover = np.array([[1.0 + 0.1 * k, 0.05]])  # 1 m/s: a new cell every frame
        if k == 11:
            assert m.static_fraction([wall, mover + (0.15, 0.0)], t).tolist() == [1.0, 0.0]
        m.add(np.vstack([wall, mover]), t)
    assert not m.static_cells([[3.0, 5.0]], 1.1).any()


def track_frames(tr, frames, **kw):
    for t, z, bx in frames:
        tr.update(t, z, bx, **kw)


def test_box_seen_from_its_side_is_completed_to_its_centre():
    """A 0.4 x 0.2 car passing along +x 1 m to the side, only its near face seen: the track's centre
    converges to the box centre (depth_prior 0.5 = W / L), with its velocity."""
    tr = Tracker(TrackerConfig(meas_std=0.01, depth_prior=0.5))
    for k in range(40):
        t = k / 10
        x = -1.0 + 0.5 * t
        face = np.array([[x, -0.9, 0.2]])  # the near face (y = -1 + 0.1) centre
        tr.update(t, face, [[BOX, 0.0, 0.4, 0.0, 2]])  # the sensor (origin) on the high side of axis 2
    (track,) = tr.confirmed()
    assert track.s[:2] == pytest.approx((-1.0 + 0.5 * 3.9, -1.0), abs=0.02)
    assert track.moving and track.s[2:] == pytest.approx((0.5, 0.0), abs=0.05)
    (o,) = tr.obstacles(track.t)
    assert (o.vx, o.vy) == pytest.approx((0.5, 0.0), abs=0.05)


def test_static_post_is_published_still_and_a_walker_moving(rng):
    tr = Tracker(TrackerConfig(meas_std=0.03))
    for k in range(60):
        t = k / 10
        post = [2.0, 1.0, 0.05] + np.r_[rng.normal(0, 0.02, 2), 0.0]
        walker = [1.0 + 0.5 * t, -1.0, 0.15] + np.r_[rng.normal(0, 0.02, 2), 0.0]
        tr.update(t, [post, walker], dynamic=[0.0, 1.0])  # the post's returns are on static cells
    obs = sorted(tr.obstacles(tr.t), key=lambda o: o.y)
    assert (obs[1].vx, obs[1].vy) == (0.0, 0.0)
    assert obs[0].vx == pytest.approx(0.5, abs=0.1)


def test_wall_patch_sliding_with_the_sensor_is_still_but_a_proven_mover_stays_moving():
    """The foot of a dark wall's view slides at the sensor's along-wall speed: still.  A car that has
    moved on its own (prove_frames) and then drives beside the sensor at its speed stays moving."""
    tr = Tracker(TrackerConfig(meas_std=0.01))
    for k in range(30):
        t = k / 10
        tr.update(t, [[0.8 * t, 3.0, 0.1]], [[BOX, 0.0, 0.3, 0.0, 2]], ego_velocity=(0.8, 0.0), sensor=(0.8 * t, 0.0))
    (patch,) = tr.confirmed()
    assert not patch.moving and tr.obstacles(tr.t)[0].vx == 0.0
    car = Tracker(TrackerConfig(meas_std=0.01))
    for k in range(60):
        t = k / 10
        ego = (0.0, 0.0) if k < 30 else (0.8, 0.0)
        x = 0.8 * t if k < 30 else 0.8 * 3.0 + 0.8 * (t - 3.0)
        sensor = (0.0, 0.0) if k < 30 else (0.8 * (t - 3.0) + 2.4, 0.0)
        car.update(t, [[x, 2.0, 0.1]], [[BOX, 0.0, 0.4, 0.0, 2]], ego_velocity=ego, sensor=sensor)
    (c,) = car.confirmed()
    assert c.moving and c.s[2] == pytest.approx(0.8, abs=0.05)


def test_coasting_track_seen_through_is_dropped_at_once():
    tr = Tracker(TrackerConfig(lost_time=0.5))
    for k in range(10):
        tr.update(k / 10, [[2.0, 0.0, 0.1]])
    tr.update(1.0, [], seen_free=lambda xy: np.zeros(len(xy), dtype=bool))
    assert len(tr.confirmed()) == 1  # hidden: coasts
    tr.update(1.1, [], seen_free=lambda xy: np.ones(len(xy), dtype=bool))
    assert tr.tracks == []  # the laser sees through it: gone, not drifting on


def test_no_disc_beyond_the_limit_and_walls_are_segments():
    cfg = PerceptionConfig()
    wall = np.column_stack([np.full(80, 3.0), np.linspace(-2.0, 2.0, 80), np.full(80, 0.5)])
    post = np.column_stack([1.5 + 0.1 * np.cos(np.linspace(2, 4.2, 20)), 0.1 * np.sin(np.linspace(2, 4.2, 20)),
                            np.full(20, 0.5)])
    circles, segments = detect_parts(np.vstack([wall, post]), SegmenterConfig(max_radius=0.6))
    assert len(circles) == 1 and circles[0, 2] < 0.2
    assert len(segments) >= 1 and np.allclose(segments[:, [0, 2]], 3.0, atol=0.03)
    p = Perception(cfg)
    ranges = ray_cast((0, 0), ANGLES, walls=[(4.0, -3.0, 4.0, 3.0), (-3.0, 2.0, 3.0, 2.0)],
                      boxes=[(1.0, -1.0, 0.8, 0.8), (-1.0, -1.0, 0.5, 0.3)])
    for k in range(5):
        p.scan_frame(k / 10, [laser(ranges)], np.zeros(3))
    out = p.obstacles(0.4)
    discs = [o for o in out if hasattr(o, "radius")]
    limit = cfg.tracker.max_object_radius + cfg.tracker.robot_buffer + cfg.tracker.max_margin
    assert discs and all(o.radius <= limit + 1e-9 for o in discs)
    assert sum(1 for o in out if hasattr(o, "margin")) >= 2
