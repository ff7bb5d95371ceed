"""Simulated sensors (mbcbf.sim.sensors) against geometry worked out by hand."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from mbcbf.geometry import rotate_by_quaternion
from mbcbf.sim.sensors import (
    CameraConfig,
    Cylinder,
    LaserConfig,
    SensorRig,
    camera_rays,
    cast,
    mount_rotation,
    quaternion_from_matrix,
    three_cameras,
    true_h,
)


def test_cast_hits_the_near_face_and_the_ground():
    dirs = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [math.cos(0.1), 0.0, -math.sin(0.1)]])
    r = cast([0.0, 0.0, 0.5], dirs, [[3.0, 0.0]], [0.5], [1.0])
    assert r[0] == pytest.approx(2.5)
    assert r[1] == math.inf and r[2] == math.inf
    assert r[3] == pytest.approx(2.5 / math.cos(0.1))  # hits the face at z = 0.25, before the ground (5.0)
    low = cast([0.0, 0.0, 0.5], np.array([[math.cos(0.3), 0.0, -math.sin(0.3)]]), [[3.0, 0.0]], [0.5], [1.0])
    assert low[0] == pytest.approx(0.5 / math.sin(0.3))  # the ground at x = 1.62, before the cylinder
    over = cast([0.0, 0.0, 1.5], np.array([[1.0, 0.0, 0.0]]), [[3.0, 0.0]], [0.5], [1.0], ground=False)
    assert over[0] == math.inf  # passes over the cylinder's top


def test_cast_points_lie_on_the_surfaces(rng):
    origin = np.array([0.1, -0.2, 0.4])
    dirs = rng.normal(size=(5000, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    centres, radii, heights = np.array([[2.0, 0.5], [-1.0, -2.0]]), np.array([0.3, 0.6]), np.array([1.0, 2.0])
    r = cast(origin, dirs, centres, radii, heights)
    hit = np.isfinite(r)
    assert hit.sum() > 1000
    p = origin + dirs[hit] * r[hit, None]
    d_cyl = np.abs(np.hypot(*(p[:, None, :2] - centres).transpose(2, 0, 1)) - radii)
    on_cyl = (d_cyl < 1e-9) & (p[:, None, 2] >= -1e-9) & (p[:, None, 2] <= heights + 1e-9)
    on_ground = np.abs(p[:, 2]) < 1e-9
    assert np.all(on_cyl.any(axis=1) | on_ground)
    # brute force: no surface is crossed before the hit (march along each ray)
    for k in np.flatnonzero(hit)[:200]:
        s = np.linspace(0.0, r[k] - 1e-6, 200)
        q = origin + s[:, None] * dirs[k]
        inside = (np.hypot(*(q[:, None, :2] - centres).transpose(2, 0, 1)) < radii) & (q[:, None, 2] <= heights)
        assert not inside.any() and np.all(q[:, 2] > -1e-9)


def test_camera_mount_quaternion_matches_the_casting_geometry():
    for cfg in three_cameras(8, 6) + [LaserConfig(yaw=30.0)]:
        R = mount_rotation(cfg)
        q = SimpleNamespace(**dict(zip("xyzw", quaternion_from_matrix(R))))
        for v in np.eye(3):
            assert np.allclose(rotate_by_quaternion(q, v), R @ v, atol=1e-12)
    R = mount_rotation(CameraConfig(yaw=0.0))
    assert np.allclose(R @ [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])  # optical z = forward
    assert np.allclose(R @ [1.0, 0.0, 0.0], [0.0, -1.0, 0.0])  # optical x = right


def test_field_of_view_blind_spot_noise_and_dropouts():
    rig = SensorRig(three_cameras(64, 48, noise=0.0, noise_quadratic=0.0, dropout=0.0))
    state = np.zeros(3)
    seen = [np.isfinite(c).all(axis=2) & (c[..., 1] < 0.25) for c in rig.clouds(state, 0.0, [Cylinder(0.0, 2.5)])]
    assert not seen[0].any() and seen[1].any() and not seen[2].any()  # only the left camera sees it
    behind = rig.clouds(state, 0.0, [Cylinder(-3.0, 0.0, height=0.3)])
    ground = [np.isfinite(c).all(axis=2) for c in behind]
    # points above the ground (y < 0.25 in the optical frame, which points down) would be the cylinder
    assert not any((c[..., 1][g] < 0.25).any() for c, g in zip(behind, ground))
    noisy = SensorRig(three_cameras(64, 48, noise=0.02, noise_quadratic=0.0, dropout=0.3), rng=np.random.default_rng(1))
    clean, dirty = rig.clouds(state, 0.0, [Cylinder(3.0, 0.0)])[0], noisy.clouds(state, 0.0, [Cylinder(3.0, 0.0)])[0]
    both = np.isfinite(clean).all(axis=2) & np.isfinite(dirty).all(axis=2)
    err = np.linalg.norm(dirty[both], axis=1) - np.linalg.norm(clean[both], axis=1)
    assert 0.015 < err.std() < 0.025
    lost = np.isfinite(clean).all(axis=2) & ~np.isfinite(dirty).all(axis=2)
    assert 0.25 < lost.sum() / np.isfinite(clean).all(axis=2).sum() < 0.35


def test_laser_scan_and_moving_cylinder():
    rig = SensorRig([], LaserConfig(noise=0.0, dropout=0.0, beams=360))
    cyl = Cylinder(2.0, -1.0, vy=0.5, radius=0.3)
    r = rig.scan([0.0, 0.0, math.pi / 2], 2.0, [cyl])  # at t = 2 the cylinder is at (2, 0): beam -90 deg
    a = rig.laser.angles
    k = int(np.argmin(np.abs(a + math.pi / 2)))
    assert r[k] == pytest.approx(1.7, abs=1e-9)
    assert true_h([0.0, 0.0, 0.0], [cyl], 2.0, 0.45) == pytest.approx(2.0 - 0.75)


def test_pinhole_rays_cover_the_field_of_view():
    cfg = CameraConfig(width=9, height=7)
    d = camera_rays(cfg)
    half = math.degrees(math.atan2(d[3, -1, 0], d[3, -1, 2]))
    assert half == pytest.approx(87.0 / 2 * (1 - 1 / 9), abs=2.0)
    assert np.allclose(np.linalg.norm(d, axis=2), 1.0)
