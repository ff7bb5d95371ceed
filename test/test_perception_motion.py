"""Static versus moving on what a track's own returns did (mbcbf.perception.motion, staticmap owners), the
compiled scan kernels and the batched Kalman correction against their readable references."""
import math

import numpy as np
import pytest

from mbcbf.perception import Perception, PerceptionConfig, Tracker, TrackerConfig
from mbcbf.perception.line_kernel import segments_of_groups
from mbcbf.perception.lines import merge, segment_of, split
from mbcbf.perception.scan import Scan, ScanConfig, detect_scan
from mbcbf.perception.shape_kernel import shapes_of_groups
from mbcbf.perception.shapes import object_of
from mbcbf.perception.staticmap import StaticMap, StaticMapConfig
from mbcbf.perception.track import Track, correct, correct_all

ANGLES = np.deg2rad(np.arange(-180.0, 180.0, 1.0))


def box_scan(cx, cy, L=0.44, W=0.25):
    """Exact ranges from the origin to an axis-aligned box (cx, cy, L, W) (its four faces); inf elsewhere."""
    x0, x1, y0, y1 = cx - L / 2, cx + L / 2, cy - W / 2, cy + W / 2
    faces = [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]
    r = np.full(len(ANGLES), np.inf)
    for k, a in enumerate(ANGLES):
        d = np.array([math.cos(a), math.sin(a)])
        for ax, ay, bx, by in faces:
            m = np.array([[d[0], ax - bx], [d[1], ay - by]])
            if abs(np.linalg.det(m)) > 1e-12:
                s, u = np.linalg.solve(m, np.array([ax, ay]))
                if s > 0 and 0 <= u <= 1:
                    r[k] = min(r[k], s)
    return Scan(ANGLES, r, np.zeros(2), full_circle=True, increment=float(ANGLES[1] - ANGLES[0]))


def test_static_owned_names_the_owner_and_its_share():
    m = StaticMap(StaticMapConfig(cell=0.1, static_age=0.5, forget=5.0))
    car = np.column_stack([np.linspace(1.05, 1.45, 5), np.full(5, 0.05)])  # cells 10 .. 14
    wall = np.column_stack([np.full(5, 3.05), np.linspace(0.0, 0.4, 5)])
    for k in range(8):
        m.add(np.vstack([car, wall]), k * 0.1, np.r_[np.full(5, 7), np.full(5, -1)])  # track 7's returns
    moved = car + (0.3, 0.0)  # cells 13 .. 17
    frac, owner, own = m.static_owned([car, wall, moved], 0.7)
    assert owner.tolist() == [7, -1, 7]
    assert frac.tolist() == [1.0, 1.0, 0.6]  # 13, 14 and 15 (next to 14) static; 16, 17 not
    assert own.tolist() == [1.0, 0.0, 0.6]  # only its own cells: static by nobody else
    m.add(wall + (0.0, 1.0), 0.8, [3] * 5)  # a new cell takes its point's owner; old cells keep theirs
    assert m.static_owned([wall + (0.0, 1.0)], 1.5)[1].tolist() == [3]


def first_moving(perception, t_start, speed=1.0, frames=60):
    """A car stands at x = 1.5 for t < t_start, then drives along +x: the first time it is published moving."""
    for k in range(frames):
        t = k / 12.5
        x = 1.5 + speed * max(t - t_start, 0.0)
        perception.scan_frame(t, [box_scan(x, 0.8)], np.zeros(3))
        if any(o.vx != 0.0 for o in perception.tracker.obstacles(t)):
            return t
    return math.inf


def test_car_that_drove_off_is_released_from_the_cells_it_made():
    """Standing 2 s made its cells static (static_age 0.8 s); driving off, its returns stay on them for
    about its length.  Released, it is published moving well before it has left them."""
    cfg = PerceptionConfig()
    t_release = first_moving(Perception(cfg), 2.0)
    held = PerceptionConfig(tracker=TrackerConfig(release_distance=1e9))  # never released: the old rule
    t_held = first_moving(Perception(held), 2.0)
    print(f"published moving {t_release - 2.0:.2f} s after driving off (never released: {t_held - 2.0:.2f} s)")
    assert t_release - 2.0 <= 0.6
    assert t_held - t_release >= 0.15


def test_still_car_is_never_released():
    p = Perception(PerceptionConfig())
    assert first_moving(p, math.inf) == math.inf
    (tr,) = p.tracker.confirmed()
    assert not tr.released and np.hypot(*(tr.s[:2] - tr.anchor)) < 0.05


def test_coasting_mover_on_structure_is_held_still():
    for on_structure in (False, True):
        tr = Tracker(TrackerConfig(meas_std=0.01))
        for k in range(12):
            tr.update(k / 10, [[1.0 + 0.5 * k / 10, 0.0, 0.1]])
        assert tr.confirmed()[0].moving
        tr.update(1.2, [], static_at=lambda xy, on=on_structure: np.full(len(xy), on))
        (track,) = tr.confirmed()  # coasting either way (lost_time 0.5 s)
        assert track.moving is not on_structure


def groups_of(rng):
    """Index groups of random shapes: arcs, corners, lines, tiny clusters, a degenerate repeat."""
    pts, groups, n = [], [], 0
    for kind in ["arc", "corner", "line", "tiny", "repeat"] * 8:
        m = int(rng.integers(3, 40))
        if kind == "arc":
            a = rng.uniform(0, 2 * math.pi) + np.linspace(0, rng.uniform(0.5, 3.0), m)
            p = rng.uniform(-4, 4, 2) + rng.uniform(0.05, 0.5) * np.column_stack([np.cos(a), np.sin(a)])
        elif kind == "corner":
            s = np.linspace(-1, 1, m)[:, None]
            p = np.where(s < 0, s * (1.0, 0.0), s * (0.0, 0.6)) * rng.uniform(0.1, 1.5) + rng.uniform(-4, 4, 2)
        elif kind == "line":
            p = np.linspace(0, 1, m)[:, None] * rng.uniform(-3, 3, 2) + rng.uniform(-4, 4, 2)
        elif kind == "tiny":
            p = rng.uniform(-4, 4, 2) + rng.normal(0, 0.02, (min(m, 4), 2))
        else:
            p = np.repeat(rng.uniform(-4, 4, (1, 2)), m, axis=0)
        p = p + rng.normal(0, 0.005, p.shape)
        pts.append(p)
        groups.append(np.arange(n, n + len(p)))
        n += len(p)
    return np.vstack(pts), groups


def test_shape_kernel_matches_shapes_object_of(rng):
    cfg = ScanConfig()
    for _ in range(5):
        pts, groups = groups_of(rng)
        origin = rng.uniform(-1, 1, 2)
        is_object, rows = shapes_of_groups(pts, groups, origin, cfg)
        for g, obj, row in zip(groups, is_object, rows):
            p = pts[g]
            c = p.sum(axis=0) / len(p)
            assert obj == (2.0 * float(np.sqrt(((p - c) ** 2).sum(axis=1).max())) <= cfg.max_object_size)
            if obj:
                assert row == pytest.approx(np.array(object_of(p, origin, cfg), dtype=float), abs=1e-9)


def test_line_kernel_matches_split_segment_of_and_merge(rng):
    cfg = ScanConfig()
    for _ in range(5):
        pts, groups = groups_of(rng)
        segs, pieces = [], []
        for g in groups:
            p = pts[g]
            for sl in split(p, cfg):
                if sl.stop - sl.start >= 2:
                    segs.append(segment_of(p[sl]))
                    pieces.append(p[sl])
        ref = np.array(merge(segs, pieces, cfg)).reshape(-1, 4)
        got = segments_of_groups(pts, groups, cfg)
        assert got.shape == ref.shape and np.allclose(got, ref, atol=1e-9)


def test_correct_all_matches_correct(rng):
    tracks, ref = [], []
    for k in range(6):
        A = rng.normal(size=(4, 4))
        s, P = rng.normal(size=4), A @ A.T + np.eye(4) * 0.1
        tracks.append(Track(k, s.copy(), P.copy(), 0.2, 0.0, 0.0))
        ref.append(Track(k, s.copy(), P.copy(), 0.2, 0.0, 0.0))
    z = rng.normal(size=(6, 3))
    correct_all(tracks, z, 0.03, 0.2)
    for tr, rf, zk in zip(tracks, ref, z):
        correct(rf, zk, np.eye(2) * 0.03 ** 2, 0.2)
        assert np.allclose(tr.s, rf.s, atol=1e-12) and np.allclose(tr.P, rf.P, atol=1e-12)
        assert tr.radius == pytest.approx(rf.radius, abs=1e-15)


def test_an_end_hidden_by_something_nearer_is_occluded():
    """Beams 1 degree apart: a far face (3 m) on each side of a post (1 m); the faces' ends beside the post
    are hidden (also across a missing beam), the post's and a free face's are not."""
    a = np.deg2rad(np.arange(-20.0, 20.0, 1.0))
    r = np.full(len(a), np.inf)
    r[5:15], r[15:20], r[20:30] = 3.0, 1.0, 3.0
    r[15] = np.nan  # a missing beam beside the post
    scan = Scan(a, r, np.zeros(2), increment=float(a[1] - a[0]))
    det = detect_scan(scan, ScanConfig())
    order = np.argsort(det.objects[:, 1])
    assert det.occluded[order].tolist() == [True, False, True]
    free = detect_scan(Scan(a, np.where(np.arange(len(a)) < 15, r, np.inf), np.zeros(2),
                            increment=float(a[1] - a[0])), ScanConfig())
    assert free.occluded.tolist() == [False]


def test_occluded_track_is_not_made_moving():
    for hidden in (False, True):
        tr = Tracker(TrackerConfig(meas_std=0.01))
        for k in range(15):
            tr.update(k / 10, [[1.0 + 0.5 * k / 10, 0.0, 0.1]], occluded=[hidden])
        assert tr.confirmed()[0].moving is not hidden
