"""k_b3 stop: its backup set against a brute-force reference, its invariance, its exact obstacle skip, its place
in the fallback order, and closed loops in a corridor with walls of discs (issue 18)."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor, barrier
from mbcbf.backups import PAPER_BACKUPS, STOP, backup_set
from mbcbf.backups.stop import flow_b3, rows_b3, set_b3
from mbcbf.filter import BackupDiagnostics, _flow_minima
from mbcbf.obstacles import pack
from mbcbf.plant import unicycle_step

PARAMS = np.array([1.0, 1.5, 0.1])
PAPER = FilterConfig(backups=PAPER_BACKUPS)


def h3(X, obs):
    return set_b3(np.asarray(X, dtype=float), obs, PARAMS, np.zeros(4))


def brute_h3(X, obs, horizon=80.0, n=800001):
    """min over t in [s, s + horizon] (grid) of min_j |p - p_j(t)| - R_j."""
    t = X[3] + np.linspace(0.0, horizon, n)
    dx = X[0] - (obs[:, 0][:, None] + obs[:, 2][:, None] * t)
    dy = X[1] - (obs[:, 1][:, None] + obs[:, 3][:, None] * t)
    return float((np.hypot(dx, dy) - obs[:, 4][:, None]).min())


def random_scene(rng, n_obs):
    obs = []
    for _ in range(n_obs):
        moving = rng.random() < 0.7
        speed, heading = rng.uniform(0.3, 1.4), rng.uniform(-math.pi, math.pi)
        v = (speed * math.cos(heading), speed * math.sin(heading)) if moving else (0.0, 0.0)
        obs.append(Obstacle(rng.uniform(-6, 6), rng.uniform(-6, 6), float(v[0]), float(v[1]), rng.uniform(0.3, 0.9)))
    return pack(obs)


def test_h3_is_the_smallest_future_clearance_of_a_standing_robot(rng):
    """h_3(X) = min over t >= s of h(p, t), against a fine time grid (people at 0.3-1.4 m/s within 17 m: t* < 60 s)."""
    for _ in range(40):
        obs = random_scene(rng, int(rng.integers(1, 4)))
        X = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0, 2)])
        assert h3(X, obs) == pytest.approx(brute_h3(X, obs), abs=2e-4)


def test_h3_is_forward_invariant_under_stop_and_inside_the_safe_set(rng):
    """C_B^3 in C_S (h_3 <= h) and h_3 never decreases while the robot stands (only time moves)."""
    for _ in range(40):
        obs = random_scene(rng, int(rng.integers(1, 4)))
        X = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), 0.3, 0.0])
        values = [h3(X + [0.0, 0.0, 0.0, r], obs) for r in np.linspace(0.0, 20.0, 201)]
        assert np.all(np.diff(values) >= -1e-12)
        h_now = min(math.hypot(X[0] - o[0], X[1] - o[1]) - o[4] for o in obs)
        assert values[0] <= h_now + 1e-12


def test_h3_cases():
    """Static: h; walking straight at the robot: -R however far; walking past: the closest approach; leaving: h."""
    x = np.array([0.0, 0.0, 0.0, 0.0])
    assert h3(x, pack([Obstacle(3.0, 0.0, radius=0.6)])) == pytest.approx(2.4)
    assert h3(x, pack([Obstacle(30.0, 0.0, vx=-0.5, radius=0.7)])) == pytest.approx(-0.7)
    assert h3(x, pack([Obstacle(5.0, 1.5, vx=-0.5, radius=0.7)])) == pytest.approx(0.8)
    assert h3(x, pack([Obstacle(3.0, 0.0, vx=0.5, radius=0.7)])) == pytest.approx(2.3)
    # several obstacles: a person who is not the nearest obstacle still counts
    two = pack([Obstacle(0.0, 1.0, radius=0.5), Obstacle(20.0, 0.0, vx=-1.0, radius=0.7)])
    assert h3(x, two) == pytest.approx(-0.7)


def test_stop_flow_stands_and_its_rows_are_the_plain_cbf_rows():
    obs = pack([Obstacle(2.0, 0.5, radius=0.6), Obstacle(-1.0, 2.0, vx=0.3, vy=-0.2, radius=0.7)])
    x = np.array([0.2, -0.1, 0.4])
    phi, sens = flow_b3(x, obs, PARAMS, 3.0, 60)
    np.testing.assert_allclose(phi[:, :3], np.tile(x, (61, 1)), atol=1e-12)
    np.testing.assert_allclose(phi[:, 3], np.linspace(0, 3, 61), atol=1e-12)
    np.testing.assert_allclose(sens, np.tile(np.eye(4), (61, 1, 1)), atol=1e-12)
    G, b, hs, hb = rows_b3(x, phi, sens, obs, PARAMS, 1.0, 1.0)
    q = np.array([math.cos(x[2]), math.sin(x[2])])
    for i, tau in enumerate(np.linspace(0, 3, 61)):  # rows (n_j . q) v >= -alpha h_j(p, tau) + n_j . v_j
        for j in range(2):
            d = x[:2] - (obs[j, :2] + obs[j, 2:4] * tau)
            n = d / np.linalg.norm(d)
            row = 2 * i + j
            np.testing.assert_allclose(G[row], [n @ q, 0.0], atol=1e-12)
            assert b[row] == pytest.approx(-(np.linalg.norm(d) - obs[j, 4]) + n @ obs[j, 2:4])
    assert hb == pytest.approx(h3(phi[-1], obs))


# ---------------------------------------------------------------- a corridor of discs, as in issue 18
def wall_discs(width, x0=-2.0, x1=14.0, spacing=0.1, radius=0.5):
    xs = np.arange(x0, x1 + 1e-9, spacing)
    return [Obstacle(float(x), s * width / 2, radius=radius) for s in (1.0, -1.0) for x in xs]


def full_diagnostics(filt, x, obs, index):
    """BackupDiagnostics of k_b3 with every obstacle (no skip): the reference of the exact skip."""
    c = filt.config
    phi, sens = flow_b3(x, obs, filt._params, c.horizon, c.n_samples)
    G, b, hs, hb = rows_b3(x, phi, sens, obs, filt._params, c.alpha, c.alpha_b)
    min_h, h_x = _flow_minima(hs, obs.shape[0])
    in_ce = bool(min_h >= -c.membership_tol and hb >= -c.membership_tol)
    return BackupDiagnostics(index, in_ce, min_h, float(hb), phi[:, :3], G, b, h_x)


def test_the_skip_of_far_obstacles_is_exact(filt, rng):
    """C_E^3 membership, min h, h_b and the QP's u are those computed with every obstacle."""
    people = [Obstacle(6.0, 0.2, vx=-0.6, radius=0.7), Obstacle(-4.0, -0.1, vx=0.2, radius=0.7),
              Obstacle(9.0, 3.0, vy=-0.4, radius=0.7)]
    k = filt.backups.index(STOP)
    for scene in (wall_discs(1.6), wall_discs(1.6) + people, wall_discs(2.4) + people[1:]):
        obs = pack(scene)
        skipped = 0
        for _ in range(15):
            x = np.array([rng.uniform(0, 10), rng.uniform(-0.4, 0.4), rng.uniform(-3.2, 3.2)])
            if barrier(x, scene) <= 0:
                continue
            u_des = rng.uniform([-1, -1.5], [1, 1.5])
            d = filt.diagnose(x, obs, k)
            ref = full_diagnostics(filt, x, obs, k)
            skipped += d.G.shape[0] < ref.G.shape[0]
            assert (d.in_ce, d.min_h, d.h_x) == (ref.in_ce, pytest.approx(ref.min_h), pytest.approx(ref.h_x))
            assert d.h_b == pytest.approx(ref.h_b)
            a, r = filt.solve(d, u_des), filt.solve(ref, u_des)
            assert a.solved == r.solved
            if a.solved:
                np.testing.assert_allclose(a.u, r.u, atol=1e-7)
        assert skipped  # the skip did leave something out (else this test checks nothing)


def test_stop_comes_after_every_evasive_backup(rng):
    """Where an evasive backup's C_E holds x and its QP solves, four backups give the paper's three's answer;
    where none does, k_b3 is used when C_E^3 holds x (open field: one disc, some moving)."""
    four, three = BackupFilter(FilterConfig()), BackupFilter(PAPER)
    used_stop, corridor = 0, wall_discs(1.3, -1.0, 4.0)
    for k in range(140):
        if k < 100:  # open field
            scene = [Obstacle(rng.uniform(1.0, 3.0), rng.uniform(-1, 1),
                              *(rng.uniform(-0.5, 0.5, 2) * (rng.random() < 0.4)), radius=rng.uniform(0.5, 0.8))]
        else:  # the 1.3 m corridor, where the evasive sets are nearly empty
            scene = corridor
        x = np.array([rng.uniform(0.0, 2.0) if k >= 100 else 0.0, rng.uniform(-0.1, 0.1) if k >= 100
                      else rng.uniform(-0.5, 0.5), rng.uniform(-3.2, 3.2)])
        if barrier(x, scene) <= 0.02:
            continue
        u_des, req, prefer = rng.uniform([-1, -1.5], [1, 1.5]), int(rng.integers(3)), int(rng.integers(4))
        r4, r3 = four.filter(x, u_des, scene, req, prefer=prefer), three.filter(x, u_des, scene, req,
                                                                                 prefer=prefer if prefer < 3 else None)
        l4, l3 = four.least_intervention(x, u_des, scene), three.least_intervention(x, u_des, scene)
        for r4_, r3_ in ((r4, r3), (l4, l3)):
            if r3_.feasible:
                assert r4_.backup == r3_.backup
                np.testing.assert_allclose(r4_.u, r3_.u, atol=1e-9)
            elif r4_.backups[3].in_ce:
                assert r4_.backup == 3 and r4_.feasible
                used_stop += 1
    assert used_stop  # some states are in no evasive C_E, and stop held them


def test_holding_last_false_makes_stop_one_more_backup(rng):
    """holding_last: false -- least intervention over all four: never a larger objective than over the evasive
    three, and k_b3 wherever its QP changes u_des least."""
    last, equal = BackupFilter(), BackupFilter(FilterConfig(holding_last=False))
    corridor, picked = wall_discs(1.6, -1.0, 4.0), 0
    for _ in range(12):
        x = np.array([rng.uniform(0.0, 2.0), rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3)])
        u_des = np.array([rng.uniform(0.5, 1.0), rng.uniform(-1.0, 1.0)])
        a, b = last.least_intervention(x, u_des, corridor), equal.least_intervention(x, u_des, corridor)
        if a.feasible and b.feasible:
            assert last._objective(b.u, u_des) <= last._objective(a.u, u_des) + 1e-9
        picked += b.backup == 3
    assert picked


def test_a_stop_preferred_by_the_supervisor_does_not_jump_the_evasive_queue(filt):
    """prefer = the active backup; a holding one is still tried after every evasive backup."""
    cone = [Obstacle(3.0, 0.0, radius=0.6)]
    x = [1.8, 0.0, 0.0]  # pointing at the cone's centre: not in C_E^0 (the paper's pitfall)
    res = filt.filter(x, [0.3, 0.0], cone, 0, prefer=3)
    assert not res.backups[0].in_ce and res.backup in (1, 2)


def test_backup_set_config():
    assert FilterConfig().backups == PAPER_BACKUPS + ("stop",) and FilterConfig().holding_last
    with pytest.raises(TypeError, match="holding_last"):
        FilterConfig(holding_last="yes")
    assert BackupFilter(PAPER).n_backups == 3 and BackupFilter(PAPER).holding == ()
    assert BackupFilter().holding == (3,)
    with pytest.raises(ValueError, match="start with the paper's"):
        backup_set(["stop", "turn_away", "straight_away", "turn_toward_reverse"])
    with pytest.raises(ValueError, match="unknown backups"):
        backup_set(list(PAPER_BACKUPS) + ["brake"])
    with pytest.raises(ValueError, match="repeat"):
        backup_set(list(PAPER_BACKUPS) + ["stop", "stop"])
    with pytest.raises(ValueError, match="non-empty list"):
        FilterConfig(backups="stop")


def test_learned_selector_outputs_must_be_the_evasive_backups():
    from mbcbf.intention.model import ModelLoadError
    from mbcbf.intention.training.selector import check_outputs

    check_outputs(3, BackupFilter())
    check_outputs(3, BackupFilter(PAPER))
    with pytest.raises(ModelLoadError):
        check_outputs(4, BackupFilter())  # an output for k_b3 would be a request for stop
    with pytest.raises(ModelLoadError):
        check_outputs(4, BackupFilter(PAPER))


def run(sup, x, scene_at, u_des, seconds, rate=50.0):
    """Closed loop of a unicycle under the supervisor; (states, results, true h per step)."""
    dt, x = 1.0 / rate, np.array(x, dtype=float)
    states, results, hs = [], [], []
    for k in range(int(seconds * rate)):
        t = k * dt
        obstacles = scene_at(t)
        res = sup.step(x, u_des(t, x), obstacles, request=0, t=t)
        hs.append(barrier(x, obstacles))
        states.append(x.copy())
        results.append(res)
        x = unicycle_step(x, res.u, dt)
    return np.array(states), results, np.array(hs)


def test_corridor_drive_with_stop_is_safe():
    """The issue's 1.3 m corridor (discs of 5 cm + 0.45 m every 0.1 m), a driver down the centre line: with the
    four backups the robot drives on (k_b3 among the backups used) and the true h stays >= 0.  (Blocked shares
    over the issue's 12 m runs: scripts/corridor_backups.py, docs/backups.md.)"""
    walls = wall_discs(1.3, -1.0, 5.0)
    go = lambda t, x: np.array([0.8, -1.0 * x[1] - 1.5 * x[2]])  # noqa: E731  down the centre line
    states, results, hs = run(Supervisor(BackupFilter()), [0.0, 0.0, 0.0], lambda t: walls, go, 3.0)
    assert hs.min() >= 0.0
    assert states[-1, 0] > 1.2
    assert any(r.backup == 3 for r in results)


def test_a_person_walking_at_a_standing_robot_in_a_corridor_is_evaded():
    """2.4 m corridor of wall discs; the driver lets go (u_des = 0); a person (R = 0.7 m) walks down the middle
    at the robot at 0.6 m/s and cannot pass.  Standing is no way out (C_E^3 never holds x: h_3 < 0 however far
    the person is), so the filter must use the evasive backups: the robot backs off ahead of the person, and the
    true h (walls and person) stays >= 0."""
    walls = wall_discs(2.4, -5.0, 7.0)
    person = Obstacle(6.0, 0.0, vx=-0.6, radius=0.7)
    states, results, hs = run(Supervisor(BackupFilter()), [0.0, 0.0, 0.0], lambda t: walls + [person.at(t)],
                              lambda t, x: np.zeros(2), 12.0)
    assert hs.min() >= 0.0
    assert not any(r.backups[3].in_ce for r in results)
    assert {r.backup for r in results} <= {0, 1, 2}
    assert states[-1, 0] < -1.5  # it did back off (the person reached x = -1.2)


def test_stop_is_available_while_people_walk_away():
    """The same corridor: a person walking away (ahead or behind) leaves C_E^3 holding the standing robot; one
    walking toward it does not, however far away."""
    walls = wall_discs(2.4, -5.0, 7.0)
    four, x = BackupFilter(), np.array([0.0, 0.0, 0.0])
    cases = ((Obstacle(3.0, 0.0, vx=0.6, radius=0.7), True), (Obstacle(-3.0, 0.0, vx=-0.6, radius=0.7), True),
             (Obstacle(6.5, 0.0, vx=-0.6, radius=0.7), False), (Obstacle(-4.5, 0.1, vx=0.3, radius=0.7), False))
    assert four.in_backup_set(x, walls, 3)
    for person, expected in cases:
        assert four.in_backup_set(x, walls + [person], 3) == expected


def test_h3_with_walls_and_a_footprint_against_brute_force_and_finite_differences(rng):
    """k_b3's set with the GVR-Bot footprint, a wall segment and people: h_3 equals the brute-force minimum over
    footprint circles, the wall's points (dense) and future times (grid), and its gradient matches central finite
    differences away from the switching lines."""
    from mbcbf.footprint import GVR_BOT, kernel_params
    from mbcbf.obstacles import Segment

    params = kernel_params(1.0, 1.5, 0.1, GVR_BOT)
    circles = GVR_BOT.circles
    checked = 0
    for _ in range(60):
        wall = Segment(rng.uniform(-4, -1), rng.uniform(1, 3), rng.uniform(1, 4), rng.uniform(1, 3), 0.05)
        people = [Obstacle(rng.uniform(-5, 5), rng.uniform(-5, -1), rng.uniform(-1, 1), rng.uniform(-1, 1), 0.3)]
        obs = pack([wall] + people)
        X = np.array([rng.uniform(-1, 1), rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi), 0.0])
        got = set_b3(X, obs, params, np.zeros(4))
        ts = np.linspace(0.0, 40.0, 40001)
        u = np.linspace(0.0, 1.0, 4001)
        best = math.inf
        for d, r in circles:
            px, py = X[0] + d * math.cos(X[2]), X[1] + d * math.sin(X[2])
            wx, wy = wall.x1 + u * (wall.x2 - wall.x1), wall.y1 + u * (wall.y2 - wall.y1)
            best = min(best, float(np.hypot(px - wx, py - wy).min()) - wall.margin - r)
            for o in people:
                best = min(best, float(np.hypot(px - o.x - o.vx * ts, py - o.y - o.vy * ts).min()) - o.radius - r)
        assert got == pytest.approx(best, abs=2e-3)
        grad = np.zeros(4)
        set_b3(X, obs, params, grad)
        step, fd = 1e-6, np.zeros(4)
        for a in range(4):
            e = np.zeros(4)
            e[a] = step
            fd[a] = (set_b3(X + e, obs, params, np.zeros(4)) - set_b3(X - e, obs, params, np.zeros(4))) / (2 * step)
        checked += bool(np.allclose(fd, grad, atol=1e-5))  # off the switching lines (most random states)
    assert checked >= 50, checked  # a switch of the minimising circle/obstacle/case within 1e-6 is rare
