"""mbcbf.perception.segment step 11 (``min_sagitta``): a circle fit counts only where the cluster's arc bulges.

The building demo with sensed obstacles (session 22, the filter's h -0.23 m in the door): the 5 cm strip of a door
post's end that the front camera saw on its view's edge (509 points along x = 10.0, y 0.45-0.50) was fitted a
circle of r 0.22 m centred 0.21 m behind the wall; round_discs took it for a body (its centre lies beyond the
points), its track was held and grown while out of view and published at r 0.63 m, 0.37 m into the doorway.  On a
5 cm chord that circle bulges 1.4 mm: no curvature was seen.  References: the sagitta's closed form, and the
clusters' own points (the enclosing circle covers them; a person's arc keeps its exact fit).
"""
import math

import numpy as np
import pytest

from mbcbf.perception.cloud_cuts import sagitta
from mbcbf.perception.scan import ScanConfig
from mbcbf.perception.segment import SegmenterConfig, detect_cloud, fitted_circle

Z = np.linspace(0.3, 1.5, 9)  # heights inside the default band: an image column's points


def columns(xy):
    """Each xy point at every height in Z, shape (n * len(Z), 3)."""
    xy = np.asarray(xy, dtype=float)
    return np.column_stack([np.repeat(xy, len(Z), axis=0), np.tile(Z, len(xy))])


def post_strip(n=40):
    """The demo's strip, in the base frame: 5 cm of arc of the circle (r 0.22 m) its fit found, centred 0.21 m behind
    the wall x = 0.58 (the robot 0.58 m from it), y 0.02-0.07 -- exact points on it (x 0.570-0.571), so the fit
    recovers it."""
    cx, cy, r = 0.58 + 0.21, 0.045, 0.22
    half = math.asin(0.025 / r)
    a = math.pi + np.linspace(-half, half, n)  # the arc's side that faces the robot
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)]), (cx, cy, r)


def person(cx=1.5, cy=0.3, r=0.25, span=0.45 * math.pi, n=60):
    toward = math.atan2(-cy, -cx)
    a = toward + np.linspace(-span, span, n)
    return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])


def test_sagitta_against_its_closed_form():
    xy, (cx, cy, r) = post_strip()
    chord = float(np.ptp(xy[:, 1]))
    assert chord == pytest.approx(0.05, abs=1e-9)
    assert sagitta(xy, cx, cy, r) == pytest.approx(r - math.sqrt(r * r - 0.025 ** 2), rel=1e-9)
    assert sagitta(xy, cx, cy, r) == pytest.approx(0.00143, abs=1e-5)
    half_circle = np.column_stack([np.cos(np.linspace(-math.pi / 2, math.pi / 2, 50)),
                                   np.sin(np.linspace(-math.pi / 2, math.pi / 2, 50))])
    assert sagitta(half_circle, 0.0, 0.0, 1.0) == pytest.approx(1.0)  # the chord is the diameter


def test_the_door_posts_strip_is_no_circle_fit():
    xy, (cx, cy, r) = post_strip()
    off = SegmenterConfig(max_radius=0.4)
    (fx, fy, fr), fit = fitted_circle(xy, off)
    assert fit and (fx, fy, fr) == pytest.approx((cx, cy, r), abs=1e-6)  # the defect: the fit behind the wall
    on = SegmenterConfig(max_radius=0.4, min_sagitta=0.005)
    (ex, ey, er), fit = fitted_circle(xy, on)
    assert not fit
    assert math.hypot(ex - xy[:, 0].mean(), ey - xy[:, 1].mean()) < 1e-12  # centred on the strip
    assert np.hypot(xy[:, 0] - ex, xy[:, 1] - ey).max() <= er <= 0.06  # covers it, and no more than needed


def test_with_round_discs_and_flat_chords_the_strip_is_a_segment_on_the_wall():
    xy, _ = post_strip()
    base = dict(max_radius=0.4, round_discs=True, flat_chords=True, bearing_step=0.02, min_points=1)
    before = detect_cloud(columns(xy), SegmenterConfig(**base), ScanConfig())
    assert len(before.circles) == 1 and before.circles[0][0] > 0.75  # a disc centred behind the wall
    after = detect_cloud(columns(xy), SegmenterConfig(min_sagitta=0.005, **base), ScanConfig())
    assert len(after.circles) == 0 and len(after.segments) == 1
    x1, y1, x2, y2 = after.segments[0]
    assert max(abs(x1 - xy[:, 0].mean()), abs(x2 - xy[:, 0].mean())) < 0.002  # on the points (the wall)
    assert sorted((y1, y2)) == pytest.approx([0.02, 0.07], abs=0.005)  # its span (bearing_step keeps a bin's point)


@pytest.mark.parametrize("span", [0.45 * math.pi, 0.2 * math.pi, 0.1 * math.pi])
def test_a_persons_arc_keeps_its_fit(span):
    """A 0.25 m body seen over +-81, +-36 and +-18 degrees of its outline (sagitta 0.21 m, 4.8 cm, 1.2 cm): the fit
    is the same with the rule as without."""
    xy = person(span=span)
    off, on = SegmenterConfig(max_radius=0.4), SegmenterConfig(max_radius=0.4, min_sagitta=0.005)
    assert fitted_circle(xy, on) == fitted_circle(xy, off)
    (cx, cy, r), fit = fitted_circle(xy, on)
    assert fit and (cx, cy, r) == pytest.approx((1.5, 0.3, 0.25), abs=1e-6)


@pytest.mark.parametrize("bad", [-0.01, math.inf, math.nan, "0.005", True])
def test_bad_min_sagitta_is_refused(bad):
    with pytest.raises(ValueError, match="min_sagitta"):
        SegmenterConfig(min_sagitta=bad)
