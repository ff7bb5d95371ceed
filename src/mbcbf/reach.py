"""Obstacles no backup flow can reach within its horizon T, skipped exactly (issue 12).

``reachable_flow`` runs a backup's flow on the obstacles that can matter: the flow, its sensitivity, min h,
h(x) and the QP (hence u) are the same as with every obstacle (the bound is in its docstring).
mbcbf.backups.stop uses the same footprint bounds for k_b3's own exact skip.  ``near_candidates`` is the
same idea inside one flow: the obstacles that can be the nearest near a state, for mbcbf.flow.backup_flow.
"""
import math

import numpy as np
from numba import njit

from .obstacles import OR, OVX, OVY, circle, closest_point, min_circle_h, n_circles

SKIP_SLACK = 1e-6  # [m]: round-off allowance of the distance tests in reachable_flow
# near_candidates' budget around the state it is computed at (speed only: the flow is the same for any budget)
BUDGET_DIST = 0.2  # [m]: |p - p_ref| + max_k |d_k| |theta - theta_ref|
BUDGET_TIME = 0.4  # [s]: |s - s_ref|
NEAR_SLACK = 1e-9  # [m]: round-off allowance of near_candidates' test


def reachable_flow(flow, x0, obs, params, horizon: float, n_samples: int, alpha: float):
    """A backup's flow on the obstacles that can matter within T: ``(obs_used, phi, S)``.

    Obstacles far from x0 are skipped exactly: the flow, its sensitivity, min h, h(x) and the QP
    (hence u) are the same as with every obstacle.  Let rho_j = dist(p, obstacle_j) - R_j be the
    point robot's h_j (p the reference point; the distance to a disc's centre or to a segment).
    Any flow point (RK4 stages included) at time tau lies within v_max tau of p(x0), since
    |v| <= v_max, and obstacle j within |v_j| tau of its start (a segment does not move); a point's
    distance to a set is 1-Lipschitz, so with c_j = v_max + |v_j|

        rho_j(tau) >= rho_j - c_j tau   and   rho_j(tau) <= rho_j + c_j tau   (rho_j at x0).

    The footprint's circle k lies |d_k| from p, so rho_j - D <= h_j <= rho_j + D' with
    D = max_k (|d_k| + r_k) and D' = min_k (|d_k| - r_k) (D = D' = 0 for the point robot;
    Delta = D + D' >= 0 is 0 for one circle at p).

    1. Obstacle j with rho_j - c_j T > min_k (rho_k + c_k T) + Delta is never the nearest along
       any flow, so the controllers and the backup set (which use the nearest obstacle only)
       never see it: the flow computed without it is identical, and so are min h and h(x).
    2. Its QP rows are never live (see mbcbf.qp: a row some admissible u violates): for the
       unicycle (f = 0, S's time row [0, 0, 0, 1]) and dh_j/dX = [n, d_k n . r, -n . v_j],
       row i of obstacle j satisfies b <= -(|G_v| v_max + |G_w| w_max) whenever
       alpha (rho_j - D - c_j tau_i) >= |S_i[:2, 3]| + d |S_i[2, 3]| + |v_j|
       + sum_c (|S_i[:2, :3] g_c(x0)| + d |S_i[2, :3] g_c(x0)|) u_max_c,  d = max_k |d_k|,
       which is checked at its worst over i (the largest right side, tau_i = T).
       An obstacle of step 1 that fails this bound is put back (its rows might
       be live), so the skip stays exact even where the sensitivities are large.
    ``params``: the kernels' vector (mbcbf.footprint.kernel_params); ``obs`` shape (n_obs, N_COLS).
    Rows keep their relative order, so QP row indices (``FilterResult.active``) refer to ``obs_used``.
    """
    # One kernel call before the flow and one after it, no numpy mask or reduction on the way (this runs
    # for every backup of every step).
    if obs.shape[0] < 2:
        return (obs,) + tuple(flow(x0, obs, params, horizon, n_samples))
    far, near = _split_far(x0, obs, params, horizon)
    if near.shape[0] == obs.shape[0]:
        return (obs,) + tuple(flow(x0, obs, params, horizon, n_samples))
    phi, sens = flow(x0, near, params, horizon, n_samples)
    back, kept = _put_back(x0, obs, far, sens, params, alpha, horizon)
    return (kept if back else near), phi, sens


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _footprint_bounds(params):
    """(D, D', d) of reachable_flow: max_k |d_k| + r_k, min_k |d_k| - r_k, max_k |d_k|."""
    big, small, off = -np.inf, np.inf, 0.0
    for k in range(n_circles(params)):
        d, r = circle(params, k)
        big, small, off = max(big, abs(d) + r), min(small, abs(d) - r), max(off, abs(d))
    return big, small, off


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _rho0(x0, obs, j):
    """rho_j at x0 (time 0): the reference point's distance to obstacle j minus R_j."""
    cx, cy, _ = closest_point(x0[0], x0[1], 0.0, obs, j)
    return math.hypot(x0[0] - cx, x0[1] - cy) - obs[j, OR]


@njit(cache=True)
def _far_mask(x0, obs, params, horizon):
    """Obstacles that are never the nearest along any flow of length ``horizon`` from x0."""
    n = obs.shape[0]
    big, small, _ = _footprint_bounds(params)
    h0, c = np.empty(n), np.empty(n)
    upper = np.inf
    for j in range(n):
        h0[j] = _rho0(x0, obs, j)
        c[j] = params[0] + math.hypot(obs[j, OVX], obs[j, OVY])
        upper = min(upper, h0[j] + c[j] * horizon)
    far = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        far[j] = h0[j] - c[j] * horizon > upper + (big + small) + SKIP_SLACK
    return far


@njit(cache=True)
def _split_far(x0, obs, params, horizon):
    """(_far_mask, the obstacles it keeps, in order)."""
    far = _far_mask(x0, obs, params, horizon)
    return far, obs[~far]


@njit(cache=True)
def _put_back(x0, obs, far, sens, params, alpha, horizon):
    """(whether _rows_may_live puts any far obstacle back, the obstacles then used: not far or put back)."""
    back = _rows_may_live(x0, obs, far, sens, params, alpha, horizon)
    return back.any(), obs[~(far & ~back)]


@njit(cache=True)
def _rows_may_live(x0, obs, far, sens, params, alpha, horizon):
    """The far obstacles whose QP rows the bound of reachable_flow (step 2) cannot rule out.

    The bound is taken at its worst over the samples: with B = max_i (|S_i[:2, 3]| + d |S_i[2, 3]|
    + sum_c (|S_i[:2, :3] g_c| + d |S_i[2, :3] g_c|) u_max_c), alpha (rho_j - D - c_j T) >= B + |v_j|
    implies it at every tau_i <= T.
    """
    big, _, off = _footprint_bounds(params)
    cth, sth = math.cos(x0[2]), math.sin(x0[2])
    worst = 0.0
    for i in range(sens.shape[0]):
        S = sens[i]
        gv0, gv1 = S[0, 0] * cth + S[0, 1] * sth, S[1, 0] * cth + S[1, 1] * sth  # S g_v, g_v = [c, s, 0]
        gv2 = S[2, 0] * cth + S[2, 1] * sth
        b = (math.hypot(S[0, 3], S[1, 3]) + off * abs(S[2, 3])
             + (math.hypot(gv0, gv1) + off * abs(gv2)) * params[0]
             + (math.hypot(S[0, 2], S[1, 2]) + off * abs(S[2, 2])) * params[1])  # S g_w, g_w = [0, 0, 1]
        if not b <= worst:  # NaN/inf sensitivities make every obstacle come back
            worst = b if b == b else np.inf
    back = np.zeros(obs.shape[0], dtype=np.bool_)
    for j in range(obs.shape[0]):
        if far[j]:
            speed = math.hypot(obs[j, OVX], obs[j, OVY])
            lhs = alpha * (_rho0(x0, obs, j) - big - (params[0] + speed) * horizon - SKIP_SLACK)
            back[j] = not lhs >= (worst + speed) * (1.0 + 1e-9) + SKIP_SLACK
    return back


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def max_offset(params):
    """d = max_k |d_k| of the footprint (0 for the point robot)."""
    return _footprint_bounds(params)[2]


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def within_budget(X, X_ref, off):
    """Whether X lies within near_candidates' budget of X_ref: |p - p_ref| + off |theta - theta_ref| <=
    BUDGET_DIST and |s - s_ref| <= BUDGET_TIME (off = max_offset; False when either holds a NaN)."""
    dist = math.hypot(X[0] - X_ref[0], X[1] - X_ref[1]) + off * abs(X[2] - X_ref[2])
    return dist <= BUDGET_DIST and abs(X[3] - X_ref[3]) <= BUDGET_TIME


@njit(cache=True)
def near_candidates(X, obs, params, h_ref, cand):
    """Write into cand[:m] (in their order) the obstacles that can be the nearest (mbcbf.obstacles.nearest) at
    any state Y within the budget of X (within_budget); returns m.  h_ref (n_obs,) is scratch.

    Circle k's centre p + d_k q(theta) moves at most |p_Y - p_X| + |d_k| |theta_Y - theta_X| and obstacle j's
    core |v_j| |s_Y - s_X|; a distance to a point or segment is 1-Lipschitz in both, so
    |h_j(Y) - h_j(X)| <= e_j = BUDGET_DIST + |v_j| BUDGET_TIME.  Obstacle j with h_j(X) - e_j > min_i (h_i(X) +
    e_i) (+ NEAR_SLACK) therefore has h_j(Y) > min_i h_i(Y): it is never the nearest pair nor tied with it,
    so nearest over cand[:m] returns the pair (and its values) of nearest over obs.  A NaN state keeps all.
    """
    c, s = math.cos(X[2]), math.sin(X[2])
    n_k = n_circles(params)
    upper = np.inf
    for j in range(obs.shape[0]):
        best = min_circle_h(X, c, s, obs, params, j, n_k)
        h_ref[j] = best
        upper = min(upper, best + BUDGET_DIST + math.hypot(obs[j, OVX], obs[j, OVY]) * BUDGET_TIME)
    m = 0
    for j in range(obs.shape[0]):
        if not h_ref[j] - BUDGET_DIST - math.hypot(obs[j, OVX], obs[j, OVY]) * BUDGET_TIME > upper + NEAR_SLACK:
            cand[m, :] = obs[j, :]
            m += 1
    return m


@njit(cache=True)
def split_minima(states, times, obs, params, inside):
    """(min of h_j over the samples (states[i, :3], times[i]) and the obstacles with inside[j] False, the same over
    those with inside[j] True), inf for an empty group: h_each(...)[:, ~inside].min() and [:, inside].min().

    Between samples h_j changes by at most |dp| + max_k |d_k| |dtheta| + |v_j| |ds| (near_candidates' bound);
    summed since h_j was last evaluated it bounds h_j from below, and a pair whose bound is >= its group's minimum
    so far (+ NEAR_SLACK) cannot lower it, so it is not evaluated: the minima are those of every pair.
    """
    off, n_k = max_offset(params), n_circles(params)
    last, drift = np.zeros(obs.shape[0]), np.zeros(obs.shape[0])  # h_j at its last evaluation, the bound since
    best = np.array([np.inf, np.inf])  # [outside, inside]
    X = np.zeros(4)
    step, dt = 0.0, 0.0
    for i in range(states.shape[0]):
        if i > 0:
            step = math.hypot(states[i, 0] - X[0], states[i, 1] - X[1]) + off * abs(states[i, 2] - X[2])
            dt = abs(times[i] - X[3])
        X[0], X[1], X[2], X[3] = states[i, 0], states[i, 1], states[i, 2], times[i]
        c, s = math.cos(X[2]), math.sin(X[2])
        for j in range(obs.shape[0]):
            g = 1 if inside[j] else 0
            if i > 0:
                drift[j] += step + math.hypot(obs[j, OVX], obs[j, OVY]) * dt
                if last[j] - drift[j] - NEAR_SLACK >= best[g]:  # False for a NaN: evaluated
                    continue
            h = min_circle_h(X, c, s, obs, params, j, n_k)
            last[j], drift[j] = h, 0.0
            if h < best[g]:
                best[g] = h
    return best[0], best[1]
