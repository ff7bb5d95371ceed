"""k_b1: drive straight away from the obstacle without turning.

k_b1 = [v_max tanh(n.q / eps), 0],  h_1 = h = |p_k - c| - R_o - r_k  (the nearest pair, mbcbf.backups.base.radial)
"""
import math

from numba import njit

from ..flow import backup_flow, constraint_rows
from ..plant import unicycle
from .base import BackupController, grad_h, grad_n_dot, radial
from .stop import rows_b3


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def control_b1(X, obs, params, u, du):
    v_max, eps = params[0], params[2]
    nx, ny, kappa, vox, voy, _, off = radial(X, obs, params)
    c, s = math.cos(X[2]), math.sin(X[2])
    th = math.tanh((nx * c + ny * s) / eps)
    u[0], u[1] = v_max * th, 0.0
    g0, g1, g2, g3 = grad_n_dot(c, s, -s, c, nx, ny, kappa, vox, voy, off, X[2])
    k = v_max * (1.0 - th * th) / eps
    du[0, 0], du[0, 1], du[0, 2], du[0, 3] = k * g0, k * g1, k * g2, k * g3
    du[1, 0], du[1, 1], du[1, 2], du[1, 3] = 0.0, 0.0, 0.0, 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def set_b1(X, obs, params, grad):
    nx, ny, _, vox, voy, h, off = radial(X, obs, params)
    grad[0], grad[1], grad[2], grad[3] = grad_h(nx, ny, vox, voy, off, X[2])
    return h


@njit(cache=True)
def flow_b1(x0, obs, params, horizon, n_samples):
    return backup_flow(unicycle, control_b1, x0, obs, params, horizon, n_samples, True)  # nearest pair only


@njit(cache=True)
def rows_b1(x0, phi, sens, obs, params, alpha, alpha_b, pass_by=0.0, pass_heading=0.0):
    return constraint_rows(unicycle, set_b1, x0, phi, sens, obs, params, alpha, alpha_b, pass_by, pass_heading)


# rows_stop: the flow rows with k_b3's terminal row (they do not depend on the controller: rows_b3)
STRAIGHT_AWAY = BackupController("straight away", control_b1, set_b1, flow_b1, rows_b1, rows_b3)
