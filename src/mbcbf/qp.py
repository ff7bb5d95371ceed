"""The BCBF-QP on u = [v, w], solved with OSQP (set up once, updated every step).

    minimise    |u - u_des|^2                 (P = I, q = -u_des, up to a factor 2)
    subject to  G u >= b                      (the BCBF rows of mbcbf.flow.constraint_rows)
                -u_max <= u <= u_max

OSQP's ADMM answer, at a loose tolerance (``eps``), only needs to find the active set; it is
then polished exactly: the constraints that OSQP's duals mark active (at most two matter for
two unknowns) are solved as equalities, and the candidate is kept only if it satisfies the KKT
conditions (primal feasible, multipliers >= 0), which certifies it as the exact optimum.  If
no candidate is certified, OSQP re-solves at ``eps_refine`` and the polish is tried again.
OSQP's own polishing is off: osqp 1.x prints "Polishing not needed" to stdout, which would
pollute node output.
"""
from dataclasses import dataclass

import numpy as np
import osqp
from numba import njit
from scipy import sparse

INF = 1e30  # OSQP's infinity
KKT_TOL = 1e-9


@dataclass(frozen=True)
class QPSolution:
    u: np.ndarray  # shape (2,); NaN when not solved
    solved: bool
    status: str  # OSQP status, "+polished" when the exact polish certified it
    active: np.ndarray  # indices of active rows of G (int array)
    iterations: int


class BcbfQP:
    """One OSQP workspace for a fixed number of BCBF rows; ``solve`` updates and re-solves it."""

    def __init__(self, n_rows: int, u_max, eps: float = 1e-3, max_iter: int = 4000, eps_refine: float = 1e-7):
        self.n_rows = n_rows
        self.u_max = np.asarray(u_max, dtype=float)
        m = n_rows + 2
        # Dense column pattern for G plus the identity for the input bounds (CSC order).
        indices = np.concatenate([np.arange(n_rows), [n_rows], np.arange(n_rows), [n_rows + 1]])
        indptr = np.array([0, n_rows + 1, 2 * n_rows + 2])
        self._pattern = (indices, indptr, (m, 2))
        self._lower = np.concatenate([np.zeros(n_rows), -self.u_max])
        self._upper = np.concatenate([np.full(n_rows, INF), self.u_max])
        self._eps, self._max_iter, self._eps_refine = eps, max_iter, eps_refine
        self._solver = None

    def _ax(self, G):
        return np.concatenate([G[:, 0], [1.0], G[:, 1], [1.0]])

    def _setup(self, G, b, u_des):
        data = self._ax(G)
        data[data == 0.0] = 1e-12  # keep every entry structural so Ax updates fit the pattern
        A = sparse.csc_matrix((data, *self._pattern[:2]), shape=self._pattern[2])
        self._lower[: self.n_rows] = b
        self._solver = osqp.OSQP()
        self._solver.setup(
            P=sparse.identity(2, format="csc"), q=-u_des, A=A, l=self._lower, u=self._upper,
            eps_abs=self._eps, eps_rel=self._eps, max_iter=self._max_iter, polishing=False,
            verbose=False, warm_starting=True, check_termination=5,
        )

    def solve(self, G, b, u_des) -> QPSolution:
        """Solve for rows G (n_rows, 2), b (n_rows,) and the desired input u_des (2,)."""
        if G.shape != (self.n_rows, 2):
            raise ValueError(f"G must have shape ({self.n_rows}, 2); got {G.shape}")
        u_des = np.asarray(u_des, dtype=float)
        if np.all(G @ u_des >= b) and np.all(np.abs(u_des) <= self.u_max):
            # u_des is feasible, so it is the optimum (KKT with zero multipliers): no solve needed.
            return QPSolution(u_des.copy(), True, "unconstrained", np.zeros(0, dtype=int), 0)
        if self._solver is None:
            self._setup(G, b, u_des)
        self._lower[: self.n_rows] = b
        self._solver.update(q=-u_des, l=self._lower, Ax=self._ax(G))
        res = self._solver.solve(raise_error=False)
        polished = self._polish(G, b, u_des, res.y) if res.y is not None else None
        if polished is None:  # rare: refine the active set at a tight tolerance
            self._solver.update_settings(eps_abs=self._eps_refine, eps_rel=self._eps_refine)
            res = self._solver.solve(raise_error=False)
            self._solver.update_settings(eps_abs=self._eps, eps_rel=self._eps)
            polished = self._polish(G, b, u_des, res.y) if res.y is not None else None
        status = res.info.status
        if polished is not None:
            u, active = polished
            return QPSolution(u, True, status + "+polished", active, res.info.iter)
        if res.info.status_val == osqp.SolverStatus.OSQP_SOLVED:
            u = np.clip(res.x, -self.u_max, self.u_max)
            slack = G @ u - b
            ok = bool(np.all(slack >= -1e-6))
            active = np.flatnonzero(np.abs(slack) <= 1e-6)
            return QPSolution(u if ok else np.full(2, np.nan), ok, status, active, res.info.iter)
        return QPSolution(np.full(2, np.nan), False, status, np.zeros(0, dtype=int), res.info.iter)

    def _polish(self, G, b, u_des, y):
        """Exact optimum from OSQP's active set, or None if no candidate passes the KKT check."""
        u = np.zeros(2)
        if not _kkt_polish(G, b, self.u_max, y, u_des, u):
            return None
        slack = G @ u - b
        return u, np.flatnonzero(np.abs(slack) <= 1e-7 * (1.0 + np.abs(b)))


@njit(cache=True, inline="always")
def _row(G, b, u_max, i):
    """Row i of all constraints a_i u >= c_i: the BCBF rows, then -u >= -u_max, then u >= -u_max."""
    m = G.shape[0]
    if i < m:
        return G[i, 0], G[i, 1], b[i]
    k = i - m
    sign = -1.0 if k < 2 else 1.0
    return (sign if k % 2 == 0 else 0.0), (sign if k % 2 == 1 else 0.0), -u_max[k % 2]


@njit(cache=True)
def _kkt_polish(G, b, u_max, y, u_des, out):
    """Write into out the exact QP optimum on OSQP's active set; False if no candidate is certified.

    Candidates: no active row, each of the (up to) four rows with the largest duals alone, and
    each pair of them.  A candidate is accepted when it is primal feasible and its multipliers
    are >= 0, which are the KKT conditions of this convex QP, so it is the exact optimum.
    """
    m = G.shape[0]
    n_all = m + 4
    dual = np.zeros(n_all)
    for i in range(m):
        dual[i] = -y[i]  # OSQP: y < 0 at an active lower bound
    for k in range(2):
        dual[m + k] = max(y[m + k], 0.0)  # upper input bound active
        dual[m + 2 + k] = max(-y[m + k], 0.0)  # lower input bound active
    order = np.argsort(-dual)
    cand = [int(i) for i in order[:4] if dual[i] > 1e-10]
    sets = [(-1, -1)]
    for i in cand:
        sets.append((i, -1))
    for p in range(len(cand)):
        for q in range(p + 1, len(cand)):
            sets.append((cand[p], cand[q]))
    gx, gy = u_des[0], u_des[1]
    for i, j in sets:
        if i < 0:
            ux, uy, l1, l2 = gx, gy, 0.0, 0.0
        elif j < 0:
            ax, ay, c = _row(G, b, u_max, i)
            nrm = ax * ax + ay * ay
            if nrm < 1e-18:
                continue
            l1 = (c - ax * gx - ay * gy) / nrm  # u = u_des + l1 a
            ux, uy, l2 = gx + l1 * ax, gy + l1 * ay, 0.0
        else:
            ax, ay, c = _row(G, b, u_max, i)
            bx, by, d = _row(G, b, u_max, j)
            det = ax * by - ay * bx
            if abs(det) < 1e-12:
                continue
            ux, uy = (c * by - ay * d) / det, (ax * d - c * bx) / det
            # u - u_des = l1 a + l2 b
            rx, ry = ux - gx, uy - gy
            l1, l2 = (rx * by - ry * bx) / det, (ax * ry - ay * rx) / det
        if l1 < -1e-9 or l2 < -1e-9:
            continue
        feasible = True
        for k in range(n_all):
            ax, ay, c = _row(G, b, u_max, k)
            if ax * ux + ay * uy - c < -KKT_TOL * (1.0 + abs(c)):
                feasible = False
                break
        if feasible:
            out[0], out[1] = ux, uy
            return True
    return False
