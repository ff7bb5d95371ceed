"""k_b3: stop and hold (u = 0), the backup for confined space.

    k_b3 = [0, 0],   h_3(X) = min_j min_{t >= s} h_j(p, t)        (X = [x, y, theta, s])

The paper's backups (k_b0 turn away, k_b1 straight away, k_b2 turn toward and reverse) each react to the
nearest obstacle and, between two walls, lead into the other one, so their C_E is nearly empty in a
corridor.  A kinematic robot can stop at once, and a standing robot keeps h constant against static
structure.  k_b3 is that maneuver.

Backup set.  For a disc j at constant velocity v_j, with d = p - p_j(s), |d| = dist and n = d / dist,
the distance |p - p_j(t)| = |d - v_j (t - s)| is the norm of an affine function of t, hence convex in t.
Its smallest value over t >= s is therefore

    receding or static (d . v_j <= 0):  dist                              (d/dt dist = -n . v_j >= 0)
    approaching        (d . v_j > 0):  |e|, e = d - (d . v_j / |v_j|^2) v_j  (the closest approach)

and h_3,j is that minus R_j; h_3 is the smallest over all obstacles (not only the nearest: a person who
is not the nearest obstacle now may be the one who walks into a standing robot later).  Its gradient is
[n, 0, -n . v_j] on the first branch and [e / |e|, 0, 0] on the second (e does not change with s); on the
switching line d . v_j = 0 both are [n, 0, 0], so h_3,j is C^1.  Against a static obstacle h_3,j = h_j,
which is 0 on the boundary of the safe set, as the paper's heading set -n . v_o of a robot with v = 0
(turn_away._heading_set with sign 0) is; the difference is what happens with a moving person: that set
is >= 0 only while the person recedes and says nothing about a person walking past.

Why C_B^3 = {X : h_3(X) >= 0} is a backup set in the paper's sense (forward invariant under k_b3 and
inside the safe set C_S = {h >= 0}):

1. C_B^3 is in C_S: the minimum over t >= s includes t = s, so h_3(X) <= h(X).
2. Under k_b3 the state is X(r) = [p, theta, s + r] (only time moves), and h_3(X(r)) is a minimum over
   the shrinking set t >= s + r, so it never decreases: C_B^3 is forward invariant, exactly, and
   not only along the horizon T.  Beyond T a standing robot is therefore safe for ever: against static
   structure (h constant) and against people who keep their velocity (the convexity above).
3. Hence C_E^3 (every sampled h >= 0 along the standing flow on [0, T] and h_3(phi(T)) >= 0) holds
   exactly the states from which standing still is safe for all time (up to the sampling of tau_i,
   as for every backup).  A person who walks straight at the robot leaves C_E^3 (h_3 < 0 however far
   away that person is), and the filter must use an evasive backup: that is the case the paper's
   three stay for.  A person who keeps walking (constant velocity) is the model here, as in the flow
   rows; one who turns toward the robot later is a new obstacle state at that step.

The BCBF rows of k_b3 (mbcbf.flow.constraint_rows): the flow is phi(tau) = [p, theta, s + tau] and
S = I, so row i of obstacle j reads (n_j . q) v >= -alpha h_j(p, s + tau_i) + n_j . v_j, a plain CBF
row for a static obstacle and its time-shifted copy for a moving one.  Against static structure alone
the QP is the plain CBF-QP on h, which lets the robot drive along a wall at any h > 0.

Exact skip of far obstacles (``reachable``): mbcbf.reach.reachable_flow's skip is exact for
controllers that use the nearest obstacle only; h_3 uses every moving one, so it is not used here.
Instead every moving obstacle and the nearest one are kept, and a static obstacle j is left out when
min(alpha, alpha_b) h_j(x) >= v_max (plus slack): with S = I its flow rows (n . q) v >= -alpha h_j and,
were it the argmin of h_3, its terminal row (|grad_p| = 1, Lf h_3 >= 0) hold for every admissible u,
and h_3 and min h are decided by a nearer obstacle, so C_E membership, the rows that can be active, and
hence u, are those with every obstacle.
"""
import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
from numba import njit

from ..flow import constraint_rows
from ..obstacles import OR, OVX, OVY, OX, OY, circle, circle_h, n_circles
from ..plant import unicycle
from ..reach import SKIP_SLACK, _footprint_bounds, _rho0
from .base import BackupController


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def control_b3(X, obs, params, u, du):
    u[0], u[1] = 0.0, 0.0
    for a in range(4):
        du[0, a], du[1, a] = 0.0, 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def h3_pair(X, obs, params):
    """h_3(X) and its gradient's parts (h3_min's first seven values)."""
    h, gx, gy, kap, d, vx, vy, _, _ = h3_min(X, obs, params)
    return h, gx, gy, kap, d, vx, vy


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def h3_min(X, obs, params):
    """h_3(X) = min_j (min over t >= s of h_j(p, t)) and what its gradient is made of (module docstring), over
    the footprint's circles: a wall or a standing obstacle counts with its distance now (mbcbf.obstacles.obstacle_h;
    segments: to their nearest point); a moving disc, per circle k, with its closest approach while it approaches
    circle k and its distance now while it recedes.

    Returns (h_3, gx, gy, kappa, d_k, vx, vy, j, approaching) of the minimising (circle k, obstacle j) (j = -1
    without obstacles; approaching: j is a moving disc and h_3 its closest approach): g = dh_3/dp_k (a unit
    vector: the normal n, or e/|e| at the closest approach), kappa with dg/dp_k = kappa (I - g g^T) (1/dist at a
    disc or a segment's end or for a receding disc, 0 in a segment's interior and for an approaching disc, whose
    e/|e| is the fixed normal of its line), d_k the circle's offset and v_j the obstacle's velocity (0 when it
    approaches: then dh_3/ds = 0 and dg/ds = 0; else dh_3/ds = -g . v_j and dg/ds = -kappa (I - g g^T) v_j).
    """
    best, bgx, bgy, bkap, bd, bvx, bvy = np.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    bj, bapp = -1, False
    c, s = math.cos(X[2]), math.sin(X[2])
    for j in range(obs.shape[0]):
        vx, vy = obs[j, OVX], obs[j, OVY]
        vv = vx * vx + vy * vy
        for k in range(n_circles(params)):
            d, r = circle(params, k)
            if vv == 0.0:  # a wall or a standing obstacle: the distance now (obstacle_h's pairs, in its order)
                h, dx, dy, dist, inner = circle_h(X, c, s, obs, params, j, k)
                if h < best:
                    dist = max(dist, 1e-9)
                    best, bgx, bgy, bd, bvx, bvy = h, dx / dist, dy / dist, d, 0.0, 0.0
                    bkap = 0.0 if inner else 1.0 / dist
                    bj, bapp = j, False
                continue
            # a moving disc (a zero-length core: its centre)
            dx = X[0] + d * c - (obs[j, OX] + vx * X[3])
            dy = X[1] + d * s - (obs[j, OY] + vy * X[3])
            dv = dx * vx + dy * vy
            if dv > 0.0:  # approaching circle k: the closest approach, e = d - (d.v / |v|^2) v
                ex, ey = dx - dv / vv * vx, dy - dv / vv * vy
                e = math.sqrt(ex * ex + ey * ey)
                h = e - obs[j, OR] - r
                if h < best:
                    best, bkap, bd, bvx, bvy = h, 0.0, d, 0.0, 0.0
                    bj, bapp = j, True
                    if e > 1e-9:
                        bgx, bgy = ex / e, ey / e
                    else:  # heading straight at the robot: any side is as good (h_3 = -R < 0 here)
                        bgx, bgy = -vy / math.sqrt(vv), vx / math.sqrt(vv)
            else:  # receding: the distance now
                dist = max(math.sqrt(dx * dx + dy * dy), 1e-9)
                h = dist - obs[j, OR] - r
                if h < best:
                    best, bgx, bgy, bkap, bd, bvx, bvy = h, dx / dist, dy / dist, 1.0 / dist, d, vx, vy
                    bj, bapp = j, False
    return best, bgx, bgy, bkap, bd, bvx, bvy, bj, bapp


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def set_b3(X, obs, params, grad):
    """h_3(X) (h3_pair) with its gradient [g, d_k g . r(theta), -g . v_j]: e does not change with s while the
    disc approaches (v_j is then returned as 0), and p_k = p + d_k q(theta)."""
    h, gx, gy, _, d, vx, vy = h3_pair(X, obs, params)
    c, s = math.cos(X[2]), math.sin(X[2])
    grad[0], grad[1], grad[2], grad[3] = gx, gy, d * (-gx * s + gy * c), -(gx * vx + gy * vy)
    if h == np.inf:
        grad[0], grad[1], grad[2], grad[3] = 0.0, 0.0, 0.0, 0.0
    return h


@njit(cache=True)
def flow_b3(x0, obs, params, horizon, n_samples):
    """backup_flow of k_b3 (u = 0) written out: every RK4 increment of x, y, theta and S is zero, so phi = [x0, s_i]
    and S = I exactly, and s follows RK4's own sum s + dt/6 (1 + 2 + 2 + 1) (test_core_stop holds it to backup_flow)."""
    dt = horizon / n_samples
    h6 = dt / 6.0
    phi = np.zeros((n_samples + 1, 4))
    sens = np.zeros((n_samples + 1, 4, 4))
    for i in range(n_samples + 1):
        phi[i, :3] = x0
        if i > 0:
            phi[i, 3] = phi[i - 1, 3] + h6 * (1.0 + 2.0 * 1.0 + 2.0 * 1.0 + 1.0)
        for a in range(4):
            sens[i, a, a] = 1.0
    return phi, sens


@njit(cache=True)
def rows_b3(x0, phi, sens, obs, params, alpha, alpha_b, pass_by=0.0, pass_heading=0.0):
    return constraint_rows(unicycle, set_b3, x0, phi, sens, obs, params, alpha, alpha_b, pass_by, pass_heading)


@njit(cache=True)
def _keep_mask(x0, obs, params, gain):
    """Obstacles whose rows may matter for k_b3: every moving one, the nearest, and the static ones whose lower
    bound rho_j - D of h_j(x0) (mbcbf.reach.reachable_flow's footprint bound) has gain * (rho_j - D) <
    v_max + d w_max (+ slack), d = max_k |d_k|: with the robot standing, S = I and a static row reads
    n.q v + d_k (n.r) w >= -alpha h_j, never live beyond that bound.  gain = min(alpha, alpha_b)."""
    n = obs.shape[0]
    keep = np.zeros(n, dtype=np.bool_)
    big, _, off = _footprint_bounds(params)
    bound = (params[0] + off * params[1]) * (1.0 + 1e-9) + SKIP_SLACK
    best, best_h = 0, np.inf
    for j in range(n):
        h = _rho0(x0, obs, j) - big
        if h < best_h:
            best, best_h = j, h
        moving = obs[j, OVX] != 0.0 or obs[j, OVY] != 0.0
        keep[j] = moving or not gain * (h - SKIP_SLACK) >= bound
    if n:
        keep[best] = True
    return keep


def reachable(flow, x0, obs, params, config):
    """``(obs_used, phi, S)`` for k_b3 (the exact skip of the module docstring); rows keep their order."""
    phi, sens = flow(x0, obs[:0], params, config.horizon, config.n_samples)  # u = 0: the flow needs no obstacle
    if obs.shape[0] < 2:
        return obs, phi, sens
    keep = _keep_mask(x0, obs, params, min(config.alpha, config.alpha_b))
    return (obs if keep.all() else obs[keep]), phi, sens


@dataclass(frozen=True)
class HoldingController(BackupController):
    """A backup that holds the robot where it is: ``reachable`` replaces mbcbf.reach.reachable_flow's
    skip (called as ``reachable(flow, x0, obs, params, config)``), and ``evasive = False`` puts it after the
    evasive backups in the filter's fallback order (mbcbf.filter)."""

    reachable: Optional[Callable] = None
    evasive: bool = False


STOP = HoldingController("stop and hold", control_b3, set_b3, flow_b3, rows_b3, reachable=reachable)
