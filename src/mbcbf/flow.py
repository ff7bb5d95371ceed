"""Backup flow phi_b(tau, x) with its sensitivity S = dphi_b/dX, and the BCBF constraint rows.

The flow runs on the time-augmented state X = [x, y, theta, s] with s' = 1, which handles
constant-velocity obstacles exactly.  With F(X) = [f(x) + g(x) k_b(X); 1] the sensitivity obeys
the variational equation dS/dtau = J(phi) S, S(0) = I, with J = dF/dX.  Both are integrated
together by RK4 with the fixed step T / N_tau, and sampled at tau_i = i T / N_tau, i = 0..N_tau.

Constraint rows (paper, eq. bcf_fin, discretised), written G u >= b:
    Lf h_tau_i + Lg h_tau_i u >= -alpha h(phi(tau_i))          for every sample i and obstacle j
    Lf h_b     + Lg h_b     u >= -alpha_b h_b(phi(T))
with Lf = dh/dphi S [f(x); 1] and Lg = dh/dphi S [g(x); 0].

The kernels are written with scalar loops: 4x4 products through numpy's ``@`` cost more in call
overhead than in arithmetic at this size.
"""
import math

import numpy as np
from numba import njit

from .obstacles import OR, OVX, OVY, OX, OY

NX = 4  # time-augmented state dimension


@njit(cache=True)
def _closed_loop(dynamics, control, X, obs, params, u, du, xdot, A, G, F, J):
    """Fill F = [f + g k_b; 1] (4,) and J = dF/dX (4, 4) at X."""
    control(X, obs, params, u, du)
    dynamics(X[:3], u, xdot, A, G)
    for i in range(3):
        F[i] = xdot[i]
        for k in range(NX):
            acc = G[i, 0] * du[0, k] + G[i, 1] * du[1, k]
            if k < 3:
                acc += A[i, k]
            J[i, k] = acc
    F[3] = 1.0
    for k in range(NX):
        J[3, k] = 0.0


@njit(cache=True)
def _matmul_acc(J, S, out):
    """out = J @ S for 4x4 arrays."""
    for i in range(NX):
        for k in range(NX):
            acc = 0.0
            for m in range(NX):
                acc += J[i, m] * S[m, k]
            out[i, k] = acc


@njit(cache=True)
def backup_flow(dynamics, control, x0, obs, params, horizon, n_samples):
    """phi at tau_i, shape (N+1, 4), and S at tau_i, shape (N+1, 4, 4); X(0) = [x0, 0]."""
    dt = horizon / n_samples
    phi = np.zeros((n_samples + 1, NX))
    sens = np.zeros((n_samples + 1, NX, NX))
    u, du = np.zeros(2), np.zeros((2, NX))
    xdot, A, G = np.zeros(3), np.zeros((3, 3)), np.zeros((3, 2))
    Fk = np.zeros((4, NX))  # k1..k4
    Jk = np.zeros((NX, NX))
    Sk = np.zeros((4, NX, NX))  # K1..K4 = J_k (S + c dt K_{k-1})
    Xs, Ss = np.zeros(NX), np.zeros((NX, NX))
    X = phi[0]
    X[:3] = x0
    S = sens[0]
    for i in range(NX):
        S[i, i] = 1.0
    coef = (0.0, 0.5, 0.5, 1.0)
    for step in range(n_samples):
        for st in range(4):
            c = coef[st] * dt
            for a in range(NX):
                Xs[a] = X[a] + c * Fk[st - 1, a] if st > 0 else X[a]
                for b in range(NX):
                    Ss[a, b] = S[a, b] + c * Sk[st - 1, a, b] if st > 0 else S[a, b]
            _closed_loop(dynamics, control, Xs, obs, params, u, du, xdot, A, G, Fk[st], Jk)
            _matmul_acc(Jk, Ss, Sk[st])
        Xn, Sn = phi[step + 1], sens[step + 1]
        w = dt / 6.0
        for a in range(NX):
            Xn[a] = X[a] + w * (Fk[0, a] + 2.0 * Fk[1, a] + 2.0 * Fk[2, a] + Fk[3, a])
            for b in range(NX):
                Sn[a, b] = S[a, b] + w * (Sk[0, a, b] + 2.0 * Sk[1, a, b] + 2.0 * Sk[2, a, b] + Sk[3, a, b])
        X, S = Xn, Sn
    return phi, sens


@njit(cache=True)
def constraint_rows(dynamics, backup_set, x0, phi, sens, obs, params, alpha, alpha_b):
    """BCBF-QP rows G u >= b along one backup flow.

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
    row = 0
    for i in range(n_pts):
        S = sens[i]
        for a in range(NX):
            sf[a] = S[a, 0] * xdot[0] + S[a, 1] * xdot[1] + S[a, 2] * xdot[2] + S[a, 3]
            for c in range(2):
                sg[a, c] = S[a, 0] * G[0, c] + S[a, 1] * G[1, c] + S[a, 2] * G[2, c]
        X = phi[i]
        for j in range(n_obs):
            dx = X[0] - (obs[j, OX] + obs[j, OVX] * X[3])
            dy = X[1] - (obs[j, OY] + obs[j, OVY] * X[3])
            dist = math.sqrt(dx * dx + dy * dy)
            h = dist - obs[j, OR]
            if dist > 0.0:
                nx, ny = dx / dist, dy / dist
            else:
                nx, ny = 0.0, 0.0
            ds = -(nx * obs[j, OVX] + ny * obs[j, OVY])
            # dh/dX = [n, 0, -n . v_o]
            for c in range(2):
                Gq[row, c] = nx * sg[0, c] + ny * sg[1, c] + ds * sg[3, c]
            b[row] = -alpha * h - (nx * sf[0] + ny * sf[1] + ds * sf[3])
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
