"""Marker geometry against references (fine integration, analytic areas) and the MarkerArray builders."""
import math

import numpy as np
import pytest

from mbcbf.ground.markers import (
    arc_points,
    dial_angle,
    dial_color,
    goal_path,
    sector_triangles,
)


def euler_unicycle(state, v, w, horizon, n=200000):
    x, y, th = state
    dt = horizon / n
    for _ in range(n):
        x, y, th = x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th + w * dt
    return np.array([x, y, th])


@pytest.mark.parametrize("v, w", [(0.8, 0.0), (0.8, 0.9), (-0.5, -1.5), (0.0, 1.0)])
def test_goal_path_matches_integration(v, w):
    state = (1.0, -2.0, 0.7)
    path = goal_path(state, v, w, 1.0, 10)
    assert path.shape == (11, 3) and np.allclose(path[0], state)
    assert np.allclose(path[-1], euler_unicycle(state, v, w, 1.0), atol=1e-4)


def test_sector_is_ccw_with_the_annulus_area():
    r_in, r_out, a0, a1 = 0.3, 0.6, math.pi, 0.4
    tris = sector_triangles((1.0, 2.0, 0.3), r_in, r_out, a0, a1, 400).reshape(-1, 3, 3)
    e1, e2 = tris[:, 1, :2] - tris[:, 0, :2], tris[:, 2, :2] - tris[:, 0, :2]
    signed = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert np.all(signed > 0)  # front faces towards +z, which rviz lights
    assert signed.sum() == pytest.approx(0.5 * (a0 - a1) * (r_out ** 2 - r_in ** 2), rel=1e-4)
    assert np.allclose(tris[:, :, 2], 0.3)


def test_dial_angle_color_arc_and_yaw():
    assert (dial_angle(-1.0), dial_angle(0.0), dial_angle(1.0), dial_angle(7.0)) == pytest.approx(
        (math.pi, math.pi / 2, 0.0, 0.0))
    assert dial_color(-0.5)[:3] == (1.0, 0.0, 0.0) and dial_color(1.0)[:3] == (0.0, 1.0, 0.0)
    pts = arc_points((0.0, 0.0, 0.0), 2.0, 0.0, math.pi, 9)
    assert np.allclose(np.hypot(pts[:, 0], pts[:, 1]), 2.0) and np.allclose(pts[4], (0.0, 2.0, 0.0))
    with pytest.raises(ValueError):
        sector_triangles((0, 0, 0), 0.6, 0.3, 0.0, 1.0, 5)


def test_marker_builders():
    mm = pytest.importorskip("mbcbf.ground.marker_msgs")
    from visualization_msgs.msg import Marker

    markers = (mm.robot("global", (1.0, 2.0, 0.5), 0.9, 0.55, 0.5)
               + mm.obstacles("global", [(3.0, 0.0, 0.0, 0.0, 0.6), (4.0, 1.0, -0.3, 0.0, 0.5)], 0.45, 0.5)
               + mm.dial("global", "dial_h", (0.0, 1.0, 0.3), 0.6, 0.4, "tanh h", 0.5)
               + mm.flows("global", {0: np.zeros((5, 2)), 1: np.ones((5, 2)), 2: np.zeros((1, 2))}, 1,
                          [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1)], 0.04, 0.5)
               + mm.goal("global", goal_path((0, 0, 0), 1.0, 0.5, 1.0, 5), 0.5)
               + mm.rewards("global", (0, 0, 0), [0.2, 0.7, 0.1], 1, [(1, 0, 0, 1)] * 3, 0.6, 0.5))
    assert all(m.header.frame_id == "global" for m in markers)
    keys = [(m.ns, m.id) for m in markers]
    assert len(keys) == len(set(keys))
    zone = [m for m in markers if m.ns == "obstacle_buffer"]
    assert [m.scale.x for m in zone] == pytest.approx([1.2, 1.0])  # diameter 2 R_o
    assert len([m for m in markers if m.ns == "obstacle_velocity"]) == 1  # only the moving one
    flows = {m.id: m for m in markers if m.ns == "backup_flow"}
    assert set(flows) == {0, 1} and flows[1].scale.x == pytest.approx(3 * flows[0].scale.x)
    assert flows[1].color.a == 1.0 and flows[0].color.a < 1.0
    kinds = {m.type for m in markers if m.ns == "dial_h"}
    assert {Marker.TRIANGLE_LIST, Marker.LINE_STRIP, Marker.TEXT_VIEW_FACING} <= kinds
    fill = [m for m in markers if m.ns == "dial_h" and m.id == 1][0]
    assert len(fill.points) % 3 == 0 and (fill.color.r, fill.color.g) == pytest.approx(dial_color(0.4)[:2])


@pytest.mark.parametrize("bad", [((0.0, 0.0, 0.0), 1.0, math.inf), ((0.0, math.nan, 0.0), 1.0, 0.0)])
def test_goal_path_rejects_non_finite_input(bad):
    """Issue 11 item 5: angular.z = inf once killed the markers node's timer (math domain error)."""
    with pytest.raises(ValueError, match="finite"):
        goal_path(*bad, 1.0, 10)
