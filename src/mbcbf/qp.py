"""The BCBF-QP on u = [v, w], solved with OSQP (set up once, updated every step).

    minimise    |u - u_des|^2                 (P = I, q = -u_des, up to a factor 2)
    subject to  G u >= b                      (the BCBF rows of mbcbf.flow.constraint_rows)
                -u_max <= u <= u_max

OSQP's ADMM answer is then polished exactly: the constraints that OSQP's duals mark active
(at most two matter for two unknowns) are solved as equalities, and the candidate is kept only
if it satisfies the KKT conditions (primal feasible, multipliers >= 0), which certifies it as
the exact optimum.  OSQP's own polishing is off: osqp 1.x prints "Polishing not needed" to
stdout, which would pollute node output.
"""
import itertools
from dataclasses import dataclass

import numpy as np
import osqp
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

    def __init__(self, n_rows: int, u_max, eps: float = 1e-7, max_iter: int = 4000):
        self.n_rows = n_rows
        self.u_max = np.asarray(u_max, dtype=float)
        m = n_rows + 2
        # Dense column pattern for G plus the identity for the input bounds (CSC order).
        indices = np.concatenate([np.arange(n_rows), [n_rows], np.arange(n_rows), [n_rows + 1]])
        indptr = np.array([0, n_rows + 1, 2 * n_rows + 2])
        self._pattern = (indices, indptr, (m, 2))
        self._lower = np.concatenate([np.zeros(n_rows), -self.u_max])
        self._upper = np.concatenate([np.full(n_rows, INF), self.u_max])
        self._eps, self._max_iter = eps, max_iter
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
            verbose=False, warm_starting=True,
        )

    def solve(self, G, b, u_des) -> QPSolution:
        """Solve for rows G (n_rows, 2), b (n_rows,) and the desired input u_des (2,)."""
        if G.shape != (self.n_rows, 2):
            raise ValueError(f"G must have shape ({self.n_rows}, 2); got {G.shape}")
        u_des = np.asarray(u_des, dtype=float)
        if self._solver is None:
            self._setup(G, b, u_des)
        self._lower[: self.n_rows] = b
        self._solver.update(q=-u_des, l=self._lower, Ax=self._ax(G))
        res = self._solver.solve(raise_error=False)
        status = res.info.status
        polished = self._polish(G, b, u_des, res.y) if res.y is not None else None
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
        # Rows as a_i u >= c_i: BCBF rows, then -u >= -u_max and u >= -u_max.
        A = np.vstack([G, -np.eye(2), np.eye(2)])
        c = np.concatenate([b, -self.u_max, -self.u_max])
        dual = np.concatenate([-y[: self.n_rows], np.maximum(y[self.n_rows:], 0), np.maximum(-y[self.n_rows:], 0)])
        order = np.argsort(-dual)
        cand = [int(i) for i in order[:4] if dual[i] > 1e-10]
        scale = 1.0 + np.abs(c)
        sets = [()] + [(i,) for i in cand] + list(itertools.combinations(cand, 2))
        for act in sets:
            u = _equality_qp(A[list(act)], c[list(act)], u_des)
            if u is None or np.any(A @ u - c < -KKT_TOL * scale):
                continue
            lam = _multipliers(A[list(act)], u - u_des)
            if lam is None or np.any(lam < -1e-9):
                continue
            slack = G @ u - b
            return u, np.flatnonzero(np.abs(slack) <= 1e-7 * (1.0 + np.abs(b)))
        return None


def _equality_qp(Aeq, ceq, u_des):
    """argmin |u - u_des|^2 s.t. Aeq u = ceq for 0, 1 or 2 independent rows; None if singular."""
    k = Aeq.shape[0]
    if k == 0:
        return u_des.copy()
    if k == 1:
        a = Aeq[0]
        nrm = a @ a
        return None if nrm < 1e-18 else u_des + (ceq[0] - a @ u_des) / nrm * a
    if abs(np.linalg.det(Aeq)) < 1e-12:
        return None
    return np.linalg.solve(Aeq, ceq)


def _multipliers(Aeq, grad):
    """lambda >= 0 with u - u_des = Aeq^T lambda (the stationarity of |u - u_des|^2 / 2)."""
    k = Aeq.shape[0]
    if k == 0:
        return np.zeros(0) if np.allclose(grad, 0.0, atol=1e-12) else None
    lam, *_ = np.linalg.lstsq(Aeq.T, grad, rcond=None)
    return lam if np.allclose(Aeq.T @ lam, grad, atol=1e-8) else None
