"""The one h and nearest-point path on the packed obstacle array (issue 20: 500 obstacles at 50 Hz).

nearest / nearest_point / barrier against a brute-force reference (an explicit Python loop over the
footprint's circles and the obstacles; mbcbf.maps.clearance for the point robot) on random discs and
segments; the packed array against the object list; ObstacleSources.packed_at against pack(at(t)); and
SafetyLoop.step on the packed array against the supervisor on the object list.  No timings here.
"""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor, barrier
from mbcbf.footprint import GVR_BOT, POINT, Footprint, kernel_params
from mbcbf.maps import clearance
from mbcbf.obstacles import N_COLS, Segment, _nearest_at, as_packed, h_each, nearest_point, pack
from mbcbf.reasons import Fallback
from mbcbf.ros.safety import LoopConfig, ObstacleSources, SafetyLoop

FOOTPRINTS = {"point": POINT, "offset": Footprint(((0.3, 0.2),)), "two": Footprint(((0.3, 0.25), (-0.3, 0.25))),
              "gvr": GVR_BOT}
TOL = 1e-12


def random_scene(rng, n):
    """n random discs (some moving) and segments, mixed in order."""
    out = []
    for _ in range(n):
        if rng.random() < 0.6:
            v = rng.uniform(-0.8, 0.8, 2) if rng.random() < 0.5 else np.zeros(2)
            out.append(Obstacle(*rng.uniform(-8.0, 8.0, 2), *v, radius=rng.uniform(0.1, 0.9)))
        else:
            a = rng.uniform(-8.0, 8.0, 2)
            b = a + rng.uniform(0.2, 4.0) * np.array([math.cos(t := rng.uniform(-math.pi, math.pi)), math.sin(t)])
            out.append(Segment(*a, *b, margin=rng.uniform(0.0, 0.4)))
    return out


def brute_nearest(state, obstacles, t, footprint):
    """(h, j, k, point) by an explicit loop over circles k and obstacles j: the exact closest point of each."""
    best = (math.inf, -1, -1, None)
    for j, o in enumerate(obstacles):
        for k, (d, r) in enumerate(footprint.circles):
            p = np.array([state[0] + d * math.cos(state[2]), state[1] + d * math.sin(state[2])])
            if isinstance(o, Segment):
                a, b, R = np.array([o.x1, o.y1]), np.array([o.x2, o.y2]), o.margin
                s = min(max(float(np.dot(p - a, b - a) / np.dot(b - a, b - a)), 0.0), 1.0)
                c = a + s * (b - a)
            else:
                c, R = np.array([o.x + o.vx * t, o.y + o.vy * t]), o.radius
            h = math.hypot(*(p - c)) - R - r
            if h < best[0]:
                best = (h, j, k, c)
    return best


@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_nearest_matches_brute_force_on_random_discs_and_segments(fp, rng):
    footprint = FOOTPRINTS[fp]
    for _ in range(40):
        obstacles = random_scene(rng, int(rng.integers(1, 60)))
        obs = pack(obstacles)
        state, t = np.array([*rng.uniform(-6.0, 6.0, 2), rng.uniform(-math.pi, math.pi)]), float(rng.uniform(0, 2))
        h, j, k, point = brute_nearest(state, obstacles, t, footprint)
        for given in (obstacles, obs):
            near = nearest_point(state, given, t, footprint)
            assert near.h == pytest.approx(h, abs=TOL) and (near.index, near.circle) == (j, k)
            assert np.allclose(near.point, point, rtol=0.0, atol=TOL)
            assert barrier(state, given, t, footprint) == near.h
        if footprint is POINT:
            assert barrier(state[:2], obstacles, t) == pytest.approx(clearance(state, obstacles, t), abs=TOL)


@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_nearest_is_the_minimum_of_the_per_obstacle_h(fp, rng):
    """The kernels' nearest (one loop over the pairs) and obstacle_h (through h_each) agree bit for bit."""
    params = kernel_params(1.0, 1.5, 0.1, FOOTPRINTS[fp])
    for _ in range(30):
        obs = pack(random_scene(rng, int(rng.integers(1, 80))))
        X = np.array([*rng.uniform(-6.0, 6.0, 2), rng.uniform(-math.pi, math.pi), rng.uniform(0.0, 2.0)])
        j, h, dx, dy, dist, k, _ = _nearest_at(X, obs, params)
        each = h_each(X[None, :3], X[3:], obs, params)[0]
        assert j == int(np.argmin(each)) and h == each[j]
        assert dist == math.sqrt(dx * dx + dy * dy) and 0 <= k < max(1, len(FOOTPRINTS[fp].circles))


def test_empty_and_bad_packed_arrays():
    empty = pack([])
    assert empty.shape == (0, N_COLS) and empty.dtype == float
    for given in ([], empty, np.zeros((0, N_COLS))):
        assert nearest_point([0.0, 0.0], given) is None and barrier([0.0, 0.0, 0.0], given) == math.inf
        assert nearest_point([0.0, 0.0, 0.0], given, footprint=GVR_BOT) is None
    res = Supervisor(BackupFilter(FilterConfig())).step([0.0, 0.0, 0.0], [0.5, 0.2], empty, 0)
    assert res.fallback is Fallback.NO_OBSTACLES and res.h == math.inf
    with pytest.raises(ValueError, match="shape"):
        as_packed(np.zeros((3, 5)))
    bad = pack([Obstacle(1.0, 0.0)])
    bad[0, 0] = math.nan
    with pytest.raises(ValueError, match="finite"):
        barrier([0.0, 0.0], bad)
    with pytest.raises(TypeError, match=r"obstacles\[1\]"):
        pack([Obstacle(1.0, 0.0), (2.0, 0.0)])
    arr = pack([Obstacle(1.0, 0.0)])
    assert as_packed(arr) is arr  # the packed array is used as it is, not copied


def test_packed_filter_step_is_the_object_list_step(rng):
    """Supervisor.step on the packed array is the same step as on the objects (what SafetyLoop passes now)."""
    for fp in (POINT, GVR_BOT):
        a, b = (Supervisor(BackupFilter(FilterConfig(footprint=fp))) for _ in range(2))
        for i in range(6):
            obstacles = random_scene(rng, 40) + [Obstacle(1.5, 0.1, radius=0.5)]
            state = np.array([*rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.5, 0.5)])
            ra = a.step(state, [0.6, 0.1], obstacles, None, t=float(i))
            rb = b.step(state, [0.6, 0.1], pack(obstacles), None, t=float(i))
            assert np.array_equal(ra.u, rb.u) and ra.h == rb.h and ra.backup == rb.backup
            assert (ra.fallback, ra.qp_status, ra.unblocked) == (rb.fallback, rb.qp_status, rb.unblocked)
            assert [(d.min_h, d.h_b, d.in_ce) for d in ra.backups] == [(d.min_h, d.h_b, d.in_ce) for d in rb.backups]


def test_sources_packed_at_is_pack_of_at(rng):
    static = [Segment(-5.0, 2.0, 5.0, 2.0, 0.1), Obstacle(4.0, -1.0, radius=0.4)]
    src = ObstacleSources(static, sources=("/a", "/b"))
    assert np.array_equal(src.packed_at(0.0), pack(static))
    src.update(random_scene(rng, 30), 10.0, source="/b")
    src.update(random_scene(rng, 20), 10.3, source="/a")
    for t in (10.0, 10.45, 11.7, 10.45):
        assert np.array_equal(src.packed_at(t), pack(src.at(t)))
    first = src.packed_at(10.5)
    first[:] = 0.0  # a caller's copy: the cache is untouched
    assert np.array_equal(src.packed_at(10.5), pack(src.at(10.5)))
    src.update(random_scene(rng, 25), 10.6, source="/a")  # a new array replaces the cached pack
    src.update([], 10.6, source="/b")  # a source that sees nothing
    src.static.append(Obstacle(-3.0, -3.0, vx=0.2))  # the public list changed
    for t in (10.6, 12.0):
        assert np.array_equal(src.packed_at(t), pack(src.at(t)))
    assert ObstacleSources().packed_at(1.0).shape == (0, N_COLS)


def test_safety_loop_step_matches_the_supervisor_on_the_objects(rng):
    loop = SafetyLoop(Supervisor(BackupFilter(FilterConfig())), LoopConfig(obstacle_sources=("/bench",)),
                      static_obstacles=[Segment(-5.0, 2.5, 8.0, 2.5, 0.1)])
    ref = Supervisor(BackupFilter(FilterConfig()))
    scene = random_scene(rng, 200) + [Obstacle(2.0, 0.0, vx=-0.3, radius=0.6)]
    loop.on_obstacles(scene, 10.0, 10.0, "/bench")
    loop.on_desired([0.6, 0.0], 10.0)
    for i in range(5):
        now = 10.0 + 0.02 * i
        loop.on_odom([0.05 * i, 0.0, 0.0], now, now)
        out = loop.step(now)
        res = ref.step([0.05 * i, 0.0, 0.0], [0.6, 0.0], out.obstacles, None, t=now)
        assert out.stop_reason == "" and np.array_equal(out.u, res.u) and out.active == res.backup
        assert out.h == barrier([0.05 * i, 0.0, 0.0], out.obstacles) and out.result.h == res.h
