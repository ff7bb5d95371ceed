"""Obstacles no flow can reach are skipped exactly (mbcbf.reach.reachable_flow, issue 12).

Reference: the same filter with the skip disabled (every obstacle in every flow and QP).  The
results must be identical -- the same u to the last bit, backups, fallbacks, h, flows -- on scenes
with many far obstacles, including states aimed at an obstacle where the sensitivities are large.
"""
import numpy as np
import pytest

import mbcbf.filter as filter_mod
from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.obstacles import pack
from mbcbf.reach import _far_mask, reachable_flow


def _no_skip(flow, x0, obs, params, horizon, n_samples, alpha):
    return (obs,) + tuple(flow(x0, obs, params, horizon, n_samples))


def scene(rng, n_far=60):
    near = [Obstacle(*rng.uniform(1.0, 3.5, 1).tolist(), *rng.uniform(-1.5, 1.5, 1).tolist(),
                     *rng.uniform(-0.3, 0.3, 2).tolist(), radius=float(rng.uniform(0.4, 0.8)))
            for _ in range(rng.integers(1, 3))]
    far = []
    while len(far) < n_far:
        p = rng.uniform(-40.0, 40.0, 2)
        if np.hypot(*p) > 9.0:
            far.append(Obstacle(float(p[0]), float(p[1]), *rng.uniform(-0.5, 0.5, 2).tolist(),
                                radius=float(rng.uniform(0.3, 1.0))))
    obstacles = near + far
    order = rng.permutation(len(obstacles))  # far ones before and between the near ones too
    return [obstacles[i] for i in order]


def same(a, b):
    assert np.array_equal(a.u, b.u), (a.u, b.u)
    assert (a.backup, a.requested, a.feasible, a.fallback, a.qp_status) == (b.backup, b.requested, b.feasible,
                                                                              b.fallback, b.qp_status)
    assert a.h == b.h and len(a.active) == len(b.active)
    for da, db in zip(a.backups, b.backups):
        assert (da.in_ce, da.min_h, da.h_b, da.h_x) == (db.in_ce, db.min_h, db.h_b, db.h_x)
        assert np.array_equal(da.flow, db.flow)


def test_skip_is_exact_against_the_full_computation(monkeypatch, rng):
    fast = BackupFilter(FilterConfig())
    ref = BackupFilter(FilterConfig())
    skipped = put_back = 0
    for k in range(60):
        obstacles = scene(rng)
        x = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
        if k % 4 == 0:  # aimed at the nearest obstacle: k_b0's bifurcation, large sensitivities
            o = min(obstacles, key=lambda o: np.hypot(o.x, o.y) - o.radius)
            x[2] = np.arctan2(o.y, o.x)
        u_des = rng.uniform([-1.0, -1.5], [1.0, 1.5])
        a = fast.filter(x, u_des, obstacles, int(rng.integers(0, 3)))
        b_li = fast.least_intervention(x, u_des, obstacles)
        with monkeypatch.context() as m:
            m.setattr(filter_mod, "reachable_flow", _no_skip)
            b = ref.filter(x, u_des, obstacles, a.requested)
            b_ref_li = ref.least_intervention(x, u_des, obstacles)
        same(a, b)
        same(b_li, b_ref_li)
        obs = pack(obstacles)
        far = _far_mask(x, obs, fast._params, 3.0)
        used = [reachable_flow(bk.flow, x, obs, fast._params, 3.0, 60, 1.0)[0].shape[0] for bk in fast.backups]
        skipped += sum(len(obs) - n for n in used)
        put_back += sum(n - int((~far).sum()) for n in used)
    assert skipped > 0.8 * 60 * 3 * 60  # the far obstacles really were skipped ...
    assert put_back > 0  # ... and some were put back (large sensitivities), still exact


def test_skipped_obstacles_are_never_nearest_and_their_rows_never_live(filt, rng):
    """Brute force over the full rows: every skipped obstacle's h exceeds the min h at each sample,
    and every one of its rows satisfies b <= -(|G_v| v_max + |G_w| w_max) (the QP's test)."""
    u_max = filt.u_max
    n_skipped = 0
    for _ in range(30):
        obstacles = scene(rng, n_far=30)
        x = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
        obs = pack(obstacles)
        n = len(obs)
        for bk in filt.backups:
            used, phi, sens = reachable_flow(bk.flow, x, obs, filt._params, 3.0, 60, 1.0)
            skipped = [j for j in range(n) if not any(np.array_equal(obs[j], u) for u in used)]
            n_skipped += len(skipped)
            phi_full, sens_full = bk.flow(x, obs, filt._params, 3.0, 60)
            assert np.array_equal(phi, phi_full) and np.array_equal(sens, sens_full)
            G, b, hs, _ = bk.rows(x, phi_full, sens_full, obs, filt._params, 1.0, 1.0)
            rows = hs[:-1].reshape(-1, n)
            for j in skipped:
                assert np.all(rows[:, j] > rows.min(axis=1))
                idx = np.arange(j, len(b) - 1, n)
                assert np.all(b[idx] <= -(np.abs(G[idx]) @ u_max))
    assert n_skipped > 0.8 * 30 * 3 * 30  # most far obstacles are skipped (a few put back near bifurcations)


def test_near_obstacles_are_kept(filt):
    """A single obstacle, or two about as far, are never skipped, whatever their distance."""
    x = np.zeros(3)
    for obstacles in ([Obstacle(50.0, 0.0)], [Obstacle(20.0, 0.0), Obstacle(-21.0, 0.0)]):
        obs = pack(obstacles)
        used, _, _ = reachable_flow(filt.backups[0].flow, x, obs, filt._params, 3.0, 60, 1.0)
        assert used.shape == obs.shape


@pytest.mark.parametrize("speed", [0.0, 2.0])
def test_moving_far_obstacle_that_can_close_in_is_kept(filt, speed):
    """An obstacle 12 m away is skipped when static, kept when it can close 3 x 2 m in T."""
    obs = pack([Obstacle(2.0, 0.0, radius=0.6), Obstacle(-12.0, 0.0, vx=speed)])
    far = _far_mask(np.zeros(3), obs, filt._params, 3.0)
    assert far.tolist() == [False, speed == 0.0]
