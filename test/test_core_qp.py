"""The BCBF-QP against a brute-force exact optimum."""
import itertools

import numpy as np
import pytest

import mbcbf.qp
from mbcbf import Obstacle
from mbcbf.obstacles import pack
from mbcbf.qp import BcbfQP

U_MAX = np.array([1.0, 1.5])


def brute_force(G, b, u_des, u_max=U_MAX, tol=1e-9, weight=(1.0, 1.0)):
    """Exact argmin (u - u_des)^T W (u - u_des) s.t. G u >= b, |u| <= u_max, W = diag(weight): enumerate all
    vertex/edge/interior candidates (the edge candidate is the W-projection of u_des onto the line)."""
    A = np.vstack([G, -np.eye(2), np.eye(2)])
    c = np.concatenate([b, -u_max, -u_max])
    w_inv = 1.0 / np.asarray(weight, dtype=float)
    cands = [u_des]
    for a, ci in zip(A, c):
        n2 = a @ (w_inv * a)
        if n2 > 0:
            cands.append(u_des + (ci - a @ u_des) / n2 * (w_inv * a))
    for i, j in itertools.combinations(range(len(c)), 2):
        M = A[[i, j]]
        if abs(np.linalg.det(M)) > 1e-12:
            cands.append(np.linalg.solve(M, c[[i, j]]))
    feas = [u for u in cands if np.all(A @ u - c >= -tol * (1 + np.abs(c)))]
    if not feas:
        return None
    return min(feas, key=lambda u: np.sum(np.asarray(weight) * (u - u_des) ** 2))


def random_problem(rng, m):
    G = rng.normal(size=(m, 2))
    u_feas = rng.uniform(-0.8, 0.8, size=2) * U_MAX
    b = G @ u_feas - rng.exponential(0.3, size=m)  # u_feas is strictly feasible
    return G, b, rng.uniform(-1.5, 1.5, size=2) * U_MAX


def test_random_qps_match_brute_force(rng):
    for m in (1, 5, 20, 61):
        qp = BcbfQP(U_MAX)
        for _ in range(60):
            G, b, u_des = random_problem(rng, m)
            sol = qp.solve(G, b, u_des)
            ref = brute_force(G, b, u_des)
            assert sol.solved
            np.testing.assert_allclose(sol.u, ref, atol=1e-6)
            assert np.all(np.abs(sol.u) <= U_MAX + 1e-12)


@pytest.mark.parametrize("copies", [1, 4, 8, 40])
def test_rows_repeated_many_times_are_solved_exactly(rng, copies):
    """A standing flow (k_b3 stop) repeats each footprint circle's row at every one of its samples.  OSQP splits an
    active row's multiplier among the copies, so its largest duals can all belong to one row: the polish must take
    distinct rows (YAML lab 11 of seed 0 stood 12 s on fallback 3, its QPs "unsolved" though u = 0 met every row)."""
    qp = BcbfQP(U_MAX, weight=(1.0, 0.02))
    for _ in range(40):
        G0, b0, u_des = random_problem(rng, 2)
        # two distinct rows, active together at the optimum for many draws; then each repeated `copies` times
        G, b = np.repeat(G0, copies, axis=0), np.repeat(b0, copies)
        order = rng.permutation(len(b))
        sol = qp.solve(G[order], b[order], u_des)
        ref = brute_force(G0, b0, u_des, weight=(1.0, 0.02))
        assert sol.solved, (copies, sol.status)
        np.testing.assert_allclose(sol.u, ref, atol=1e-6)


@pytest.mark.parametrize("weight", [(1.0, 0.02), (0.3, 2.0)])
def test_weighted_qps_match_brute_force(rng, weight):
    """min (u - u_des)^T W (u - u_des): the same exact optimum as enumerating the weighted candidates."""
    for m in (1, 5, 20, 61):
        qp = BcbfQP(U_MAX, weight=weight)
        for _ in range(40):
            G, b, u_des = random_problem(rng, m)
            sol = qp.solve(G, b, u_des)
            ref = brute_force(G, b, u_des, weight=weight)
            assert sol.solved
            np.testing.assert_allclose(sol.u, ref, atol=1e-6)
            assert np.all(np.abs(sol.u) <= U_MAX + 1e-12) and np.all(G @ sol.u >= b - 1e-7 * (1 + np.abs(b)))


def test_bad_weight_is_rejected():
    for bad in ((1.0, 0.0), (1.0, -1.0), (1.0, float("nan")), (1.0,)):
        with pytest.raises(ValueError, match="weight"):
            BcbfQP(U_MAX, weight=bad)


def test_filter_qps_match_brute_force(filt, rng):
    """The filter's own rows (61 flow rows + terminal) near an obstacle, every backup."""
    obs = [Obstacle(2.0, 0.0, radius=0.6), Obstacle(1.0, 2.0, vx=0.1, radius=0.5)]
    checked = 0
    for _ in range(80):
        x = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-np.pi, np.pi)])
        u_des = rng.uniform(-1, 1, size=2) * U_MAX
        res = filt.filter(x, u_des, obs, int(rng.integers(3)))
        if not res.feasible:
            continue
        d = res.backups[res.backup]
        ref = brute_force(d.G, d.b, u_des, weight=filt.config.input_weight)
        np.testing.assert_allclose(res.u, ref, atol=1e-4)
        checked += 1
    assert checked >= 40


def test_infeasible_qp_is_reported():
    G = np.array([[1.0, 0.0], [-1.0, 0.0]])
    b = np.array([0.5, 0.0])  # v >= 0.5 and v <= 0, infeasible
    sol = BcbfQP(U_MAX).solve(G, b, np.zeros(2))
    assert not sol.solved
    assert np.all(np.isnan(sol.u))


def test_bounds_alone_clip_the_command():
    qp = BcbfQP(U_MAX)
    sol = qp.solve(np.array([[0.0, 1.0]]), np.array([-10.0]), np.array([3.0, -4.0]))
    np.testing.assert_allclose(sol.u, [1.0, -1.5])


def test_warm_start_keeps_iterations_low(rng):
    G, b, u_des = random_problem(rng, 30)
    qp = BcbfQP(U_MAX)
    first = qp.solve(G, b, u_des).iterations
    again = qp.solve(G, b, u_des).iterations
    assert again <= first


def test_shape_mismatch_is_an_error():
    with pytest.raises(ValueError, match="shape"):
        BcbfQP(U_MAX).solve(np.zeros((3, 2)), np.zeros(2), np.zeros(2))


def test_rows_no_admissible_input_can_violate_are_dropped_exactly(rng):
    """Adding rows that hold for every u in the box changes nothing (they cannot be active)."""
    G, b, u_des = random_problem(rng, 10)
    extra = rng.normal(size=(50, 2))
    slack = -(np.abs(extra[:, 0]) * U_MAX[0] + np.abs(extra[:, 1]) * U_MAX[1]) - 0.01
    sol = BcbfQP(U_MAX).solve(np.vstack([G, extra]), np.concatenate([b, slack]), u_des)
    np.testing.assert_allclose(sol.u, brute_force(G, b, u_des), atol=1e-6)
    assert np.all(sol.active < 10)


def test_badly_scaled_rows_are_solved_exactly(rng):
    """Sensitivities reach 1e4..1e13 near k_b0's bifurcation; rows are normalised before OSQP."""
    G, b, u_des = random_problem(rng, 8)
    scale = 10.0 ** rng.uniform(-3, 12, size=8)
    sol = BcbfQP(U_MAX).solve(G * scale[:, None], b * scale, u_des)
    np.testing.assert_allclose(sol.u, brute_force(G, b, u_des), atol=1e-6)


def test_pack_rejects_non_obstacles():
    with pytest.raises(TypeError):
        pack([(1.0, 2.0)])


@pytest.mark.skipif(not mbcbf.qp.OSQP_1, reason="the fast path drives osqp 1.x's compiled solver; 0.6 has none")
def test_osqp_fast_path_matches_the_public_api(rng):
    """The workspace drives osqp's compiled solver directly; the public API must give the same answer."""
    from mbcbf.qp import _Workspace

    fast, public = _Workspace(16, U_MAX, 1e-3, 4000), _Workspace(16, U_MAX, 1e-3, 4000)
    assert fast._ext is not None  # osqp 1.x, as pinned
    public._ext = None
    for _ in range(30):
        G, b, u_des = random_problem(rng, 12)
        y_fast, status_fast, _ = fast.solve(G, b, u_des)
        y_pub, status_pub, _ = public.solve(G, b, u_des)
        assert status_fast == status_pub
        np.testing.assert_allclose(y_fast, y_pub, atol=1e-9)


def _lp_margin(G, b, u_max):
    """max s such that G z - s >= b and |z| <= u_max (an LP, scipy's HiGHS): > 0 strictly feasible, < 0 infeasible."""
    from scipy.optimize import linprog

    m = G.shape[0]
    res = linprog(c=[0.0, 0.0, -1.0], A_ub=np.hstack([-G, np.ones((m, 1))]), b_ub=-b,
                  bounds=[(-u_max[0], u_max[0]), (-u_max[1], u_max[1]), (-10.0, 10.0)], method="highs")
    assert res.status == 0, res.message
    return -res.fun


def test_the_emptiness_certificate_agrees_with_an_lp(rng):
    """working_set._empty (the box clipped by each row) against an LP: never empty where some z holds every row
    with 1e-7 to spare, always empty where every z misses some row by 1e-7; both outcomes are drawn often."""
    from mbcbf.working_set import _empty

    seen = {True: 0, False: 0}
    for m in (1, 2, 3, 5, 8, 16, 30):
        for _ in range(150):
            G = rng.normal(size=(m, 2))
            G /= np.linalg.norm(G, axis=1, keepdims=True)
            b = G @ (rng.uniform(-1.2, 1.2, size=2) * U_MAX) + rng.normal(0.0, 0.4, size=m)
            margin = _lp_margin(G, b, U_MAX)
            if abs(margin) < 1e-7:
                continue
            assert _empty(G, b, U_MAX) == (margin < 0), (G, b, margin)
            seen[margin < 0] += 1
    assert min(seen.values()) > 100, seen


def test_a_set_reduced_to_a_point_is_not_certified_empty():
    """v >= 0.5 and v <= 0.5, w >= 0.2 and w <= 0.2: one input left, which the QP finds (not a certificate)."""
    from mbcbf.working_set import _empty

    G = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    b = np.array([0.5, -0.5, 0.2, -0.2])
    assert not _empty(G, b, U_MAX)
    sol = BcbfQP(U_MAX).solve(G, b, np.array([-1.0, 1.0]))
    assert sol.solved
    np.testing.assert_allclose(sol.u, [0.5, 0.2], atol=1e-9)
    assert not _empty(np.array([[1.0, 0.0]]), np.array([U_MAX[0]]), U_MAX)  # v >= v_max: the box's edge
    assert _empty(np.array([[1.0, 0.0]]), np.array([U_MAX[0] + 1e-6]), U_MAX)


def test_infeasible_working_sets_are_certified_without_osqp(rng, monkeypatch):
    """Random infeasible QPs (brute force finds no candidate): reported unsolved with the certificate's status,
    and OSQP is never called for them."""
    calls = []
    real = mbcbf.qp._Workspace.solve
    monkeypatch.setattr(mbcbf.qp._Workspace, "solve", lambda self, *a, **k: calls.append(1) or real(self, *a, **k))
    qp, checked = BcbfQP(U_MAX), 0
    for _ in range(300):
        G = rng.normal(size=(6, 2))
        b = G @ (rng.uniform(-1, 1, size=2) * U_MAX) + rng.uniform(0.0, 1.0, size=6)
        if brute_force(G, b, np.zeros(2)) is not None:
            continue
        n = len(calls)
        sol = qp.solve(G, b, rng.uniform(-1, 1, size=2) * U_MAX)
        assert not sol.solved and np.all(np.isnan(sol.u))
        assert sol.status == mbcbf.qp.CERTIFIED_INFEASIBLE and sol.iterations == 0  # rows of norm 0 are not drawn
        assert len(calls) == n  # the certificate came from the first working set alone
        checked += 1
    assert checked > 50
