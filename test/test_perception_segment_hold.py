"""mbcbf.perception.segment_hold: camera wall segments out of view are held (static_map.segment_hold).

References: brute-force point-to-segment distances, and the door post of the sensed building demo (a wall end that
the cameras stop seeing as the robot turns past it stays published; one they see again is replaced).
"""
import math

import numpy as np
import pytest

from mbcbf.perception.pipeline import PerceptionConfig
from mbcbf.perception.segment_hold import SegmentHold, nearest_distance, nearest_distance_to, pieces
from mbcbf.perception.staticmap import StaticMapConfig


def brute(points, seg):
    x1, y1, x2, y2 = seg
    best = math.inf
    for x, y in points:
        dx, dy = x2 - x1, y2 - y1
        u = max(0.0, min(1.0, ((x - x1) * dx + (y - y1) * dy) / max(dx * dx + dy * dy, 1e-18)))
        best = min(best, math.hypot(x - x1 - u * dx, y - y1 - u * dy))
    return best


def test_nearest_distance_matches_brute_force():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-2, 2, size=(50, 2))
    segs = rng.uniform(-2, 2, size=(12, 4))
    segs[0, 2:] = segs[0, :2]  # a zero-length one: its end point
    assert nearest_distance(pts, segs) == pytest.approx([brute(pts, s) for s in segs], abs=1e-12)
    assert np.all(np.isinf(nearest_distance(np.zeros((0, 2)), segs)))
    assert nearest_distance_to(pts, segs) == pytest.approx([min(brute([p], s) for s in segs) for p in pts], abs=1e-12)
    assert np.all(np.isinf(nearest_distance_to(pts, np.zeros((0, 4)))))


def test_pieces_cover_the_segment_end_to_end():
    out = pieces(np.array([[0.0, 0.0, 1.0, 0.0], [2.0, 2.0, 2.0, 2.1]]), 0.3)
    assert len(out) == 4 + 1
    assert out[0, :2] == pytest.approx([0, 0]) and out[3, 2:] == pytest.approx([1, 0])
    assert np.allclose(out[1:4, :2], out[0:3, 2:])  # end to end
    assert np.all(np.hypot(out[:, 2] - out[:, 0], out[:, 3] - out[:, 1]) <= 0.3 + 1e-12)


NONE = np.zeros((0, 3))


def test_a_wall_end_out_of_view_is_held_and_one_seen_again_is_replaced():
    """The wall x = 10 from the door post (y = -0.45) south: first seen whole, then only from y = -0.72 on (the post
    end in a blind wedge): the end is still published; once seen again, only the current frame describes it."""
    hold = SegmentHold(2.0, tolerance=0.1)
    whole = np.array([[10.0, -0.45, 10.0, -2.7]])
    assert np.array_equal(hold.update(0.0, whole, NONE), whole)
    part = np.array([[10.0, -0.72, 10.0, -2.7]])
    out = hold.update(0.1, part, NONE)
    post = np.array([[10.0, -0.47]])  # 2 cm from the post end
    assert nearest_distance(post, part)[0] > 0.2  # the frame alone has lost it ...
    assert nearest_distance(post, out).min() < 0.03  # ... the held pieces have it
    assert len(out) <= 1 + 2  # only the pieces the frame does not describe are held (0.27 m: two of 0.19 m)
    again = hold.update(0.2, whole, NONE)
    assert np.array_equal(again, whole)  # seen again: no held piece beside the frame's own


def test_a_piece_a_detected_circle_describes_is_not_held():
    hold = SegmentHold(2.0, tolerance=0.1)
    hold.update(0.0, np.array([[0.0, 0.0, 0.1, 0.0]]), NONE)
    assert len(hold.update(0.1, np.zeros((0, 4)), np.array([[0.5, 0.0, 0.2]]))) == 1  # 0.45 > r + tolerance: held
    hold = SegmentHold(2.0, tolerance=0.1)
    hold.update(0.0, np.array([[0.0, 0.0, 0.1, 0.0]]), NONE)
    assert len(hold.update(0.1, np.zeros((0, 4)), np.array([[0.2, 0.0, 0.1]]))) == 0  # 0.15 <= r + tolerance: covered


def test_a_held_piece_expires_after_the_hold():
    hold = SegmentHold(0.5)
    hold.update(0.0, np.array([[0.0, 0.0, 0.1, 0.0]]), NONE)
    assert len(hold.update(0.4, np.zeros((0, 4)), NONE)) == 1
    assert len(hold.update(0.6, np.zeros((0, 4)), NONE)) == 0


def test_off_publishes_the_frame_only_and_the_config_is_checked():
    hold = SegmentHold(0.0)
    hold.update(0.0, np.array([[0.0, 0.0, 1.0, 0.0]]), NONE)
    assert len(hold.update(0.1, np.zeros((0, 4)), NONE)) == 0
    assert PerceptionConfig().static_map.segment_hold == 0.0
    for bad in (-1.0, math.inf, True):
        with pytest.raises(ValueError, match="segment_hold"):
            StaticMapConfig(segment_hold=bad)
    with pytest.raises(ValueError, match="hold_tolerance"):
        StaticMapConfig(hold_tolerance=0.0)
