"""The backup-controller interface and the geometry the paper's controllers share.

A backup controller is two njit functions over the time-augmented state X = [x, y, theta, s]
(s is the absolute time, so that obstacles move as p_o + v_o s), the packed obstacles
``obs`` (shape (n_obs, N_COLS): discs and segments, mbcbf.obstacles) and ``params`` =
[v_max, w_max, eps, K, d_0, r_0, ...] (mbcbf.footprint.kernel_params; [v_max, w_max, eps] alone is
the point robot).  They write into
preallocated arrays so that the flow's inner loop never allocates:

- ``control(X, obs, params, u, du)``: fills u = k_b(X), shape (2,), and du = dk_b/dX, (2, 4);
- ``backup_set(X, obs, params, grad) -> h_b``: returns h_b(X) and fills grad = dh_b/dX, (4,).

Both reference the (footprint circle, obstacle) pair nearest to X (``radial``).  A new controller
is a module with these two
functions, two cached njit wrappers that bind them and the model into mbcbf.flow's kernels:

- ``flow(x0, obs, params, horizon, n_samples) -> (phi, S)`` = backup_flow(model, control, ...);
- ``rows(x0, phi, S, obs, params, alpha, alpha_b, pass_by=0.0, pass_heading=0.0) -> (G, b, hs, h_b)`` =
  constraint_rows(model, backup_set, ...);

and a ``BackupController`` record; add it to ``mbcbf.backups.DEFAULT_BACKUPS``.
"""
import math
from dataclasses import dataclass
from typing import Callable, Optional

from numba import njit

from ..obstacles import OVX, OVY, circle, nearest


@dataclass(frozen=True)
class BackupController:
    name: str
    control: Callable
    backup_set: Callable
    flow: Callable
    rows: Callable
    # the same rows with k_b3's set h_3 as the terminal row ("this maneuver for T, then stop";
    # FilterConfig.terminal = "stop"); None where the controller's own set already is h_3
    rows_stop: Optional[Callable] = None


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def radial(X, obs, params):
    """The nearest (footprint circle k, obstacle j) pair at X: (nx, ny, kappa, vox, voy, h, d_k).

    n = (p_k - c)/|p_k - c| with c the nearest point of obstacle j (mbcbf.obstacles.closest_point);
    kappa is the curvature of h's level set there, dn/dp = kappa (I - n n^T): 1/|p_k - c| at a disc
    or a segment's end point, 0 in a segment's interior (n is its constant normal); v_o the obstacle's
    velocity (0 for a segment), h = |p_k - c| - R_j - r_k, and d_k the circle's offset along the
    heading (0 for the point robot).
    """
    j, h, dx, dy, dist, k, inner = nearest(X, obs, params)
    dist = max(dist, 1e-9)
    off = circle(params, k)[0]
    return dx / dist, dy / dist, 0.0 if inner else 1.0 / dist, obs[j, OVX], obs[j, OVY], h, off


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def grad_n_dot(ax, ay, dax, day, nx, ny, kappa, vox, voy, off, theta):
    """Gradient of n . a(theta) w.r.t. X = [x, y, theta, s], as a 4-tuple (n, kappa, v_o, d_k from radial).

    n is taken at the circle centre p_k = p + d_k q(theta): dn/dp_k = P = kappa (I - n n^T), dp_k/dtheta
    = d_k r(theta) and dn/ds = -P v_o, so d(n.a)/dp = a^T P, d/dtheta = n . da/dtheta + d_k a^T P r and
    d/ds = -a^T P v_o.
    """
    an = ax * nx + ay * ny
    px, py = (ax - an * nx) * kappa, (ay - an * ny) * kappa
    dth = nx * dax + ny * day
    if off != 0.0:
        dth += off * (py * math.cos(theta) - px * math.sin(theta))
    return px, py, dth, -(px * vox + py * voy)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def grad_h(nx, ny, vox, voy, off, theta):
    """dh/dX = [n, d_k n . r(theta), -n . v_o] of the nearest pair (radial's values), as a 4-tuple."""
    return nx, ny, off * (ny * math.cos(theta) - nx * math.sin(theta)), -(nx * vox + ny * voy)
