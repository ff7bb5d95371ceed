"""The scan path's fast forms against plain references written one return / one pair at a time: the ordered
groups (mbcbf.perception.scan.ordered_groups), the compiled occluded-ends loop, the compiled gating costs
(mbcbf.perception.tracker) and the per-layout beam geometry of scan_from_laser."""
import math
import subprocess
import sys

import numpy as np
import pytest

from mbcbf.perception.scan import ScanConfig, groups, occluded_ends, ordered_groups, scan_from_laser
from mbcbf.perception.tracker import NO_MATCH, _gated


def plain_groups(points, ranges, config, full_circle, increment, beams):
    """Step 2 of mbcbf.perception.scan, one return at a time."""
    out = [[0]] if len(points) else []
    k = config.distance_proportion * increment
    for i in range(1, len(points)):
        span = min(beams[i] - beams[i - 1], 3)
        gap = math.hypot(*(points[i] - points[i - 1]))
        if gap > config.max_group_distance + ranges[i] * k * span:
            out.append([])
        out[-1].append(i)
    if full_circle and len(out) > 1 and math.hypot(*(points[0] - points[-1])) <= \
            config.max_group_distance + ranges[0] * k:
        out[0] = out.pop() + out[0]
    return [g for g in out if len(g) >= config.min_group_points]


def random_scan(rng, n=180):
    """Ranges of a few walls and posts at random, with gaps (inf / NaN) between them."""
    r = np.full(n, np.inf)
    for _ in range(int(rng.integers(3, 12))):
        a = int(rng.integers(0, n))
        w = int(rng.integers(1, 25))
        idx = np.arange(a, a + w) % n
        r[idx] = rng.uniform(0.5, 6.0) + np.cumsum(rng.normal(0, 0.03, w))
    r[rng.random(n) < 0.05] = np.nan
    return r


@pytest.mark.parametrize("full_circle", [False, True])
def test_ordered_groups_match_a_plain_pass_over_the_returns(rng, full_circle):
    config = ScanConfig()
    for _ in range(30):
        a = np.linspace(-math.pi, math.pi, 180, endpoint=False)
        scan = scan_from_laser(random_scan(rng), -math.pi, float(a[1] - a[0]), np.eye(3), (0.0, 0.0, 0.0))
        scan.full_circle = full_circle
        keep = scan.valid(config.range_max)
        pts, rng_k, beams = scan.points(keep), scan.ranges[keep], np.flatnonzero(keep)
        want = plain_groups(pts, rng_k, config, full_circle, scan.increment, beams)
        got = groups(pts, rng_k, config, full_circle, scan.increment, beams)
        assert [g.tolist() for g in got] == want
        order, offsets = ordered_groups(pts, rng_k, config, full_circle, scan.increment, beams)
        assert order.tolist() == [i for g in want for i in g] and np.diff(offsets).tolist() == [len(g) for g in want]


def plain_occluded(ranges, keep, first, last, full_circle, gap, reach):
    n, out = len(ranges), []
    for f, la in zip(first, last):
        hidden = False
        for end, step in ((f, -1), (la, 1)):
            for m in range(1, reach + 1):
                nb = end + step * m
                if not full_circle and not 0 <= nb < n:
                    break
                if keep[nb % n]:
                    hidden = hidden or ranges[nb % n] < ranges[end] - gap
                    break
        out.append(hidden)
    return out


@pytest.mark.parametrize("full_circle", [False, True])
def test_occluded_ends_match_a_plain_walk_beside_each_end(rng, full_circle):
    config, seen = ScanConfig(), 0
    for _ in range(30):
        a = np.linspace(-math.pi, math.pi, 180, endpoint=False)
        scan = scan_from_laser(random_scan(rng), -math.pi, float(a[1] - a[0]), np.eye(3), (0.0, 0.0, 0.0))
        scan.full_circle = full_circle
        keep = scan.valid(config.range_max)
        index = groups(scan.points(keep), scan.ranges[keep], config, full_circle, scan.increment, np.flatnonzero(keep))
        beams = np.flatnonzero(keep)
        want = plain_occluded(scan.ranges, keep, [beams[g[0]] for g in index], [beams[g[-1]] for g in index],
                              full_circle, config.max_group_distance, 3)
        assert occluded_ends(scan, keep, index, config).tolist() == want
        seen += sum(want)
    assert seen > 0  # some ends were hidden


def test_gating_costs_match_the_mahalanobis_distance_pair_by_pair(rng):
    T, K = 7, 9
    centred = rng.uniform(-2, 2, (T, K, 3))
    pos = rng.uniform(-2, 2, (T, 2))
    A = rng.normal(0, 0.3, (T, 2, 2))
    S = A @ np.swapaxes(A, 1, 2) + np.eye(2) * 0.01
    gate, gate_distance, max_jump = 9.21, 0.2, 1.5
    cost = _gated(centred, pos, S, gate, gate_distance, max_jump)
    kept = 0
    for i in range(T):
        for k in range(K):
            nu = centred[i, k, :2] - pos[i]
            d2 = float(nu @ np.linalg.solve(S[i], nu))
            dist = float(np.hypot(*nu))
            if (d2 <= gate or dist <= gate_distance) and dist <= max_jump:
                assert cost[i, k] == pytest.approx(d2, rel=1e-9)
                kept += 1
            else:
                assert cost[i, k] == NO_MATCH
    assert 0 < kept < T * K


def test_scan_from_laser_reuses_a_layout_and_gives_fresh_ranges():
    """Two scans of one laser layout share the beam geometry; their ranges are their own; another mount
    (or beam count) gets its own geometry, equal to the trigonometry worked out again."""
    R = np.array([[math.cos(0.3), -math.sin(0.3), 0.0], [math.sin(0.3), math.cos(0.3), 0.0], [0.0, 0.0, 1.0]])
    s1 = scan_from_laser(np.full(90, 2.0), -1.0, 0.02, R, (0.1, 0.0, 0.2))
    s2 = scan_from_laser(np.full(90, 3.0), -1.0, 0.02, R, (0.1, 0.0, 0.2))
    assert s1.angles is s2.angles and s1.layout is s2.layout
    assert np.allclose(s1.ranges, 2.0, atol=1e-12) and np.allclose(s2.ranges, 3.0, atol=1e-12)
    a = -1.0 + 0.02 * np.arange(90)
    assert np.allclose(s1.angles, np.arctan2(np.sin(a + 0.3), np.cos(a + 0.3)), atol=1e-12)
    s3 = scan_from_laser(np.full(90, 2.0), -1.0, 0.02, np.diag([1.0, -1.0, -1.0]), (0.1, 0.0, 0.2))
    assert s3.layout is not s1.layout and np.allclose(s3.angles, -a, atol=1e-12)
    assert np.allclose(s3.layout.cos, np.cos(s3.angles)) and s3.layout.step == pytest.approx(-0.02)
    with pytest.raises(ValueError):
        s1.angles[0] = 0.0  # shared: read-only


def test_compile_kernels_compiles_every_kernel_of_the_scan_path():
    """nodes/obstacle_tracker calls compile_kernels before its first scan: afterwards no scan-path kernel is left
    to compile (or to load) at the first frame.  In a fresh interpreter (here, other tests have run them)."""
    code = """
from mbcbf.perception import boxes, line_kernel, shape_kernel, staticmap, tracker
from mbcbf.perception.scan import compile_kernels
compile_kernels()
kernels = [boxes._centres, boxes._complete, staticmap._merge, staticmap._neighbour_owners, staticmap._owned,
           tracker._gated, shape_kernel.occluded, shape_kernel.group_shapes, line_kernel.structure_segments]
print([k.py_func.__name__ for k in kernels if not k.signatures])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[]"
