"""The BCBF-QP's rows around OSQP (mbcbf.qp): the live rows, the first working set, the check of an answer.

Rows that every admissible u satisfies (min over the input box of G_i u >= b_i) cannot be active and are
dropped; the rest are scaled to unit norm.  Constraint generation starts from the WORKING_ROWS rows with
the least slack at u_des (``_smallest``: one pass, not a sort of every live row) and adds any row an
answer violates (``_check``).  Before OSQP sees a working set, ``_empty`` clips the input box by its rows (two
unknowns: a convex polygon): when nothing is left, even with every row relaxed by 10 x the polish's tolerance,
no answer can pass the polish's KKT check, so the set is infeasible and OSQP is not asked (its infeasibility
detection, or its iteration limit on a nearly infeasible set, was the costliest part of a step in a building).
"""
import numpy as np
from numba import njit

KKT_TOL = 1e-9
_U_DES_FEASIBLE, _INFEASIBLE_ROW = 1, 2
WORKING_ROWS = 8  # rows in the first constraint-generation round (and the smallest workspace)
EMPTY_RELAX = 10.0 * KKT_TOL  # _empty's relaxation of each row, relative to 1 + |b_i|: wider than the polish's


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


@njit(cache=True)
def _empty(G, b, u_max):
    """True when no z has G z >= b - EMPTY_RELAX (1 + |b|) and |z_k| <= u_max_k + EMPTY_RELAX (1 + u_max_k).

    G's rows must have unit norm (as ``_prepare`` gives them).  The box, clipped by each row in turn
    (Sutherland-Hodgman on a convex polygon: each clip adds at most one vertex), is empty or not.  The relaxed set
    holds a disc of radius 9 KKT_TOL about any point that passes the polish's check (rows relaxed by KKT_TOL), far
    above the clip's rounding, so True means that no candidate of the polish can be certified.  A polygon
    reduced to a point or a segment counts as not empty.
    """
    m = G.shape[0]
    cap = 4 + m
    px, py, qx, qy = np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap)
    bx = u_max[0] + EMPTY_RELAX * (1.0 + u_max[0])
    by = u_max[1] + EMPTY_RELAX * (1.0 + u_max[1])
    px[0], py[0], px[1], py[1], px[2], py[2], px[3], py[3] = bx, by, -bx, by, -bx, -by, bx, -by
    n = 4
    for i in range(m):
        a0, a1 = G[i, 0], G[i, 1]
        c = b[i] - EMPTY_RELAX * (1.0 + abs(b[i]))
        k = 0
        for j in range(n):
            jn = j + 1 if j + 1 < n else 0
            sj = a0 * px[j] + a1 * py[j] - c
            sn = a0 * px[jn] + a1 * py[jn] - c
            if sj >= 0.0:
                qx[k], qy[k] = px[j], py[j]
                k += 1
            if (sj >= 0.0) != (sn >= 0.0):  # the edge crosses the row's line
                t = sj / (sj - sn)
                qx[k], qy[k] = px[j] + t * (px[jn] - px[j]), py[j] + t * (py[jn] - py[j])
                k += 1
        if k == 0:
            return True
        px, qx = qx, px
        py, qy = qy, py
        n = k
    return False
