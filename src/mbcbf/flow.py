"""Backup flow phi_b(tau, x) with its sensitivity S = dphi_b/dX, and the BCBF constraint rows.

The flow runs on the time-augmented state X = [x, y, theta, s] with s' = 1, which handles
constant-velocity obstacles exactly.  With F(X) = [f(x) + g(x) k_b(X); 1] the sensitivity obeys
the variational equation dS/dtau = J(phi) S, S(0) = I, with J = dF/dX.  Both are integrated
together by RK4 with the fixed step T / N_tau, and sampled at tau_i = i T / N_tau, i = 0..N_tau.

Constraint rows (paper, eq. bcf_fin, discretised), written G u >= b, one per sample and obstacle j
with h_j = min_k over the footprint's circles (mbcbf.obstacles.obstacle_h: discs and segments):
    Lf h_tau_i + Lg h_tau_i u >= -alpha h(phi(tau_i))          for every sample i and obstacle j
    Lf h_b     + Lg h_b     u >= -alpha_b h_b(phi(T))
with Lf = dh/dphi S [f(x); 1] and Lg = dh/dphi S [g(x); 0].  With ``pass_by`` > 0 a moving disc's row allows
h to fall at least as fast as a disc passing a standing robot at zero clearance makes it fall (``pass_rate``).

``backup_flow`` and ``constraint_rows`` take the model and the controller as njit functions and
are not cached themselves: each backup module wraps them in two cached kernels with only array
arguments (numba cannot cache signatures that hold functions).

The kernels are written with scalar loops and preallocated scratch: at 4x4, numpy's ``@`` and small
allocations cost more than the arithmetic.
"""
import math

import numpy as np
from numba import njit

from .obstacles import OR, OVX, OVY, OX, OY, circle, circle_h, n_circles
from .reach import max_offset, near_candidates, within_budget

NX = 4  # time-augmented state dimension
FEW_OBSTACLES = 3  # backup_flow's nearest_only skips nothing up to this many obstacles (the same flow, no cheaper)


@njit(inline="always", error_model="numpy", fastmath=True)
def backup_flow(dynamics, control, x0, obs, params, horizon, n_samples, nearest_only=False, select=None):
    """phi at tau_i, shape (N+1, 4), and S at tau_i, shape (N+1, 4, 4); X(0) = [x0, 0].

    ``nearest_only``: the controller reads the obstacles only through the nearest (circle, obstacle) pair
    (mbcbf.obstacles.nearest; the paper's k_b0-k_b2).  Each stage then gives it only the obstacles that can
    be the nearest there (mbcbf.reach.near_candidates, in their order, recomputed whenever the stage state
    leaves the budget around the state they were computed at): the same pair, hence the same u, du and flow,
    at a fraction of the cost.  ``select`` (an njit function with near_candidates' signature) does the same for
    a controller that reads more than the nearest pair: it must keep, in their order, every obstacle that can
    change the controller's u and du anywhere within the budget (k_b4: mbcbf.backups.sidestep.candidates).
    Neither: every obstacle.

    RK4 stage k evaluates F = [f + g k_b; 1] and K = J S at (X + c_k F_{k-1}, S + c_k K_{k-1}).
    J = dF/dX has a zero last row and S's last row stays [0, 0, 0, 1], so only rows 0..2 of K
    are computed.  The stages are written out in this one function: a stage helper taking the
    model and controller as arguments was not inlined by numba, and its calls made the flow
    1.5x slower (38 vs 25 us, 60 samples).
    """
    dt = horizon / n_samples
    phi = np.zeros((n_samples + 1, NX))
    sens = np.zeros((n_samples + 1, NX, NX))
    u, du = np.zeros(2), np.zeros((2, NX))
    xdot, A, G = np.zeros(3), np.zeros((3, 3)), np.zeros((3, 2))
    Xs, Ss = np.zeros(NX), np.zeros((NX, NX))
    Fk = np.zeros((5, NX))  # Fk[k + 1] = F of stage k; Fk[0] = 0
    Kk = np.zeros((5, NX, NX))  # likewise for K
    coef = np.array([0.0, 0.5 * dt, 0.5 * dt, dt])
    phi[0, :3] = x0
    for i in range(NX):
        sens[0, i, i] = 1.0
    cand, h_ref = np.empty_like(obs), np.empty(obs.shape[0])  # the candidates and their scratch
    X_ref = np.full(NX, np.nan)  # the state they were computed at (none yet)
    n_cand, off = 0, max_offset(params)
    h6 = dt / 6.0
    for step in range(n_samples):
        X, S = phi[step], sens[step]
        for st in range(4):
            c = coef[st]
            for a in range(NX):
                Xs[a] = X[a] + c * Fk[st, a]
                for b in range(NX):
                    Ss[a, b] = S[a, b] + c * Kk[st, a, b]
            if not (nearest_only or select is not None) or obs.shape[0] <= FEW_OBSTACLES:
                control(Xs, obs, params, u, du)
            else:
                if not within_budget(Xs, X_ref, off):
                    X_ref[:] = Xs
                    if select is None:
                        n_cand = near_candidates(Xs, obs, params, h_ref, cand)
                    else:
                        n_cand = select(Xs, obs, params, h_ref, cand)
                control(Xs, cand[:n_cand], params, u, du)
            dynamics(Xs, u, xdot, A, G)  # reads Xs[0..2] only
            F, K = Fk[st + 1], Kk[st + 1]
            for i in range(3):
                F[i] = xdot[i]
                # Row i of J: A (d(f + g u)/dx at fixed u) + g dk_b/dX; J[i, 3] has no A term.
                j0 = A[i, 0] + G[i, 0] * du[0, 0] + G[i, 1] * du[1, 0]
                j1 = A[i, 1] + G[i, 0] * du[0, 1] + G[i, 1] * du[1, 1]
                j2 = A[i, 2] + G[i, 0] * du[0, 2] + G[i, 1] * du[1, 2]
                j3 = G[i, 0] * du[0, 3] + G[i, 1] * du[1, 3]
                for k in range(NX):
                    K[i, k] = j0 * Ss[0, k] + j1 * Ss[1, k] + j2 * Ss[2, k] + j3 * Ss[3, k]
            F[3] = 1.0
        Xn, Sn = phi[step + 1], sens[step + 1]
        for a in range(NX):
            Xn[a] = X[a] + h6 * (Fk[1, a] + 2.0 * Fk[2, a] + 2.0 * Fk[3, a] + Fk[4, a])
            for b in range(NX):
                Sn[a, b] = S[a, b] + h6 * (Kk[1, a, b] + 2.0 * Kk[2, a, b] + 2.0 * Kk[3, a, b] + Kk[4, a, b])
    return phi, sens


@njit(inline="always", error_model="numpy", fastmath=True)
def pass_rate(pass_by, heading, X, cth, sth, obs, params, j, k, h, dist):
    """pass_by times the fastest that h_kj > 0 falls as disc j walks past the robot standing at X[:3] (circle k
    the row's, dist its distance to j at time X[3], (cth, sth) the heading's cos and sin) -- 0 unless j is
    walking toward circle k and past every circle at clearance >= 0, ``heading`` [rad] off its line included.

    A disc walking at constant velocity past a standing circle at lateral offset d >= R (clearance >= 0, R its
    radius plus the circle's, dist = h + R) shrinks h at |v_j| L / dist, L the distance along its walk still to
    go: at most |v_j| sqrt(dist^2 - R^2) / dist = |v_j| sqrt(h (h + 2 R)) / dist, the zero-clearance pass.  With
    alpha(h) = alpha h alone that rate exceeds alpha h as a near pass draws close (at h = 0.2 m, R = 0.6 m and
    0.5 m/s: 0.33 against 0.2 m/s), so the rows of a robot standing safely beside a person's lane -- the state
    k_b3's and k_b4's terminal h_3 call safe -- are infeasible at u = 0 and the QP backs the robot away from a
    person who would walk past it (issue 18's corridor).  The rows use alpha_j(h) = max(alpha h, pass_rate):
    increasing in h and 0 at h = 0.  Where the disc would walk into the robot standing at X (a circle's lateral
    offset from its walk below R + ``heading`` L_0 while it still comes nearer, L_0 the walk from where the disc
    is at s = 0 to the circle: a walk that many radians off the one predicted still passes), or walks away from
    circle k, the rate is 0 and the row is the paper's: the robot must still get out of a person's lane.  0 too
    for a static obstacle, for h <= 0 (outside the set the rows pull back at alpha |h| as before) and for
    pass_by = 0."""
    if pass_by <= 0.0 or h <= 0.0 or dist <= 0.0:
        return 0.0
    vx, vy = obs[j, OVX], obs[j, OVY]
    speed = math.sqrt(vx * vx + vy * vy)
    if speed == 0.0:
        return 0.0
    cx, cy = obs[j, OX] + vx * X[3], obs[j, OY] + vy * X[3]
    for kk in range(n_circles(params)):
        d, r = circle(params, kk)
        px, py = X[0] + d * cth, X[1] + d * sth
        rx, ry = px - cx, py - cy
        coming = rx * vx + ry * vy > 0.0
        if kk == k and not coming:
            return 0.0  # walking away from the row's circle: standing, its h only grows
        if coming:
            walk = ((px - obs[j, OX]) * vx + (py - obs[j, OY]) * vy) / speed  # L_0, from where it is now
            if abs(rx * vy - ry * vx) / speed < obs[j, OR] + r + heading * max(walk, 0.0):
                return 0.0  # it would walk into the standing robot, or might if it walks a little off its line
    r_sum = dist - h
    return pass_by * speed * math.sqrt(h * (h + 2.0 * r_sum)) / dist


@njit(cache=True, error_model="numpy", fastmath=True)
def circle_rows(xdot, G, X, S, obs, params, alpha, lead, pass_by=0.0, pass_heading=0.0):
    """Rows at the flow's first sample X = phi(0) (the current state; S = S(0)) for every (obstacle j,
    footprint circle k) pair but j's nearest circle k*, whose row constraint_rows already writes:
    (G_c (M, 2), b_c (M,)), M = (K - 1) n_obs; none for the point robot (K = 1).  ``xdot``, ``G``: f(x0) and
    g(x0) of the model.  Row (j, k):

        dh_kj/dt >= -alpha h_k*j - (h_kj - h_k*j) / lead

    constraint_rows' row is the gradient of h_j = min_k h_kj where that minimum is smooth: it does not see
    another circle closing in.  A circle nearly as near (a stool between two circles of a turning robot; the
    middle circle's row does not see a turn at all) could then overtake the nearest one's h within one control
    step, below 0 (lab scenario 2: from +4.5 mm to -4 mm in 0.02 s at 1.4 rad/s).  Row (j, k) lets circle k
    close in no faster than it would reach h_k*j's level in ``lead`` seconds, plus the decay the CBF allows
    h_k*j: free while it is far behind, the CBF condition itself as it draws level (then it may be the nearest).
    The circle's gradient and the obstacle's motion enter as in constraint_rows.  With ``pass_by`` > 0 a moving
    disc's row allows at least circle k's own pass_rate (a person walking past the standing robot)."""
    n_obs, n_k = obs.shape[0], n_circles(params)
    m = (n_k - 1) * n_obs
    Gq, b = np.zeros((m, 2)), np.zeros(m)
    if m == 0:
        return Gq, b
    sf, sg = np.zeros(NX), np.zeros((NX, 2))  # S [f; 1] and S [g; 0]
    for a in range(NX):
        sf[a] = S[a, 0] * xdot[0] + S[a, 1] * xdot[1] + S[a, 2] * xdot[2] + S[a, 3]
        for c in range(2):
            sg[a, c] = S[a, 0] * G[0, c] + S[a, 1] * G[1, c] + S[a, 2] * G[2, c]
    cth, sth = math.cos(X[2]), math.sin(X[2])
    hk, dxk, dyk, distk = np.zeros(n_k), np.zeros(n_k), np.zeros(n_k), np.zeros(n_k)
    row = 0
    for j in range(n_obs):
        near = 0
        for kk in range(n_k):
            hk[kk], dxk[kk], dyk[kk], distk[kk], _ = circle_h(X, cth, sth, obs, params, j, kk)
            if hk[kk] < hk[near]:
                near = kk  # strict <: the circle constraint_rows picks
        for kk in range(n_k):
            if kk == near:
                continue
            dist = distk[kk]
            nx, ny = (dxk[kk] / dist, dyk[kk] / dist) if dist > 0.0 else (0.0, 0.0)
            dth = circle(params, kk)[0] * (ny * cth - nx * sth)
            ds = -(nx * obs[j, OVX] + ny * obs[j, OVY])
            for c in range(2):
                Gq[row, c] = nx * sg[0, c] + ny * sg[1, c] + dth * sg[2, c] + ds * sg[3, c]
            b[row] = -alpha * hk[near] - (hk[kk] - hk[near]) / lead - (nx * sf[0] + ny * sf[1] + dth * sf[2]
                                                                       + ds * sf[3])
            if pass_by > 0.0:
                extra = pass_rate(pass_by, pass_heading, X, cth, sth, obs, params, j, kk, hk[kk], dist) \
                    - (alpha * hk[near] + (hk[kk] - hk[near]) / lead)
                if extra > 0.0:
                    b[row] -= extra
            row += 1
    return Gq, b


@njit(inline="always", error_model="numpy", fastmath=True)
def constraint_rows(dynamics, backup_set, x0, phi, sens, obs, params, alpha, alpha_b, pass_by=0.0,
                    pass_heading=0.0):
    """BCBF-QP rows G u >= b along one backup flow (``pass_by`` > 0: a moving disc's rows decay at
    max(alpha h, pass_rate); 0: alpha h, the paper's).

    Returns G, shape (M, 2), b (M,), the h of each row (M,) and h_b, with
    M = (N+1) n_obs + 1: sample-major flow rows, then the terminal backup-set row last.
    """
    n_pts, n_obs = phi.shape[0], obs.shape[0]
    m = n_pts * n_obs + 1
    Gq = np.zeros((m, 2))
    b = np.zeros(m)
    hs = np.zeros(m)
    xdot, A, G = np.zeros(3), np.zeros((3, 3)), np.zeros((3, 2))
    dynamics(x0, np.zeros(2), xdot, A, G)  # f(x0) and g(x0)
    sf = np.zeros(NX)  # S [f; 1]
    sg = np.zeros((NX, 2))  # S [g; 0]
    n_k = n_circles(params)
    # h, n and dh/dtheta of each obstacle at the last sample: a static obstacle's are reused while the pose stays
    # the same (k_b3 stands: the same inputs give the same floats; only moving obstacles depend on the time s)
    last = np.empty((n_obs, 4))
    row = 0
    for i in range(n_pts):
        S = sens[i]
        for a in range(NX):
            sf[a] = S[a, 0] * xdot[0] + S[a, 1] * xdot[1] + S[a, 2] * xdot[2] + S[a, 3]
            for c in range(2):
                sg[a, c] = S[a, 0] * G[0, c] + S[a, 1] * G[1, c] + S[a, 2] * G[2, c]
        X = phi[i]
        same = i > 0 and X[0] == phi[i - 1, 0] and X[1] == phi[i - 1, 1] and X[2] == phi[i - 1, 2]
        cth, sth = math.cos(X[2]), math.sin(X[2])
        for j in range(n_obs):
            extra = 0.0  # pass_rate beyond alpha h, of a moving disc only (never the "same" branch)
            if same and obs[j, OVX] == 0.0 and obs[j, OVY] == 0.0:
                h, nx, ny, dth = last[j, 0], last[j, 1], last[j, 2], last[j, 3]
            else:
                # obstacle_h's minimum over the circles, its loop written out (see mbcbf.obstacles.nearest)
                h, dx, dy, dist, k = np.inf, 0.0, 0.0, 0.0, 0
                for kk in range(n_k):
                    hk, dxk, dyk, distk, _ = circle_h(X, cth, sth, obs, params, j, kk)
                    if hk < h:
                        h, dx, dy, dist, k = hk, dxk, dyk, distk, kk
                if dist > 0.0:
                    nx, ny = dx / dist, dy / dist
                else:
                    nx, ny = 0.0, 0.0
                # dh/dX = [n, d_k n . r(theta), -n . v_o] (mbcbf.obstacles; 0 in theta for the point robot)
                dth = circle(params, k)[0] * (ny * cth - nx * sth)
                last[j, 0], last[j, 1], last[j, 2], last[j, 3] = h, nx, ny, dth
                if pass_by > 0.0:
                    extra = max(pass_rate(pass_by, pass_heading, X, cth, sth, obs, params, j, k, h, dist)
                                - alpha * h, 0.0)
            ds = -(nx * obs[j, OVX] + ny * obs[j, OVY])
            for c in range(2):
                Gq[row, c] = nx * sg[0, c] + ny * sg[1, c] + dth * sg[2, c] + ds * sg[3, c]
            b[row] = -alpha * h - (nx * sf[0] + ny * sf[1] + dth * sf[2] + ds * sf[3])
            if pass_by > 0.0:
                b[row] -= extra
            hs[row] = h
            row += 1
    grad = np.zeros(NX)
    hb = backup_set(phi[n_pts - 1], obs, params, grad)
    S = sens[n_pts - 1]
    lf = 0.0
    for a in range(NX):
        col_f = S[a, 0] * xdot[0] + S[a, 1] * xdot[1] + S[a, 2] * xdot[2] + S[a, 3]
        lf += grad[a] * col_f
        for c in range(2):
            Gq[row, c] += grad[a] * (S[a, 0] * G[0, c] + S[a, 1] * G[1, c] + S[a, 2] * G[2, c])
    b[row] = -alpha_b * hb - lf
    hs[row] = hb
    return Gq, b, hs, hb

