"""Walls as line segments and the robot's footprint in the core (issue 18, items 1-2), against references.

h and its gradient against a dense sampling of the segments and central finite differences (interior and
end regions, beside the switching lines, where the nearest wall switches); the controllers' Jacobians, the
flow sensitivity S and the BCBF rows against finite differences with segments and a multi-circle footprint;
the QP against the brute-force optimum; the far-obstacle skip exact with segments; closed-loop runs along
walls with h >= 0; the fallback inside a wall's margin; and the default footprint against a frozen copy of
the disc-only formulas it replaced.
"""
import math

import numpy as np
import pytest

import mbcbf.filter as filter_mod
from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor, barrier
from mbcbf.backups import DEFAULT_BACKUPS, PAPER_SET
from mbcbf.flow import backup_flow, constraint_rows
from mbcbf.footprint import GVR_BOT, POINT, Footprint, kernel_params
from mbcbf.obstacles import Segment, nearest_point, pack
from mbcbf.plant import UNICYCLE, unicycle_step
from mbcbf.reach import _far_mask, reachable_flow
from mbcbf.reasons import Fallback

OFFSET = Footprint(((0.3, 0.2),))  # one circle ahead of the reference point
FOOTPRINTS = {"point": POINT, "offset": OFFSET, "gvr": GVR_BOT}
WALL = [Segment(-2.0, 1.0, 6.0, 1.0, margin=0.3)]
BOX = [Segment(2.5, -0.5, 3.5, -0.5, 0.2), Segment(3.5, -0.5, 3.5, 0.5, 0.2), Segment(3.5, 0.5, 2.5, 0.5, 0.2),
       Segment(2.5, 0.5, 2.5, -0.5, 0.2)]
CORRIDOR = [Segment(-5.0, 0.8, 15.0, 0.8, 0.05), Segment(-5.0, -0.8, 15.0, -0.8, 0.05)]
SCENES = {
    "wall": WALL,
    "wall-end": [Segment(1.5, 1.2, 1.5, 4.0, margin=0.2)],  # the flows pass its end point
    "wall+person": [Segment(-2.0, 3.0, 6.0, 3.0, margin=0.2), Obstacle(1.5, 0.0, vx=-0.1, vy=0.05, radius=0.5)],
    "box": BOX,
}
STATES = [np.array([0.0, 0.0, 0.3]), np.array([0.8, -0.2, 1.2]), np.array([0.2, 0.3, -0.6])]
_R = np.random.default_rng(3)
FLOW_STATES = [np.array([*_R.uniform([-0.5, -1.0], [1.0, 1.0]), _R.uniform(-np.pi, np.pi)]) for _ in range(16)]


def params_of(footprint):
    return kernel_params(1.0, 1.5, 0.1, footprint)


def fd(fun, X, eps=1e-6):
    X = np.asarray(X, dtype=float)
    cols = []
    for k in range(X.size):
        e = np.zeros_like(X)
        e[k] = eps
        cols.append((np.asarray(fun(X + e)) - np.asarray(fun(X - e))) / (2 * eps))
    return np.stack(cols, axis=-1)


def brute_h(state, obstacles, footprint, n=20001):
    """min over circles and over a dense sampling of each segment (a disc: its centre) of |p_k - point| - R - r."""
    centres, best = footprint.centres(state), math.inf
    for o in obstacles:
        if isinstance(o, Segment):
            s = np.linspace(0.0, 1.0, n)[:, None]
            pts, R = np.array([o.x1, o.y1]) + s * np.array([o.x2 - o.x1, o.y2 - o.y1]), o.margin
        else:
            pts, R = np.array([[o.x, o.y]]), o.radius
        for (_, r), c in zip(footprint.circles, centres):
            best = min(best, float(np.min(np.hypot(*(c - pts).T))) - R - r)
    return best


def h_and_grad(X, obs, params):
    """h and dh/dX at X through the straight-away backup set (h_1 = h, mbcbf.backups.base.grad_h)."""
    grad = np.zeros(4)
    h = DEFAULT_BACKUPS[1].backup_set(np.asarray(X, dtype=float), obs, params, grad)
    return h, grad


def h_only(obs, params):
    return lambda X: np.array([h_and_grad(X, obs, params)[0]])


def region_points(seg, rng, n=40):
    """Points around a segment in its interior region, its end regions and within 1e-4 of the switching lines."""
    a, b = np.array([seg.x1, seg.y1]), np.array([seg.x2, seg.y2])
    e = (b - a) / seg.length
    normal = np.array([-e[1], e[0]])
    ts = np.concatenate([rng.uniform(0.05, 0.95, n), rng.uniform(-0.8, -0.05, n), rng.uniform(1.05, 1.8, n),
                         [1e-4, -1e-4, 1.0 - 1e-4, 1.0 + 1e-4]])
    side = rng.choice([-1.0, 1.0], ts.size) * rng.uniform(0.3, 2.0, ts.size)
    return [a + t * (b - a) + s * normal for t, s in zip(ts, side)]


# ---------------------------------------------------------------- h, its nearest point and its gradient
@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_h_matches_dense_sampling_of_the_segments(fp, rng):
    footprint = FOOTPRINTS[fp]
    obstacles = BOX + WALL + [Obstacle(0.0, -1.5, radius=0.4)]
    for _ in range(150):
        state = np.array([*rng.uniform([-1.0, -2.5], [5.0, 2.5]), rng.uniform(-math.pi, math.pi)])
        exact, ref = barrier(state, obstacles, footprint=footprint), brute_h(state, obstacles, footprint)
        assert exact <= ref + 1e-12  # the sampled minimum can only be larger ...
        assert ref - exact <= 8.0 / 20000  # ... by at most the sampling step of the longest segment
    near = nearest_point([3.0, 2.0, 0.0], BOX)  # above the box's top edge: its interior, the normal is +y
    assert near.index == 2 and near.interior and np.allclose(near.point, [3.0, 0.5])
    assert np.allclose(near.normal, [0.0, 1.0]) and near.h == pytest.approx(1.5 - 0.2)
    near = nearest_point([4.5, 1.5], BOX)  # beyond the corner (3.5, 0.5): an end region
    assert not near.interior and np.allclose(near.point, [3.5, 0.5])


@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_h_gradient_matches_finite_differences_in_every_region(fp, rng):
    params = params_of(FOOTPRINTS[fp])
    short = Segment(0.0, 0.0, 0.2, 0.3, 0.1)  # mostly end regions
    for seg in (WALL[0], BOX[1], short):
        obs = pack([seg, Obstacle(-6.0, -6.0, vx=0.2, vy=0.3, radius=0.3)])
        for p in region_points(seg, rng):
            X = np.array([p[0], p[1], rng.uniform(-math.pi, math.pi), 0.4])
            h, grad = h_and_grad(X, obs, params)
            assert h == pytest.approx(barrier(X[:3], [seg, Obstacle(-6.0 + 0.08, -6.0 + 0.12, radius=0.3)],
                                              footprint=FOOTPRINTS[fp]), abs=1e-12)
            np.testing.assert_allclose(grad, fd(h_only(obs, params), X, 1e-7)[0], atol=2e-6)


@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_gradient_where_the_nearest_wall_switches(fp, rng):
    """A room's corner (two walls meeting) and a corridor's midline: the nearest wall switches there; h is
    continuous across, and on each side its gradient is the one finite differences give."""
    params = params_of(FOOTPRINTS[fp])
    corner = [Segment(0.0, 0.0, 4.0, 0.0, 0.1), Segment(0.0, 0.0, 0.0, 4.0, 0.1)]
    for walls, points in ((corner, [np.array([s, s]) for s in rng.uniform(0.5, 2.0, 10)]),
                          (CORRIDOR, [np.array([s, 0.0]) for s in rng.uniform(0.0, 8.0, 10)])):
        obs = pack(walls)
        for p in points:
            th = rng.uniform(-math.pi, math.pi)
            # the switching line of the nearest circle: with a footprint it is shifted by that circle's offset,
            # so find it along a line through p by bisection on which wall is nearest
            direction = np.array([1.0, -1.0]) / math.sqrt(2) if walls is corner else np.array([0.0, 1.0])

            def which(s, p=p, th=th, direction=direction, obs=obs):
                return nearest_point([*(p + s * direction), th], obs, footprint=FOOTPRINTS[fp]).index

            lo, hi = -0.6, 0.6
            assert which(lo) != which(hi)
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if which(mid) == which(lo) else (lo, mid)
            sides = []
            for s in (lo - 1e-4, hi + 1e-4):
                X = np.array([*(p + s * direction), th, 0.0])
                h, grad = h_and_grad(X, obs, params)
                np.testing.assert_allclose(grad, fd(h_only(obs, params), X, 1e-7)[0], atol=2e-6)
                sides.append(h)
            assert abs(sides[0] - sides[1]) < 1e-3  # continuous across the switch (|grad| <= 1 + offset)


def test_footprint_h_depends_on_theta():
    """The GVR-Bot's three circles: end-on to a wall it reaches 0.596 m, side-on 0.30 m."""
    wall = [Segment(1.0, -5.0, 1.0, 5.0, 0.0)]
    d, r = GVR_BOT.circles[-1]
    assert barrier([0.0, 0.0, 0.0], wall, footprint=GVR_BOT) == pytest.approx(1.0 - d - r)
    assert barrier([0.0, 0.0, math.pi / 2], wall, footprint=GVR_BOT) == pytest.approx(1.0 - r)
    assert barrier([0.0, 0.0, math.pi], wall, footprint=GVR_BOT) == pytest.approx(1.0 - d - r)
    assert barrier([0.0, 0.0, 0.0], wall) == pytest.approx(1.0)  # footprint None: the point robot


def test_gvr_footprint_covers_the_hull():
    """Every point of the PackBot 510 hull (0.89 m x 0.52 m, flippers stowed), corners included, lies in a
    circle; half-width circles (0.26 at +-0.19) would leave its corners uncovered."""
    xs, ys = np.meshgrid(np.linspace(-0.445, 0.445, 179), np.linspace(-0.26, 0.26, 105))
    hull = np.stack([xs.ravel(), ys.ravel()], axis=1)

    def covered(fp):
        inside = np.zeros(len(hull), dtype=bool)
        for d, r in fp.circles:
            inside |= np.hypot(hull[:, 0] - d, hull[:, 1]) <= r + 1e-9
        return inside

    assert covered(GVR_BOT).all()
    assert not covered(Footprint(((-0.19, 0.26), (0.0, 0.26), (0.19, 0.26)))).all()
    assert GVR_BOT.reach == pytest.approx(math.hypot(0.89 / 6, 0.26) + 0.89 / 3)


# ---------------------------------------------------------------- controllers, flows, rows, with segments
SEG_SCENES = {name: pack(obs) for name, obs in SCENES.items()}


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_controller_jacobians_with_segments(bk, fp, rng):
    params = params_of(FOOTPRINTS[fp])

    def u_of(X, obs):
        u, du = np.zeros(2), np.zeros((2, 4))
        bk.control(np.asarray(X, dtype=float), obs, params, u, du)
        return u, du

    for seg in (WALL[0], BOX[0]):
        obs = pack([seg, Obstacle(-8.0, 5.0, vx=0.3, radius=0.3)])
        for p in region_points(seg, rng, n=8):
            X = np.array([p[0], p[1], rng.uniform(-math.pi, math.pi), 0.3])
            np.testing.assert_allclose(u_of(X, obs)[1], fd(lambda z, o=obs: u_of(z, o)[0], X, 1e-7), atol=2e-5)
            grad = np.zeros(4)
            bk.backup_set(X, obs, params, grad)
            ref = fd(lambda z, o=obs: np.array([bk.backup_set(z, o, params, np.zeros(4))]), X, 1e-7)[0]
            np.testing.assert_allclose(grad, ref, atol=2e-6)


def flow_of(bk, x, obs, params):
    return backup_flow(UNICYCLE.dynamics, bk.control, np.asarray(x, dtype=float), obs, params, 3.0, 60)


def smooth_along(phi, obs, params):
    """Whether k_b is smooth along the flow: the nearest obstacle never switches, nor the nearest circle
    outside a segment's interior (there n jumps; inside it n is the segment's normal for every circle)."""
    near = [nearest_point(X[:3], obs, X[3], _fp(params)) for X in phi]
    return (len({p.index for p in near}) == 1
            and all(a.circle == b.circle or (a.interior and b.interior) for a, b in zip(near, near[1:])))


def _fp(params):
    k = int(params[3])
    return Footprint(tuple((params[4 + 2 * i], params[5 + 2 * i]) for i in range(k)))


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("scene", SEG_SCENES)
@pytest.mark.parametrize("fp", ["point", "gvr"])
def test_sensitivity_with_segments_matches_finite_differences(bk, scene, fp):
    """S = dphi/dX at every sample with walls (and a moving person) and the footprint, time column included."""
    obs, params = SEG_SCENES[scene], params_of(FOOTPRINTS[fp])
    checked = 0
    for x in FLOW_STATES:
        phi, sens = flow_of(bk, x, obs, params)
        if checked == 3 or not smooth_along(phi, obs, params):
            continue  # the nearest obstacle switches along this flow: k_b jumps there, S is not the derivative
        checked += 1
        ref = fd(lambda z: flow_of(bk, z, obs, params)[0], x)
        np.testing.assert_allclose(sens[:, :, :3], ref, atol=5e-5)

        def shifted(ds, x=x):  # starting at time ds == the obstacles moved on by v ds (segments stay)
            moved = obs.copy()
            moved[:, [0, 5]] += obs[:, 2:3] * ds[0]
            moved[:, [1, 6]] += obs[:, 3:4] * ds[0]
            return flow_of(bk, x, moved, params)[0][:, :3]

        np.testing.assert_allclose(sens[:, :3, 3], fd(shifted, np.array([0.0]))[..., 0], atol=5e-5)
    assert checked >= 1


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("scene", ["wall+person", "box"])
@pytest.mark.parametrize("fp", ["point", "gvr"])
def test_rows_are_the_time_derivative_of_h_along_the_flow(bk, scene, fp):
    """G u - b = d/dt h_j(phi(tau_i, x(t)), t) + alpha h_j (every sample and obstacle), by finite differences."""
    obs, params = SEG_SCENES[scene], params_of(FOOTPRINTS[fp])
    u = np.array([0.4, -0.7])
    checked = 0
    for x in FLOW_STATES:
        phi, sens = flow_of(bk, x, obs, params)
        if checked == 2 or not smooth_along(phi, obs, params):
            continue
        G, b, hs, hb = constraint_rows(UNICYCLE.dynamics, bk.backup_set, x, phi, sens, obs, params, 1.0, 1.0)
        xdot = np.array([np.cos(x[2]) * u[0], np.sin(x[2]) * u[0], u[1]])

        def h_rows(dt, x=x, xdot=xdot):
            moved = obs.copy()
            moved[:, [0, 5]] += obs[:, 2:3] * dt
            moved[:, [1, 6]] += obs[:, 3:4] * dt
            xs = x + dt * xdot
            p, s = flow_of(bk, xs, moved, params)
            return constraint_rows(UNICYCLE.dynamics, bk.backup_set, xs, p, s, moved, params, 1.0, 1.0)[2]

        dt = 1e-6
        hdot = (h_rows(dt) - h_rows(-dt)) / (2 * dt)
        np.testing.assert_allclose(G @ u - b, hdot + hs, atol=5e-5)
        assert hb == hs[-1]
        checked += 1
    assert checked >= 1


def test_qp_with_segments_matches_brute_force(rng):
    from test_core_qp import brute_force

    for fp in (POINT, GVR_BOT):
        filt = BackupFilter(FilterConfig(footprint=fp))
        obstacles = BOX + [Obstacle(1.0, -1.5, vx=0.1, radius=0.4)]
        checked = 0
        for _ in range(10):
            x = np.array([rng.uniform(-0.5, 1.0), rng.uniform(-0.3, 0.2), rng.uniform(-np.pi, np.pi)])
            u_des = rng.uniform(-1, 1, size=2) * filt.u_max
            res = filt.filter(x, u_des, obstacles, int(rng.integers(3)))
            if not res.feasible:
                continue
            d = res.backups[res.backup]
            # rows that no admissible u can violate (b_i <= -|G_i| u_max) cannot be active: dropped before the
            # brute force enumerates all pairs of the rest
            live = d.b > -(np.abs(d.G) @ filt.u_max)
            np.testing.assert_allclose(res.u, brute_force(d.G[live], d.b[live], u_des,
                                                          weight=filt.config.input_weight), atol=1e-4)
            checked += 1
        assert checked >= 4


# ---------------------------------------------------------------- the far-obstacle skip stays exact
def _no_skip(flow, x0, obs, params, horizon, n_samples, alpha):
    return (obs,) + tuple(flow(x0, obs, params, horizon, n_samples))


def building(rng):
    """A room round the robot, far walls and boxes of a building, and people walking."""
    walls = [Segment(-1.5, -1.2, 4.0, -1.2, 0.05), Segment(4.0, -1.2, 4.0, 1.5, 0.05),
             Segment(-1.5, 1.5, 4.0, 1.5, 0.05)]
    while len(walls) < 40:
        p = rng.uniform(-30.0, 30.0, 2)
        if np.hypot(*p) > 9.0:
            a = rng.uniform(0, math.pi)
            L = rng.uniform(0.5, 6.0)
            walls.append(Segment(p[0], p[1], p[0] + L * math.cos(a), p[1] + L * math.sin(a), 0.05))
    people = [Obstacle(*rng.uniform(-20.0, 20.0, 2).tolist(), *rng.uniform(-1.0, 1.0, 2).tolist(), radius=0.3)
              for _ in range(4)] + [Obstacle(2.5, 0.3, vx=-0.4, radius=0.3)]
    obstacles = walls + people
    return [obstacles[i] for i in rng.permutation(len(obstacles))]


@pytest.mark.parametrize("fp", ["point", "gvr"])
def test_skip_is_exact_with_segments(monkeypatch, rng, fp):
    fast = BackupFilter(FilterConfig(footprint=FOOTPRINTS[fp]))
    ref = BackupFilter(FilterConfig(footprint=FOOTPRINTS[fp]))
    skipped = 0
    for _ in range(25):
        obstacles = building(rng)
        x = np.array([*rng.uniform([-0.5, -0.3], [1.5, 0.6]), rng.uniform(-np.pi, np.pi)])
        u_des = rng.uniform([-1.0, -1.5], [1.0, 1.5])
        a = fast.filter(x, u_des, obstacles, int(rng.integers(0, 3)))
        a_li = fast.least_intervention(x, u_des, obstacles)
        with monkeypatch.context() as m:
            m.setattr(filter_mod, "reachable_flow", _no_skip)
            b = ref.filter(x, u_des, obstacles, a.requested)
            b_li = ref.least_intervention(x, u_des, obstacles)
        for p, q in ((a, b), (a_li, b_li)):
            assert np.array_equal(p.u, q.u), (p.u, q.u)
            assert (p.backup, p.feasible, p.fallback, p.h) == (q.backup, q.feasible, q.fallback, q.h)
            for dp, dq in zip(p.backups, q.backups):
                assert (dp.in_ce, dp.min_h, dp.h_b) == (dq.in_ce, dq.min_h, dq.h_b)
                assert np.array_equal(dp.flow, dq.flow)
        obs = pack(obstacles)
        skipped += sum(len(obs) - reachable_flow(bk.flow, x, obs, fast._params, 3.0, 60, 1.0)[0].shape[0]
                       for bk in fast.backups)
        assert _far_mask(x, obs, fast._params, 3.0).sum() <= len(obs) - 3  # the room's walls are never skipped
    assert skipped > 0.5 * 25 * 3 * 37  # most far walls and people really were skipped


# ---------------------------------------------------------------- closed loop
def run_closed_loop(filt, x0, obstacles, u_des_of, steps, dt=0.02, sub=4):
    """Supervisor closed loop; the worst true h (footprint included) over the run, sampled between steps too."""
    sup, x, worst = Supervisor(filt), np.array(x0, dtype=float), math.inf
    fp = filt.config.footprint
    for k in range(steps):
        res = sup.step(x, u_des_of(k * dt, x), obstacles, request=k // 150 % 3, t=k * dt)
        for _ in range(sub):
            x = unicycle_step(x, res.u, dt / sub)
            worst = min(worst, barrier(x, obstacles, footprint=fp))
    return x, worst


@pytest.mark.parametrize("fp", ["point", "gvr"])
def test_closed_loop_along_a_corridor_keeps_h_nonnegative(fp):
    """A driver weaving into the walls of a 1.6 m corridor (and a person coming the other way): h >= 0 all
    along, and the robot gets down the corridor."""
    footprint = FOOTPRINTS[fp]
    obstacles = CORRIDOR + [Obstacle(9.0, 0.3, vx=-0.3, radius=0.3)]
    filt = BackupFilter(FilterConfig(footprint=footprint))

    def driver(t, x):
        return np.array([1.0, 1.5 * math.sin(0.9 * t)])

    x, worst = run_closed_loop(filt, [0.0, 0.0, 0.0], obstacles, driver, 600)
    print(f"corridor, {fp}: x = {x[0]:.2f} m after 12 s, worst h {worst:.4f} m")
    assert worst >= -1e-6


def test_closed_loop_through_a_doorway_with_the_gvr_footprint():
    """A 0.9 m doorway (interior doors are 0.8-0.9 m) in a wall across the way: with the oriented footprint
    (0.60 m wide) the robot passes it, h >= 0; the isotropic 0.45 m disc could not (0.9 < 2 x 0.45 + margins)."""
    door = [Segment(3.0, 0.45, 3.0, 5.0, 0.05), Segment(3.0, -0.45, 3.0, -5.0, 0.05)]
    filt = BackupFilter(FilterConfig(footprint=GVR_BOT))

    def driver(t, x):
        return np.array([0.6, 1.5 * (0.0 - x[1]) - 1.5 * x[2]])  # heads for the door's centre line

    x, worst = run_closed_loop(filt, [0.0, 0.1, 0.0], door, driver, 500)
    print(f"doorway: x = {x[0]:.2f} m after 10 s, worst h {worst:.4f} m")
    assert worst >= -1e-6
    assert x[0] > 4.0  # through
    assert barrier([3.0, 0.0, 0.0], door, footprint=Footprint(((0.0, 0.45),))) < 0  # the disc does not fit


# ---------------------------------------------------------------- inside a wall's margin
def test_inside_a_wall_the_fallback_never_drives_into_another_obstacle(filt):
    """A wall whose margin the robot is inside (a mapping error, a bad margin): no C_E holds x, fallback 4
    applies, and the real cone ahead keeps h >= 0 while the robot leaves the wall."""
    cone = [Obstacle(2.5, 0.0, radius=0.6)]
    ghost = Segment(-5.0, 0.2, 8.0, 0.2, margin=0.5)
    assert barrier([0.0, 0.0], [ghost]) < 0
    x, worst, fallbacks = np.zeros(3), math.inf, set()
    for _ in range(250):
        res = filt.filter(x, [1.0, 0.0], cone + [ghost], 0)
        fallbacks.add(res.fallback)
        x = unicycle_step(x, res.u, 0.02)
        worst = min(worst, barrier(x, cone))
    assert Fallback.BEST_FLOW in fallbacks
    assert worst >= 0.0


# ---------------------------------------------------------------- the default footprint is today's behaviour
def frozen_radial(X, obs):
    """Commit 91cb197's disc-only nearest obstacle (mbcbf.backups.base.radial then): n, |p - p_o|, v_o, h."""
    d = X[:2] - (obs[:, 0:2] + obs[:, 2:4] * X[3])
    dist = np.hypot(d[:, 0], d[:, 1])
    j = int(np.argmin(dist - obs[:, 4]))
    r = max(dist[j], 1e-9)
    return d[j] / r, r, obs[j, 2:4], dist[j] - obs[j, 4]


def frozen_grad_n_dot(a, da, n, dist, v):
    pa = (a - (a @ n) * n) / dist
    return np.array([pa[0], pa[1], n @ da, -(pa @ v)])


def frozen_control(i, X, obs, v_max=1.0, w_max=1.5, eps=0.1):
    n, dist, v, _ = frozen_radial(X, obs)
    q, r = np.array([math.cos(X[2]), math.sin(X[2])]), np.array([-math.sin(X[2]), math.cos(X[2])])
    du = np.zeros((2, 4))
    if i == 1:
        th = math.tanh(n @ q / eps)
        du[0] = v_max * (1 - th * th) / eps * frozen_grad_n_dot(q, r, n, dist, v)
        return np.array([v_max * th, 0.0]), du
    sign = 1.0 if i == 0 else -1.0
    th = math.tanh(n @ r / eps)
    du[1] = sign * w_max * (1 - th * th) / eps * frozen_grad_n_dot(r, -q, n, dist, v)
    return np.array([sign * v_max, sign * w_max * th]), du


def frozen_set(i, X, obs, v_max=1.0):
    n, dist, v, h = frozen_radial(X, obs)
    if i == 1:
        return h, np.array([n[0], n[1], 0.0, -(n @ v)])
    sign = 1.0 if i == 0 else -1.0
    q, r = np.array([math.cos(X[2]), math.sin(X[2])]), np.array([-math.sin(X[2]), math.cos(X[2])])
    a = sign * v_max * q - v
    return n @ a, frozen_grad_n_dot(a, sign * v_max * r, n, dist, v)


def frozen_rows(i, x0, phi, sens, obs, alpha=1.0, alpha_b=1.0):
    g = np.array([[math.cos(x0[2]), 0.0], [math.sin(x0[2]), 0.0], [0.0, 1.0], [0.0, 0.0]])
    f = np.array([0.0, 0.0, 0.0, 1.0])
    G, b, hs = [], [], []
    for X, S in zip(phi, sens):
        for o in obs:
            d = X[:2] - (o[:2] + o[2:4] * X[3])
            dist = np.hypot(*d)
            n = d / dist
            dh = np.array([n[0], n[1], 0.0, -(n @ o[2:4])])
            G.append(dh @ S @ g)
            b.append(-alpha * (dist - o[4]) - dh @ S @ f)
            hs.append(dist - o[4])
    hb, grad = frozen_set(i, phi[-1], obs)
    G.append(grad @ sens[-1] @ g)
    b.append(-alpha_b * hb - grad @ sens[-1] @ f)
    hs.append(hb)
    return np.array(G), np.array(b), np.array(hs)


def random_discs(rng):
    return [Obstacle(*rng.uniform(-3.0, 3.0, 2).tolist(), *rng.uniform(-0.4, 0.4, 2).tolist(),
                     radius=float(rng.uniform(0.5, 1.0))) for _ in range(int(rng.integers(1, 4)))]


def test_default_footprint_reproduces_the_disc_only_formulas(filt, rng):
    """The default (the point robot) gives commit 91cb197's k_b, dk_b/dX, h_b and its gradient at every flow
    point, and its BCBF rows (hence the same QP and u), h and C_E membership, on random states and discs."""
    assert filt.config.footprint == POINT
    params = filt._params
    checked = 0
    for _ in range(40):
        obstacles = random_discs(rng)
        obs = pack(obstacles)
        x = np.array([*rng.uniform(-4.0, 4.0, 2), rng.uniform(-math.pi, math.pi)])
        if barrier(x, obstacles) < 0.05:
            continue
        checked += 1
        assert barrier(x, obstacles) == pytest.approx(frozen_radial(np.append(x, 0.0), obs)[3], abs=1e-12)
        for i, bk in enumerate(PAPER_SET):  # the frozen copy is of the paper's three (k_b3 is new: test_core_stop)
            phi, sens = flow_of(bk, x, obs, params)
            for X in phi[::7]:
                u, du = np.zeros(2), np.zeros((2, 4))
                bk.control(X.copy(), obs, params, u, du)
                ref_u, ref_du = frozen_control(i, X, obs)
                np.testing.assert_allclose(u, ref_u, rtol=1e-12, atol=1e-12)
                np.testing.assert_allclose(du, ref_du, rtol=1e-9, atol=1e-9)
                grad = np.zeros(4)
                hb = bk.backup_set(X.copy(), obs, params, grad)
                ref_hb, ref_grad = frozen_set(i, X, obs)
                assert hb == pytest.approx(ref_hb, abs=1e-12)
                np.testing.assert_allclose(grad, ref_grad, atol=1e-9)
            G, b, hs, _ = bk.rows(x, phi, sens, obs, params, 1.0, 1.0)
            ref = frozen_rows(i, x, phi, sens, obs)
            np.testing.assert_allclose(G, ref[0], rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(b, ref[1], rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(hs, ref[2], atol=1e-12)
    assert checked >= 25


def test_disc_footprint_with_reduced_radii_is_the_same_filter(filt, rng):
    """One circle of radius 0.45 at offset 0 with every radius reduced by 0.45 gives the same u and h as the
    point robot with today's radii (buffer included)."""
    disc = BackupFilter(FilterConfig(footprint=Footprint(((0.0, 0.45),))))
    for _ in range(40):
        obstacles = random_discs(rng)
        shrunk = [Obstacle(o.x, o.y, o.vx, o.vy, o.radius - 0.45) for o in obstacles]
        x = np.array([*rng.uniform(-4.0, 4.0, 2), rng.uniform(-math.pi, math.pi)])
        u_des = rng.uniform([-1.0, -1.5], [1.0, 1.5])
        a, b = filt.filter(x, u_des, obstacles, 0), disc.filter(x, u_des, shrunk, 0)
        np.testing.assert_allclose(a.u, b.u, atol=1e-7)
        assert a.h == pytest.approx(b.h, abs=1e-12) and (a.backup, a.fallback) == (b.backup, b.fallback)


# ---------------------------------------------------------------- config
def test_footprint_config_from_yaml_and_bad_values(tmp_path):
    cfg = FilterConfig.from_dict({"footprint": [[-0.19, 0.26], [0.0, 0.26], [0.19, 0.26]]})
    assert cfg.footprint == Footprint(((-0.19, 0.26), (0.0, 0.26), (0.19, 0.26)))
    assert FilterConfig.from_dict({"footprint": [list(c) for c in GVR_BOT.circles]}).footprint == GVR_BOT
    assert FilterConfig.from_yaml("config/default.yaml").footprint == FilterConfig().footprint
    for bad in ([], [[0.0]], [[0.0, -0.1]], [[math.nan, 0.2]], "big", 3):
        with pytest.raises(ValueError, match="footprint"):
            FilterConfig(footprint=bad)


def test_intention_features_see_the_nearest_point_of_a_wall():
    """The features' obstacle point and h come from the one nearest_point: with a wall beside a disc, the wall's
    nearest point (not its first end point) is the obstacle seen from the robot."""
    from mbcbf.intention.config import FeatureConfig
    from mbcbf.intention.features import features

    wall = Segment(-3.0, 1.0, 5.0, 1.0, margin=0.2)
    cone = Obstacle(4.0, -2.0, radius=0.6)
    pose, vel, u = np.array([0.5, 0.0, 0.0, 0.0]), np.zeros(4), np.array([1.0, 0.0])
    g = features(pose, vel, u, [cone, wall], FeatureConfig())
    assert g[0] == pytest.approx(0.0) and g[1] == pytest.approx(1.0)  # straight to the left, 1 m
    assert g[10] == pytest.approx(1.0 - 0.2)  # h: the perpendicular distance minus the margin
    x_g = unicycle_step([0.5, 0.0, 0.0], u, FeatureConfig().goal_horizon)
    assert g[11] == pytest.approx(min(barrier(x_g, [cone, wall]), FeatureConfig().h_clip))
    disc_only = features(pose, vel, u, [cone], FeatureConfig())
    assert disc_only[10] == pytest.approx(math.hypot(3.5, 2.0) - 0.6)
