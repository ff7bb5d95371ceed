"""The backup-controller interface and the geometry the paper's controllers share.

A backup controller is two njit functions over the time-augmented state X = [x, y, theta, s]
(s is the absolute time, so that obstacles move as p_o + v_o s), the packed obstacles
``obs`` (shape (n_obs, 5)) and ``params = [v_max, w_max, eps]``.  They write into
preallocated arrays so that the flow's inner loop never allocates:

- ``control(X, obs, params, u, du)``: fills u = k_b(X), shape (2,), and du = dk_b/dX, (2, 4);
- ``backup_set(X, obs, params, grad) -> h_b``: returns h_b(X) and fills grad = dh_b/dX, (4,).

Both reference the obstacle nearest to X.  A new controller is a module with these two
functions, two cached njit wrappers that bind them and the model into mbcbf.flow's kernels:

- ``flow(x0, obs, params, horizon, n_samples) -> (phi, S)`` = backup_flow(model, control, ...);
- ``rows(x0, phi, S, obs, params, alpha, alpha_b) -> (G, b, hs, h_b)`` = constraint_rows(model, backup_set, ...);

and a ``BackupController`` record; add it to ``mbcbf.backups.DEFAULT_BACKUPS``.
"""
import math
from dataclasses import dataclass
from typing import Callable

from numba import njit

from ..obstacles import OR, OVX, OVY, OX, OY, nearest


@dataclass(frozen=True)
class BackupController:
    name: str
    control: Callable
    backup_set: Callable
    flow: Callable
    rows: Callable


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def radial(X, obs):
    """Nearest obstacle at X: n = (p - p_o)/|p - p_o| as (nx, ny), |p - p_o|, v_o and h."""
    j = nearest(X, obs)
    dx = X[0] - (obs[j, OX] + obs[j, OVX] * X[3])
    dy = X[1] - (obs[j, OY] + obs[j, OVY] * X[3])
    dist = max(math.sqrt(dx * dx + dy * dy), 1e-9)
    return dx / dist, dy / dist, dist, obs[j, OVX], obs[j, OVY], dist - obs[j, OR]


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def grad_n_dot(ax, ay, dax, day, nx, ny, dist, vox, voy):
    """Gradient of n . a(theta) w.r.t. X = [x, y, theta, s], as a 4-tuple.

    dn/dp = P = (I - n n^T)/|p - p_o| and dn/ds = -P v_o, so d(n.a)/dp = a^T P,
    d/dtheta = n . da/dtheta and d/ds = -a^T P v_o.
    """
    an = ax * nx + ay * ny
    px, py = (ax - an * nx) / dist, (ay - an * ny) / dist
    return px, py, nx * dax + ny * day, -(px * vox + py * voy)
