"""Segmentation and tracking (mbcbf.perception) against exact geometry and the simulator's truth."""
import math

import numpy as np
import pytest

from mbcbf.perception import Perception, PerceptionConfig, SegmenterConfig, Tracker, TrackerConfig, detect, load_config
from mbcbf.perception.evaluate import moving_cylinder
from mbcbf.perception.segment import band, circle_of, clusters, fit_circle, voxel_xy


def arc(cx, cy, r, a0, a1, n=50):
    a = np.linspace(a0, a1, n)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def test_circle_fit_recovers_exact_arcs(rng):
    for _ in range(20):
        cx, cy, r = rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0.1, 1.0)
        a0 = rng.uniform(-math.pi, math.pi)
        fit = fit_circle(arc(cx, cy, r, a0, a0 + rng.uniform(0.8, 3.0)))
        assert np.allclose(fit, (cx, cy, r), atol=1e-8)


def test_collinear_points_get_no_fitted_circle():
    """Points on a straight line (a flat face) have no circle.  fit_circle raises nothing and gives either None
    (an axis-aligned line, where the algebraic fit is exactly singular) or a circle far larger than the points'
    1 m span (a slanted line, where rounding leaves the fit barely regular); either way circle_of falls back to
    the enclosing circle, centred on the segment's midpoint."""
    cfg = SegmenterConfig()
    t = np.linspace(0.0, 1.0, 10)
    assert fit_circle(np.column_stack([t, np.zeros(10)])) is None
    for a in (0.0, 0.3, math.pi / 2, 2.0):
        line = np.column_stack([1.0 + t * math.cos(a), -2.0 + t * math.sin(a)])
        fit = fit_circle(line)
        assert fit is None or fit[2] > 100.0, (a, fit)
        mid = (1.0 + 0.5 * math.cos(a), -2.0 + 0.5 * math.sin(a))
        np.testing.assert_allclose(circle_of(line, cfg), (*mid, 0.5 + 0.5 * cfg.voxel), atol=1e-12)


def test_band_voxel_and_clusters():
    ground = np.column_stack([np.random.default_rng(0).uniform(0, 5, (500, 2)), np.zeros(500)])
    overhead = np.column_stack([np.random.default_rng(1).uniform(0, 5, (100, 2)), np.full(100, 2.5)])
    a = np.column_stack([arc(2.0, 0.0, 0.2, -2, 2), np.full(50, 0.5)])
    b = np.column_stack([arc(2.0, 1.0, 0.2, -2, 2), np.full(50, 0.8)])
    pts = np.vstack([ground, overhead, a, b, [[np.nan, 0, 0.5]]])
    xy = band(pts, 0.05, 1.8)
    assert len(xy) == 100
    cells = voxel_xy(xy, 0.05)
    assert len(cells) < 100 and np.all(np.abs(cells - np.round(cells / 0.05) * 0.05) <= 0.05)
    groups = clusters(cells, 0.15, 4)
    assert len(groups) == 2
    det = detect(pts, SegmenterConfig())
    det = det[np.argsort(det[:, 1])]
    assert np.allclose(det[:, :2], [[2.0, 0.0], [2.0, 1.0]], atol=1e-6)
    assert np.all(det[:, 2] >= 0.2 - 1e-9) and np.all(det[:, 2] < 0.21)


def test_wall_gets_an_enclosing_circle():
    wall = np.column_stack([np.full(60, 3.0), np.linspace(-1.5, 1.5, 60), np.full(60, 0.5)])
    (x, y, r), = detect(wall, SegmenterConfig(max_radius=1.0))
    assert np.all(np.hypot(wall[:, 0] - x, wall[:, 1] - y) <= r)


def cv_detections(rng, t, p0, v, r=0.2, std=0.02):
    return np.array([[*(np.asarray(p0) + np.asarray(v) * t + rng.normal(0, std, 2)), r]])


def test_kalman_tracks_a_constant_velocity_target(rng):
    tr = Tracker(TrackerConfig(meas_std=0.02))
    for k in range(90):
        t = k / 30
        tr.update(t, cv_detections(rng, t, (3.0, -1.0), (0.0, 0.3)))
    (track,) = tr.confirmed()
    truth = np.array([3.0, -1.0 + 0.3 * 89 / 30, 0.0, 0.3])
    assert np.all(np.abs(track.s - truth) <= 4.0 * np.sqrt(np.diag(track.P)))  # consistent with its covariance
    assert np.allclose(track.s, truth, atol=[0.03, 0.03, 0.2, 0.2])
    (o,) = tr.obstacles(track.t + 0.5)
    assert o.y == pytest.approx(track.s[1] + 0.5 * track.s[3])
    assert o.radius == pytest.approx(track.radius + 0.45 + 2.0 * track.sigma)


def test_gating_birth_lost_time_and_death(rng):
    c = TrackerConfig(lost_time=1.0, min_hits=2)
    tr = Tracker(c)
    for k in range(10):
        tr.update(k / 30, [[2.0, 0.0, 0.2]])
    assert len(tr.confirmed()) == 1
    tr.update(10 / 30, [[4.0, 0.0, 0.2]])  # far outside the gate: a new tentative track, the old one coasts
    assert len(tr.tracks) == 2 and len(tr.confirmed()) == 1
    tr.update(11 / 30, [])  # the tentative one dies after one missed frame
    assert len(tr.tracks) == 1
    t_seen = 9 / 30
    tr.update(t_seen + 0.9, [])
    assert len(tr.confirmed()) == 1  # lost, but kept, with a larger radius
    r_lost = tr.obstacles(t_seen + 0.9)[0].radius
    assert r_lost > 0.2 + 0.45 + 2 * 0.02
    assert r_lost <= 0.2 + 0.45 + c.max_margin + 1e-9
    tr.update(t_seen + 1.1, [])
    assert tr.tracks == []


def test_assignment_keeps_identities_of_two_targets(rng):
    tr = Tracker(TrackerConfig(meas_std=0.02))
    for k in range(60):
        t = k / 30
        z = np.vstack([cv_detections(rng, t, (3.0, -0.6), (0.0, 0.3)), cv_detections(rng, t, (3.0, 0.6), (0.0, -0.3))])
        tr.update(t, z[::-1] if k % 2 else z)  # order of the detections must not matter
    tracks = sorted(tr.confirmed(), key=lambda t: t.s[3])
    assert len(tr.tracks) == 2 and [t.id for t in tracks] == [1, 0]  # born in the order of the first frame
    assert tracks[0].s[3] < -0.1 and tracks[1].s[3] > 0.1


def test_bad_detections_and_out_of_order_frames_are_ignored():
    tr = Tracker()
    tr.update(1.0, [[np.nan, 0.0, 0.2], [1.0, 1.0, -0.1]])
    assert tr.tracks == []
    tr.update(1.0, [[2.0, 0.0, 0.2]])
    tr.update(0.5, [[9.0, 0.0, 0.2]])  # older than the last frame
    assert len(tr.tracks) == 1
    tr.update(math.nan, [[9.0, 0.0, 0.2]])
    assert len(tr.tracks) == 1


def test_moving_cylinder_seen_by_the_cameras_meets_the_targets():
    """Issue 12 target: position <= 5 cm RMS, velocity <= 5 cm/s RMS after 1 s; asserted with margin."""
    for seed in (0, 1):
        err = moving_cylinder(duration=4.0, seed=seed)
        assert err.frames >= 80 and err.max_tracks == 1
        assert err.pos_rms <= 0.03, err
        assert err.vel_rms <= 0.035, err


def test_config_file_loads_and_typos_fail(tmp_path):
    cfg = load_config("config/perception.yaml")
    assert isinstance(cfg, PerceptionConfig) and cfg.tracker.lost_time > 0
    with pytest.raises(ValueError, match="lost_tim"):
        PerceptionConfig.from_dict({"tracker": {"lost_tim": 1.0}})
    with pytest.raises(ValueError, match="z_min < z_max"):
        SegmenterConfig(z_min=2.0, z_max=1.0)
    Perception(cfg)
