"""The BCBF-QP's rows around OSQP (mbcbf.qp): the live rows, the first working set, the check of an answer.

Rows that every admissible u satisfies (min over the input box of G_i u >= b_i) cannot be active and are
dropped; the rest are scaled to unit norm.  Constraint generation starts from the WORKING_ROWS rows with
the least slack at u_des (``_smallest``: one pass, not a sort of every live row) and adds any row an
answer violates (``_check``).
"""
import numpy as np
from numba import njit

KKT_TOL = 1e-9
_U_DES_FEASIBLE, _INFEASIBLE_ROW = 1, 2
WORKING_ROWS = 8  # rows in the first constraint-generation round (and the smallest workspace)


@njit(cache=True)
def _prepare(G, b, u_max, u_des, scale):
    """The live rows -- those some u in the input box violates -- scaled to unit norm, in z = scale * u.

    The rows in z are G[:, c] / scale[c] and z_des = u_des * scale (u_max is the box in z), computed
    element by element here: the same floats as numpy's G / scale and u_des * scale (scale = 1 gives
    G and u_des themselves).  Returns Gl (k, 2), bl (k,), their indices in G, the WORKING_ROWS of them with the
    least slack at z_des (smallest first), a state: 0, _U_DES_FEASIBLE (z_des satisfies every row and the box)
    or _INFEASIBLE_ROW (a live row with no gradient, i.e. 0 >= b with b > 0), and z_des.
    """
    m = G.shape[0]
    z_des = np.empty(2)
    z_des[0], z_des[1] = u_des[0] * scale[0], u_des[1] * scale[1]
    live = np.empty(m, dtype=np.int64)
    k = 0
    for i in range(m):
        if b[i] > -(abs(G[i, 0] / scale[0]) * u_max[0] + abs(G[i, 1] / scale[1]) * u_max[1]):
            live[k] = i
            k += 1
    live = live[:k]
    Gl, bl, slack = np.empty((k, 2)), np.empty(k), np.empty(k)
    state = _U_DES_FEASIBLE if abs(z_des[0]) <= u_max[0] and abs(z_des[1]) <= u_max[1] else 0
    for r in range(k):
        i = live[r]
        g0, g1 = G[i, 0] / scale[0], G[i, 1] / scale[1]
        norm = np.hypot(g0, g1)
        if norm < 1e-12:
            return Gl, bl, live, live[:0], _INFEASIBLE_ROW, z_des
        Gl[r, 0], Gl[r, 1], bl[r] = g0 / norm, g1 / norm, b[i] / norm
        slack[r] = Gl[r, 0] * z_des[0] + Gl[r, 1] * z_des[1] - bl[r]
        if slack[r] < 0.0:
            state = 0 if state == _U_DES_FEASIBLE else state
    return Gl, bl, live, _smallest(slack, WORKING_ROWS), state, z_des


@njit(cache=True)
def _smallest(values, n):
    """np.argsort(values)[:n] in one pass (no full sort of ~10^3 rows): smallest first, ties by index, NaN last."""
    cap, m = min(n, values.size), 0
    top = np.empty(cap, dtype=np.int64)
    for i in range(values.size):
        v, at = values[i], m
        while at > 0 and (v < values[top[at - 1]] or (v == v and values[top[at - 1]] != values[top[at - 1]])):
            if at < cap:
                top[at] = top[at - 1]
            at -= 1
        if at < cap:
            top[at], m = i, min(m + 1, cap)
    return top


@njit(cache=True)
def _check(G, b, u):
    """Rows u violates (beyond KKT_TOL, most violated first) and rows active at u."""
    slack = G @ u - b
    tol = KKT_TOL * (1.0 + np.abs(b))
    bad = np.flatnonzero(slack < -tol)
    return bad[np.argsort(slack[bad])], np.flatnonzero(np.abs(slack) <= 1e-7 * (1.0 + np.abs(b)))
