"""Boxes (mbcbf.perception.boxes): the remembered extents of a car, and its centre when they change."""
import numpy as np
import pytest

from mbcbf.perception import Tracker, TrackerConfig
from mbcbf.perception.boxes import box_centres, completion, learn_shapes
from mbcbf.perception.scan import BOX
from mbcbf.perception.track import Track


def _completion(L, W, use_v, heading, bx):
    """The completion of box detections bx (..., 5) to extents L x W, written with numpy arrays (the rule of
    boxes.completion, broadcast): (dx, dy, cover)."""
    yaw, l1, l2, side = bx[..., 1], bx[..., 2], bx[..., 3], bx[..., 4].astype(int)
    long1 = np.where(use_v, np.abs(np.cos(yaw - heading)) >= np.abs(np.sin(yaw - heading)), l1 >= l2)
    e1 = np.where(long1, np.maximum(l1, L), np.maximum(l1, W))
    e2 = np.where(long1, np.maximum(l2, W), np.maximum(l2, L))
    s1 = np.where(side & 1, -0.5, 0.5) * (e1 - l1)
    s2 = np.where(side & 2, -0.5, 0.5) * (e2 - l2)
    cs, sn = np.cos(yaw), np.sin(yaw)
    return s1 * cs - s2 * sn, s1 * sn + s2 * cs, 0.5 * np.hypot(e1, e2)


def numpy_box_centres(tracks, z, bx):
    """box_centres with numpy arrays over (tracks, detections): the reference of the compiled loop."""
    out = np.broadcast_to(z, (len(tracks),) + z.shape).copy()
    box = bx[:, 0] == 1
    dims = np.array([tr.dims for tr in tracks])
    vel = np.array([tr.s[2:] for tr in tracks])
    use_v = np.array([tr.moving for tr in tracks]) & (np.hypot(vel[:, 0], vel[:, 1]) > 0)
    heading = np.arctan2(vel[:, 1], vel[:, 0])
    dx, dy, cover = _completion(dims[:, 0:1], dims[:, 1:2], use_v[:, None], heading[:, None], bx[box][None])
    out[:, box, 0] += dx
    out[:, box, 1] += dy
    out[:, box, 2] = np.maximum(z[box, 2][None] + np.hypot(dx, dy), cover)
    return out


def test_a_car_seen_end_on_keeps_the_length_it_showed():
    """A 0.4 x 0.2 car driving along +x at 0.5 m/s, seen from its side for 1.5 s, then from behind (only its
    0.2 m rear face) for longer than box_memory detections: the track keeps its 0.4 m length, so the rear
    face is completed to the true centre (0.2 m ahead of it), not to the centre of a 0.2 m long box."""
    tr = Tracker(TrackerConfig(meas_std=0.01, box_memory=40))
    for k in range(75):
        t = k / 10
        x = -1.0 + 0.5 * t
        if k < 15:  # the near side face (y = -0.9), the sensor on the high side of axis 2
            tr.update(t, [[x, -0.9, 0.2]], [[BOX, 0.0, 0.4, 0.0, 2]])
        else:  # the rear face (x - 0.2), the sensor behind it (low side of axis 1)
            tr.update(t, [[x - 0.2, -1.0, 0.1]], [[BOX, 0.0, 0.0, 0.2, 0]])
    (track,) = tr.confirmed()
    assert track.dims[0] == pytest.approx(0.4)
    assert track.s[:2] == pytest.approx((-1.0 + 0.5 * 7.4, -1.0), abs=0.02)
    assert track.s[2:] == pytest.approx((0.5, 0.0), abs=0.05)


def test_learning_the_depth_of_a_still_car_is_not_taken_for_motion():
    """A still 0.4 x 0.3 car centred at (0, -1), the sensor at (0.5, 0): first only its near face is seen,
    and it is taken depth_prior x 0.4 = 0.2 m deep (centre 0.05 m short of the truth); then the end face
    too (an L: 0.3 m deep).  The track's centre moves with its box before the detection corrects it: its
    velocity stays near 0 (the truth), and it ends at the true centre."""
    tr = Tracker(TrackerConfig(depth_prior=0.5))
    v = []
    for k in range(30):
        if k < 10 or k % 2:  # the near face (y = -0.85), x in [-0.2, 0.2]
            tr.update(k / 10, [[0.0, -0.85, 0.2]], [[BOX, 0.0, 0.4, 0.0, 3]])
        else:  # near and end faces: the rectangle x in [-0.2, 0.2], y in [-1.15, -0.85]
            tr.update(k / 10, [[0.0, -1.0, 0.25]], [[BOX, 0.0, 0.4, 0.3, 3]])
        v.append(float(np.hypot(*tr.tracks[0].s[2:])))
    (track,) = tr.confirmed()
    assert track.dims == pytest.approx((0.4, 0.3))
    assert track.s[:2] == pytest.approx((0.0, -1.0), abs=1e-3)
    assert max(v) < 0.01, v


def test_learn_shapes_moves_the_centre_with_the_previous_detection_s_completion():
    """Against box_centres itself: when learn_shapes changes the extents, the track's centre minus the
    previous detection's completion is what it was (the box, not the track, changed), and the detection
    it returns is box_centres' completion with the new extents."""
    tr = Tracker(TrackerConfig(depth_prior=0.5))
    tr.update(0.0, [[1.0, -0.9, 0.15]], [[BOX, 0.3, 0.25, 0.0, 3]])
    (track,) = tr.tracks
    z, bx = np.array([[1.1, -0.9, 0.2]]), np.array([[BOX, 0.3, 0.45, 0.0, 3]])
    learn_shapes(tr.config, [track], z, bx, box_centres([track], z, bx)[0])  # two detections: the lower, 0.25 m
    assert track.dims == pytest.approx((0.25, 0.125))
    old, centre = box_centres([track], z, bx)[0, 0], track.s[:2].copy()
    out = learn_shapes(tr.config, [track], z, bx, old[None])  # three: 0.45 m
    assert track.dims == pytest.approx((0.45, 0.225))
    new = box_centres([track], z, bx)[0, 0]
    assert np.hypot(*(new[:2] - old[:2])) > 0.04  # the completion moved ...
    assert track.s[:2] - new[:2] == pytest.approx(centre - old[:2], abs=1e-12)  # ... and the track with it
    assert out[0] == pytest.approx(new, abs=1e-12)


def test_scalar_completion_matches_the_vectorised_one(rng):
    """boxes.completion (plain floats, for the few tracks whose box changed) against boxes._completion
    (numpy, box_centres'), on random boxes, extents, headings and sides."""
    n = 200
    L, W = rng.uniform(0, 0.8, n), rng.uniform(0, 0.5, n)
    use_v, heading = rng.random(n) < 0.5, rng.uniform(-np.pi, np.pi, n)
    bx = np.column_stack([np.ones(n), rng.uniform(0, np.pi / 2, n), rng.uniform(0, 0.6, n), rng.uniform(0, 0.4, n),
                          rng.integers(0, 4, n)])
    dx, dy, cover = _completion(L, W, use_v, heading, bx)
    one = np.array([completion(L[k], W[k], bool(use_v[k]), heading[k], bx[k].tolist()) for k in range(n)])
    assert one == pytest.approx(np.column_stack([dx, dy, cover]), abs=1e-12)
    assert np.hypot(dx, dy).max() > 0.1  # boxes were completed


def test_box_centres_matches_numpy_over_tracks_and_detections(rng):
    """The compiled box_centres against the same rule broadcast with numpy (numpy_box_centres): random tracks
    (extents, velocities, moving or not, one standing still while moving) and round and box detections."""
    for _ in range(20):
        T, K = int(rng.integers(1, 8)), int(rng.integers(1, 9))
        tracks = []
        for i in range(T):
            tr = Track(i, np.r_[rng.uniform(-3, 3, 2), rng.normal(0, 0.5, 2) * (i != 0)], np.eye(4), 0.1, 0.0, 0.0)
            tr.dims, tr.moving = (float(rng.uniform(0, 0.8)), float(rng.uniform(0, 0.4))), bool(rng.random() < 0.6)
            tracks.append(tr)
        z = np.column_stack([rng.uniform(-3, 3, (K, 2)), rng.uniform(0.05, 0.4, K)])
        bx = np.column_stack([rng.integers(0, 2, K), rng.uniform(0, np.pi / 2, K), rng.uniform(0, 0.6, K),
                              rng.uniform(0, 0.4, K), rng.integers(0, 4, K)]).astype(float)
        got, want = box_centres(tracks, z, bx), numpy_box_centres(tracks, z, bx)
        assert got == pytest.approx(want, abs=1e-12)
        if (bx[:, 0] == 1).any():
            assert np.abs(got - z[None]).max() > 0.0  # boxes were completed
