"""k_b0: turn away from the obstacle and drive forward; k_b2 = -k_b0 turns toward it and reverses.

k_b0 = [v_max, w_max tanh(n.r / eps)],  h_0 = n . (q v_max - v_o)
k_b2 = -k_b0,                           h_2 = n . (-q v_max - v_o)   (obstacle frame)
with q = [cos, sin], r = [-sin, cos], dq/dtheta = r and dr/dtheta = -q.
"""
import math

from numba import njit

from ..flow import backup_flow, constraint_rows
from ..plant import unicycle
from .base import BackupController, grad_n_dot, radial
from .stop import rows_b3


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _turn_away(X, obs, params, u, du, sign):
    v_max, w_max, eps = params[0], params[1], params[2]
    nx, ny, kappa, vox, voy, _, off = radial(X, obs, params)
    c, s = math.cos(X[2]), math.sin(X[2])
    th = math.tanh((-nx * s + ny * c) / eps)
    u[0], u[1] = sign * v_max, sign * w_max * th
    g0, g1, g2, g3 = grad_n_dot(-s, c, -c, -s, nx, ny, kappa, vox, voy, off, X[2])
    k = sign * w_max * (1.0 - th * th) / eps
    du[0, 0], du[0, 1], du[0, 2], du[0, 3] = 0.0, 0.0, 0.0, 0.0
    du[1, 0], du[1, 1], du[1, 2], du[1, 3] = k * g0, k * g1, k * g2, k * g3


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _heading_set(X, obs, params, grad, sign):
    v_max = params[0]
    nx, ny, kappa, vox, voy, _, off = radial(X, obs, params)
    c, s = math.cos(X[2]), math.sin(X[2])
    ax, ay = sign * v_max * c - vox, sign * v_max * s - voy
    grad[0], grad[1], grad[2], grad[3] = grad_n_dot(ax, ay, -sign * v_max * s, sign * v_max * c, nx, ny, kappa,
                                                    vox, voy, off, X[2])
    return nx * ax + ny * ay


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def control_b0(X, obs, params, u, du):
    _turn_away(X, obs, params, u, du, 1.0)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def set_b0(X, obs, params, grad):
    return _heading_set(X, obs, params, grad, 1.0)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def control_b2(X, obs, params, u, du):
    _turn_away(X, obs, params, u, du, -1.0)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def set_b2(X, obs, params, grad):
    return _heading_set(X, obs, params, grad, -1.0)


@njit(cache=True)
def flow_b0(x0, obs, params, horizon, n_samples):
    return backup_flow(unicycle, control_b0, x0, obs, params, horizon, n_samples, True)  # nearest pair only


@njit(cache=True)
def rows_b0(x0, phi, sens, obs, params, alpha, alpha_b, pass_by=0.0, pass_heading=0.0):
    return constraint_rows(unicycle, set_b0, x0, phi, sens, obs, params, alpha, alpha_b, pass_by, pass_heading)


@njit(cache=True)
def flow_b2(x0, obs, params, horizon, n_samples):
    return backup_flow(unicycle, control_b2, x0, obs, params, horizon, n_samples, True)  # nearest pair only


@njit(cache=True)
def rows_b2(x0, phi, sens, obs, params, alpha, alpha_b, pass_by=0.0, pass_heading=0.0):
    return constraint_rows(unicycle, set_b2, x0, phi, sens, obs, params, alpha, alpha_b, pass_by, pass_heading)


# rows_stop: the flow rows with k_b3's terminal row (they do not depend on the controller: rows_b3)
TURN_AWAY = BackupController("turn away, drive forward", control_b0, set_b0, flow_b0, rows_b0, rows_b3)
TURN_TOWARD_REVERSE = BackupController("turn toward, reverse", control_b2, set_b2, flow_b2, rows_b2, rows_b3)
