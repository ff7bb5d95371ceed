"""The per-step kernels' speed paths held to the plain paths they replace (issue 18: a building at 50 Hz).

- the paper's flows (k_b0-k_b2), which give the controller only the obstacles that can be the nearest
  (mbcbf.reach.near_candidates), against mbcbf.flow.backup_flow on every obstacle, bit for bit;
- k_b4's flow on its candidates (mbcbf.backups.sidestep.candidates) likewise, and its input on them at states
  within the budget;
- k_b3's written-out flow against backup_flow of u = 0, bit for bit;
- the BCBF rows and h_each (their circle loops written out; the rows reuse a standing pose's static h) against
  obstacle_h per obstacle, and fallback 4's minima along a flow (mbcbf.reach.split_minima) against h_each;
- the QP's first working set (mbcbf.working_set._smallest) against a sort;
- the whole filter step with the speed paths against the same filter on the plain flows: FilterResult equal.
No timings here (make bench prints them).
"""
import math
from dataclasses import replace

import numpy as np
import pytest
from numba import njit

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.backups import STOP, STRAIGHT_AWAY, TURN_AWAY, TURN_TOWARD_REVERSE
from mbcbf.backups.sidestep import candidates, control_b4, flow_b4
from mbcbf.backups.stop import control_b3, flow_b3
from mbcbf.backups.straight_away import control_b1, flow_b1, set_b1
from mbcbf.backups.turn_away import control_b0, control_b2, flow_b0, flow_b2
from mbcbf.config import SidestepConfig
from mbcbf.filter import _with_moving
from mbcbf.flow import backup_flow, constraint_rows
from mbcbf.footprint import GVR_BOT, POINT, kernel_params
from mbcbf.obstacles import OVX, OVY, Segment, _nearest_at, h_each, obstacle_h, pack
from mbcbf.plant import unicycle
from mbcbf.reach import BUDGET_DIST, BUDGET_TIME, near_candidates, split_minima
from mbcbf.working_set import _smallest

PARAMS = {"point": kernel_params(1.0, 1.5, 0.1, POINT), "gvr": kernel_params(1.0, 1.5, 0.1, GVR_BOT)}
PAPER_BACKUPS = ("turn_away", "straight_away", "turn_toward_reverse")


def _plain(control):
    """The flow of ``control`` on every obstacle (no nearest-pair pruning): the reference of the fast flows."""

    @njit
    def flow(x0, obs, params, horizon, n):
        return backup_flow(unicycle, control, x0, obs, params, horizon, n, False)

    return flow


_plain_b0, _plain_b1, _plain_b2, _plain_b3, _plain_b4 = (
    _plain(c) for c in (control_b0, control_b1, control_b2, control_b3, control_b4))


FLOWS = [(flow_b0, _plain_b0), (flow_b1, _plain_b1), (flow_b2, _plain_b2)]


def building_scene(rng, n_walls=30, n_people=5):
    """A corridor of wall pieces (touching ends, as maps give them), random segments and walking people."""
    obs = []
    for y in (-0.8, 0.8):
        obs += [Segment(x, y, x + 2.0, y, margin=0.05) for x in range(-4, 8, 2)]
    for _ in range(n_walls - len(obs)):
        a = rng.uniform(-6, 6, 2)
        t = rng.uniform(-math.pi, math.pi)
        obs.append(Segment(*a, *(a + rng.uniform(0.3, 3.0) * np.array([math.cos(t), math.sin(t)])),
                           margin=rng.uniform(0.0, 0.5)))
    for _ in range(n_people):
        obs.append(Obstacle(*rng.uniform(-5, 5, 2), *rng.uniform(-0.8, 0.8, 2), radius=rng.uniform(0.2, 0.8)))
    order = rng.permutation(len(obs))
    return pack([obs[i] for i in order])


def random_state(rng):
    return np.array([rng.uniform(-3, 3), rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi)])


@pytest.mark.parametrize("fp", sorted(PARAMS))
def test_paper_flows_on_the_nearest_candidates_equal_the_flows_on_every_obstacle(fp, rng):
    params = PARAMS[fp]
    for _ in range(12):
        obs, x = building_scene(rng), random_state(rng)
        for fast, plain in FLOWS:
            phi, sens = fast(x, obs, params, 3.0, 60)
            ref_phi, ref_sens = plain(x, obs, params, 3.0, 60)
            np.testing.assert_array_equal(phi, ref_phi)
            np.testing.assert_array_equal(sens, ref_sens)


def test_near_candidates_hold_the_nearest_pair_within_the_budget(rng):
    """nearest over the candidates of X is nearest over every obstacle at states Y within the budget of X."""
    for params in PARAMS.values():
        off = max(abs(d) for d in params[4::2][:int(params[3])])
        for _ in range(40):
            obs = building_scene(rng)
            X = np.append(random_state(rng), rng.uniform(0, 2))
            cand, scratch = np.empty_like(obs), np.empty(len(obs))
            m = near_candidates(X, obs, params, scratch, cand)
            assert 1 <= m <= len(obs)
            for _ in range(20):
                step, turn = rng.uniform(0, 1) * BUDGET_DIST, rng.uniform(-1, 1)
                dth = 0.0 if off == 0 else turn * (BUDGET_DIST - step) / off
                a = rng.uniform(-math.pi, math.pi)
                Y = X + [step * math.cos(a), step * math.sin(a), dth, rng.uniform(-1, 1) * BUDGET_TIME]
                j, *near = _nearest_at(Y, obs, params)
                jc, *near_c = _nearest_at(Y, cand[:m], params)
                assert near_c == near and np.array_equal(cand[jc], obs[j])


def _sidestep_params(footprint, direction):
    """The kernels' vector with k_b4's tunables, direction "ahead" (1) or "away" (0), as BackupFilter builds it."""
    values = list(SidestepConfig().kernel_values())
    values[-1] = direction
    return kernel_params(1.0, 1.5, 0.1, footprint, values)


SIDESTEP_PARAMS = {f"{fp}-{d}": _sidestep_params(f, v) for fp, f in (("point", POINT), ("gvr", GVR_BOT))
                   for d, v in (("ahead", 1.0), ("away", 0.0))}


def sidestep_scene(rng):
    """building_scene plus standing discs (stools) and people walking along the corridor and across it, near the
    robot: what k_b4's three readers of the obstacles (h3_min, far_clearance, free_side's rays) see."""
    obs = list(building_scene(rng, n_walls=24, n_people=2))
    for _ in range(4):
        obs.append(pack([Obstacle(*rng.uniform([-3, -0.7], [3, 0.7]), radius=rng.uniform(0.1, 0.3))])[0])
    for _ in range(3):
        along = rng.random() < 0.7
        v = rng.choice([-1, 1]) * rng.uniform(0.2, 0.9)
        vx, vy = (v, rng.uniform(-0.05, 0.05)) if along else (rng.uniform(-0.05, 0.05), v)
        obs.append(pack([Obstacle(*rng.uniform([-3, -0.5], [3, 0.5]), vx, vy, radius=rng.uniform(0.25, 0.4))])[0])
    return np.array([obs[i] for i in rng.permutation(len(obs))])


@pytest.mark.parametrize("key", sorted(SIDESTEP_PARAMS))
def test_sidestep_flow_on_its_candidates_equals_the_flow_on_every_obstacle(key, rng):
    params = SIDESTEP_PARAMS[key]
    for _ in range(15):
        obs, x = sidestep_scene(rng), random_state(rng)
        phi, sens = flow_b4(x, obs, params, 3.0, 60)
        ref_phi, ref_sens = _plain_b4(x, obs, params, 3.0, 60)
        np.testing.assert_array_equal(phi, ref_phi)
        np.testing.assert_array_equal(sens, ref_sens)


@pytest.mark.parametrize("key", sorted(SIDESTEP_PARAMS))
def test_sidestep_candidates_hold_its_input_within_the_budget(key, rng):
    """control_b4 on the candidates of X gives u and du of control_b4 on every obstacle, bit for bit, at states Y
    within the budget of X; and the candidates do leave obstacles out (else the test would hold trivially)."""
    params = SIDESTEP_PARAMS[key]
    off = max(abs(d) for d in params[4::2][:int(params[3])])
    kept = []
    for _ in range(40):
        obs = sidestep_scene(rng)
        X = np.append(random_state(rng), rng.uniform(0, 2))
        cand, scratch = np.empty_like(obs), np.empty(len(obs))
        m = candidates(X, obs, params, scratch, cand)
        kept.append(m / len(obs))
        moving = (obs[:, OVX] != 0.0) | (obs[:, OVY] != 0.0)
        assert m >= moving.sum()
        for _ in range(20):
            step, turn = rng.uniform(0, 1) * BUDGET_DIST, rng.uniform(-1, 1)
            dth = 0.0 if off == 0 else turn * (BUDGET_DIST - step) / off
            a = rng.uniform(-math.pi, math.pi)
            Y = X + [step * math.cos(a), step * math.sin(a), dth, rng.uniform(-1, 1) * BUDGET_TIME]
            u, du, uc, duc = np.zeros(2), np.zeros((2, 4)), np.zeros(2), np.zeros((2, 4))
            control_b4(Y, obs, params, u, du)
            control_b4(Y, cand[:m], params, uc, duc)
            np.testing.assert_array_equal(uc, u)
            np.testing.assert_array_equal(duc, du)
    assert np.mean(kept) < 0.8


def test_sidestep_candidates_keep_every_obstacle_at_a_nan_state(rng):
    obs = sidestep_scene(rng)
    cand, scratch = np.empty_like(obs), np.empty(len(obs))
    X = np.array([np.nan, 0.0, 0.0, 0.0])
    assert candidates(X, obs, SIDESTEP_PARAMS["gvr-ahead"], scratch, cand) == len(obs)
    np.testing.assert_array_equal(cand, obs)


def test_with_moving_adds_the_moving_rows_a_subset_lacks(rng):
    """filter._with_moving against the row-by-row reference, on subsets of scenes with repeated moving rows."""
    for _ in range(200):
        every = sidestep_scene(rng)
        if rng.random() < 0.3:  # two identical people
            every = np.vstack([every, every[(every[:, OVX] != 0.0)][:1]])
        used = every[rng.random(len(every)) < rng.uniform(0.2, 1.0)]
        seen = {r.tobytes() for r in used}
        extra = [r for r in every[(every[:, OVX] != 0.0) | (every[:, OVY] != 0.0)] if r.tobytes() not in seen]
        want = np.vstack([used, np.array(extra)]) if extra else used
        np.testing.assert_array_equal(_with_moving(used, every), want)


def test_stop_flow_is_backup_flow_of_u_zero(rng):
    for params in PARAMS.values():
        for n in (1, 7, 60):
            x = random_state(rng)
            phi, sens = flow_b3(x, np.zeros((0, 7)), params, 3.0, n)
            ref_phi, ref_sens = _plain_b3(x, np.zeros((0, 7)), params, 3.0, n)
            np.testing.assert_array_equal(phi, ref_phi)
            np.testing.assert_array_equal(sens, ref_sens)


def reference_rows(x0, phi, sens, obs, params, alpha):
    """The flow rows from obstacle_h per (sample, obstacle) and dh/dX . S [g(x0); 0], dh/dX . S [0, 0, 0, 1]."""
    g = np.array([[math.cos(x0[2]), 0.0], [math.sin(x0[2]), 0.0], [0.0, 1.0], [0.0, 0.0]])
    G, b, hs = [], [], []
    for X, S in zip(phi, sens):
        c, s = math.cos(X[2]), math.sin(X[2])
        for j in range(len(obs)):
            h, dx, dy, dist, k, _ = obstacle_h(X, c, s, obs, params, j)
            n = np.array([dx, dy]) / dist
            off = params[4 + 2 * k]  # d_k
            dh = np.array([n[0], n[1], off * (n[1] * c - n[0] * s), -(n[0] * obs[j, OVX] + n[1] * obs[j, OVY])])
            G.append(dh @ S @ g)
            b.append(-alpha * h - dh @ S[:, 3])
            hs.append(h)
    return np.array(G), np.array(b), np.array(hs)


@pytest.mark.parametrize("fp", sorted(PARAMS))
@pytest.mark.parametrize("flow", [flow_b1, flow_b3], ids=["straight_away", "stop"])
def test_constraint_rows_equal_the_rows_of_obstacle_h_per_obstacle(fp, flow, rng):
    """Along a moving flow, and along k_b3's standing one (where a static obstacle's h is reused)."""
    params = PARAMS[fp]
    for _ in range(6):
        obs, x = building_scene(rng, 12, 3), random_state(rng)
        phi, sens = flow(x, obs, params, 3.0, 20)
        G, b, hs, hb = constraint_rows(unicycle, set_b1, x, phi, sens, obs, params, 1.0, 1.0)
        ref_G, ref_b, ref_hs = reference_rows(x, phi, sens, obs, params, 1.0)
        np.testing.assert_allclose(hs[:-1], ref_hs, rtol=0, atol=1e-12)
        np.testing.assert_allclose(G[:-1], ref_G, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(b[:-1], ref_b, rtol=1e-12, atol=1e-12)


def test_h_each_equals_obstacle_h_per_obstacle(rng):
    for params in PARAMS.values():
        obs = building_scene(rng)
        states = np.array([np.append(random_state(rng), t) for t in np.linspace(0.0, 3.0, 15)])
        ref = np.array([[obstacle_h(X, math.cos(X[2]), math.sin(X[2]), obs, params, j)[0] for j in range(len(obs))]
                        for X in states])
        # obstacle_h compiled on its own may contract a multiply-add differently: 1e-12, not bit for bit
        np.testing.assert_allclose(h_each(states[:, :3], states[:, 3], obs, params), ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("fp", sorted(PARAMS))
def test_split_minima_are_the_minima_of_every_pair_along_the_flows(fp, rng):
    """Along each backup's flow (k_b3's stands) and over random groups: the minima of h_each, exactly."""
    params = PARAMS[fp]
    for _ in range(8):
        obs, x = building_scene(rng), random_state(rng)
        inside = rng.random(len(obs)) < rng.choice([0.0, 0.2, 1.0])
        for flow in (flow_b0, flow_b1, flow_b2, flow_b3):
            phi, _ = flow(x, obs, params, 3.0, 60)
            tau = np.linspace(0.0, 3.0, 61)
            each = h_each(phi[:, :3], tau, obs, params)
            want = tuple(float(each[:, group].min()) if group.any() else math.inf for group in (~inside, inside))
            assert split_minima(phi[:, :3], tau, obs, params, inside) == pytest.approx(want, rel=0, abs=1e-12)


def test_smallest_is_the_head_of_a_stable_sort(rng):
    for size in (0, 1, 5, 8, 9, 40, 500):
        values = rng.integers(0, 6, size).astype(float)  # many ties
        values[rng.random(size) < 0.1] = np.nan
        for n in (1, 8, 20):
            np.testing.assert_array_equal(_smallest(values, n), np.argsort(values, kind="stable")[:n])


def _plain_filter(config):
    """The filter on the plain flows: every paper backup on backup_flow over every obstacle, k_b3 on backup_flow."""
    plain = {"turn_away": replace(TURN_AWAY, flow=_plain_b0), "straight_away": replace(STRAIGHT_AWAY, flow=_plain_b1),
             "turn_toward_reverse": replace(TURN_TOWARD_REVERSE, flow=_plain_b2), "stop": replace(STOP, flow=_plain_b3)}
    return BackupFilter(config, [plain[name] for name in config.backups])


def same_result(a, b):
    assert a.backup == b.backup and a.requested == b.requested and a.feasible == b.feasible
    assert a.fallback == b.fallback and a.qp_status == b.qp_status and list(a.active) == list(b.active)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-9)
    assert a.h == b.h
    for d, e in zip(a.backups, b.backups):
        assert (d.in_ce, d.min_h, d.h_b) == (e.in_ce, e.min_h, e.h_b)


@pytest.mark.parametrize("footprint", [POINT, GVR_BOT], ids=["point", "gvr"])
def test_filter_step_equals_the_filter_on_the_plain_flows(footprint, rng):
    config = FilterConfig(footprint=footprint)
    fast, plain = BackupFilter(config), _plain_filter(config)
    for i in range(40):
        obs, x = building_scene(rng), random_state(rng)
        u_des = rng.uniform([-1.0, -1.5], [1.0, 1.5])
        same_result(fast.filter(x, u_des, obs, i % fast.n_backups), plain.filter(x, u_des, obs, i % fast.n_backups))
        same_result(fast.least_intervention(x, u_des, obs), plain.least_intervention(x, u_des, obs))
