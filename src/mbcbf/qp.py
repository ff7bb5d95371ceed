"""The BCBF-QP on u = [v, w], solved with OSQP (set up once, updated every step).

    minimise    (u - u_des)^T W (u - u_des)   (W = diag(weight) > 0; the paper's W = I by default here)
    subject to  G u >= b                      (the BCBF rows of mbcbf.flow.constraint_rows)
                -u_max <= u <= u_max

W enters exactly through the change of variables z = W^(1/2) u: the solver below sees
min |z - z_des|^2 subject to (G W^(-1/2)) z >= b and |z| <= W^(1/2) u_max, the same problem with
the same constraints, and hands back u = W^(-1/2) z.  A small weight on w makes steering cheaper
than braking (FilterConfig.input_weight).

Before OSQP sees them, rows that every admissible u satisfies (min over the input box of
G_i u >= b_i) are dropped -- exactly, since they cannot be active -- and the rest are scaled to
unit norm, which conditions rows whose sensitivities reach 1e4 and more.  OSQP then sees only
a working set: the 8 rows closest to u_des, plus any row a round's answer violates (constraint
generation; one round is usual).
Each working set goes to an OSQP workspace of the next power-of-two size (padded with rows that
always hold), set up once per size and updated every step -- unless the working set, clipped from the
input box as a polygon, leaves nothing (``working_set._empty``): then it is infeasible, certified exactly, and
OSQP is not asked (detecting infeasibility took it 100-4000 iterations; in the bench's building a quarter of
its solves).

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

from .working_set import _INFEASIBLE_ROW, _U_DES_FEASIBLE, KKT_TOL, WORKING_ROWS, _check, _empty, _prepare

INF = 1e30  # OSQP's infinity
CERTIFIED_INFEASIBLE = "infeasible (certified)"  # a working set that leaves no input (working_set._empty)
# osqp 1.x renamed the settings polish -> polishing and warm_start -> warm_starting and added
# solve(raise_error=...); osqp 0.6 (pip's on ROS Noetic's Python 3.8) has the old names and raises
# on none.  Both are tested (test/test_compat_osqp06.py, against osqp 0.6.7 in a throwaway venv).
OSQP_1 = int(osqp.__version__.split(".")[0]) >= 1
_SETTING = {} if OSQP_1 else {"polishing": "polish", "warm_starting": "warm_start"}


def osqp_settings(**settings) -> dict:
    """The installed osqp's names for settings given by their 1.x names."""
    return {_SETTING.get(k, k): v for k, v in settings.items()}


@dataclass(frozen=True)
class QPSolution:
    u: np.ndarray  # shape (2,); NaN when not solved
    solved: bool
    status: str  # "unconstrained", "box", or OSQP's status ("+polished" when the exact polish certified it)
    active: np.ndarray  # indices of active rows of G (int array)
    iterations: int


class BcbfQP:
    """The BCBF-QP for one backup: OSQP workspaces by row capacity, updated every solve."""

    def __init__(self, u_max, eps: float = 1e-3, max_iter: int = 4000, eps_refine: float = 1e-7,
                 weight=(1.0, 1.0)):
        self.weight = np.asarray(weight, dtype=float)
        if self.weight.shape != (2,) or not np.all(np.isfinite(self.weight)) or np.any(self.weight <= 0):
            raise ValueError(f"weight must be 2 finite numbers > 0 (W = diag(weight)); got {weight!r}")
        self._scale = np.sqrt(self.weight)  # z = scale * u
        self._identity = bool(np.all(self.weight == 1.0))
        self.u_max = np.asarray(u_max, dtype=float) * self._scale  # the box in z
        self._eps, self._max_iter, self._eps_refine = eps, max_iter, eps_refine
        self._workspaces = {}  # capacity -> _Workspace

    def solve(self, G, b, u_des) -> QPSolution:
        """Solve for rows G (M, 2), b (M,) and the desired input u_des (2,)."""
        G, b = np.asarray(G, dtype=float), np.asarray(b, dtype=float)
        if G.ndim != 2 or G.shape[1] != 2 or b.shape != (G.shape[0],):
            raise ValueError(f"G must have shape (M, 2) and b shape (M,); got {G.shape} and {b.shape}")
        u_des = np.asarray(u_des, dtype=float)
        sol = self._solve_z(G, b, u_des)
        if self._identity or sol.status == "unconstrained":  # unconstrained: sol.u is u_des itself
            return sol
        return QPSolution(sol.u / self._scale, sol.solved, sol.status, sol.active, sol.iterations)

    def _solve_z(self, G, b, u_des) -> QPSolution:
        """The QP in z = W^(1/2) u (z = u when W = I); _prepare scales G's columns and u_des in its loop,
        the same arithmetic as G / scale and u_des * scale without those temporary arrays."""
        Gl, bl, live, order, state, z_des = _prepare(G, b, self.u_max, u_des, self._scale)
        if state == _INFEASIBLE_ROW:  # 0 >= b with b > 0
            return QPSolution(np.full(2, np.nan), False, "infeasible_row", np.zeros(0, dtype=int), 0)
        if state == _U_DES_FEASIBLE:
            # u_des is feasible, so it is the optimum (KKT with zero multipliers): no solve needed.
            return QPSolution(u_des.copy(), True, "unconstrained", np.zeros(0, dtype=int), 0)
        if live.size == 0:  # only the box: the clipped command is the exact optimum
            return QPSolution(np.clip(z_des, -self.u_max, self.u_max), True, "box", np.zeros(0, dtype=int), 0)
        # Constraint generation: solve with the rows closest to u_des, add any row the answer
        # violates, repeat.  Each round's answer is the exact optimum of a relaxation, so the
        # first one that satisfies every row is the exact optimum of the full problem.
        work = order  # the WORKING_ROWS rows of least slack
        iters = 0
        while True:
            sol = self._solve_rows(Gl[work], bl[work], z_des)
            iters += sol.iterations
            if not sol.solved:  # a relaxation is infeasible, so the full problem is too
                return QPSolution(sol.u, False, sol.status, np.zeros(0, dtype=int), iters)
            violated, active = _check(Gl, bl, sol.u)
            if violated.size == 0:
                return QPSolution(sol.u, True, sol.status, live[active], iters)
            work = np.concatenate([work, violated[:WORKING_ROWS]])

    def _solve_rows(self, G, b, u_des) -> QPSolution:
        """OSQP then the exact polish on the rows G u >= b (unit-norm rows); OSQP is not asked when the rows and
        the box leave nothing (``_empty``: status "infeasible (certified)")."""
        if _empty(G, b, self.u_max):
            return QPSolution(np.full(2, np.nan), False, CERTIFIED_INFEASIBLE, np.zeros(0, dtype=int), 0)
        cap = max(WORKING_ROWS, 1 << int(b.size - 1).bit_length())
        ws = self._workspaces.get(cap)
        if ws is None:
            ws = self._workspaces[cap] = _Workspace(cap, self.u_max, self._eps, self._max_iter)
        y, status, iters = ws.solve(G, b, u_des)
        polished = self._polish(G, b, u_des, y) if y is not None else None
        if polished is None:  # rare: refine the active set at a tight tolerance
            y, status, more = ws.solve(G, b, u_des, eps=self._eps_refine)
            iters += more
            polished = self._polish(G, b, u_des, y) if y is not None else None
        if polished is None:
            return QPSolution(np.full(2, np.nan), False, status, np.zeros(0, dtype=int), iters)
        return QPSolution(polished, True, status + "+polished", np.zeros(0, dtype=int), iters)

    def _polish(self, G, b, u_des, y):
        """Exact optimum from OSQP's active set, or None if no candidate passes the KKT check.

        y holds OSQP's duals for the rows of G, then for the two input bounds.
        """
        u = np.zeros(2)
        return u if _kkt_polish(G, b, self.u_max, y, u_des, u) else None

class _Workspace:
    """An OSQP problem with ``cap`` BCBF rows plus the input bounds, set up once."""

    def __init__(self, cap: int, u_max, eps: float, max_iter: int):
        self.cap, self.eps = cap, eps
        self._ax = np.ones(2 * cap + 2)  # A's values in CSC order: G's two columns, each followed by a bound's 1
        self._lower = np.concatenate([np.full(cap, -INF), -u_max])
        upper = np.concatenate([np.full(cap, INF), u_max])
        # Dense column pattern for G plus the identity for the input bounds (CSC order); entries
        # start at 1 so that all stay structural, and each solve writes the real values.
        indices = np.concatenate([np.arange(cap), [cap], np.arange(cap), [cap + 1]])
        indptr = np.array([0, cap + 1, 2 * cap + 2])
        A = sparse.csc_matrix((np.ones(2 * cap + 2), indices, indptr), shape=(cap + 2, 2))
        self._solver = osqp.OSQP()
        self._solver.setup(
            P=sparse.identity(2, format="csc"), q=np.zeros(2), A=A, l=self._lower, u=upper,
            **osqp_settings(eps_abs=eps, eps_rel=eps, max_iter=max_iter, polishing=False, verbose=False,
                            warm_starting=True, check_termination=5),
        )
        # osqp 1.x's compiled solver under the Python wrapper.  Updating and solving through it
        # skips the wrapper's per-call bookkeeping (derivative cache, a namespace of every info
        # field), about 20 us of a 40 us solve; it is the same solver and data.  Older osqp
        # releases (0.6 on ROS Noetic) lack it and take the public API.
        ext = getattr(self._solver, "_solver", None)
        fast = all(hasattr(ext, name) for name in ("update_data_vec", "update_data_mat", "solve", "info", "solution"))
        self._ext = ext if fast else None

    def solve(self, G, b, u_des, eps=None):
        """OSQP's duals for the k = len(b) rows and the bounds, its status and iterations."""
        k, cap, ax = b.size, self.cap, self._ax
        ax[:k], ax[k:cap] = G[:, 0], 0.0  # the padding rows 0 u >= -INF always hold
        ax[cap + 1:cap + 1 + k], ax[cap + 1 + k:2 * cap + 1] = G[:, 1], 0.0
        self._lower[:k], self._lower[k:cap] = b, -INF
        if eps is not None:
            self._solver.update_settings(eps_abs=eps, eps_rel=eps)
        if self._ext is not None:
            self._ext.update_data_vec(q=-u_des, l=self._lower, u=None)
            self._ext.update_data_mat(P_x=None, P_i=None, A_x=ax, A_i=None)
            self._ext.solve()
            info, y_all = self._ext.info, self._ext.solution.y
        else:
            self._solver.update(q=-u_des, l=self._lower, Ax=ax)
            res = self._solver.solve(raise_error=False) if OSQP_1 else self._solver.solve()
            info, y_all = res.info, res.y
        if eps is not None:
            self._solver.update_settings(eps_abs=self.eps, eps_rel=self.eps)
        if y_all is not None:  # osqp 0.6 gives an object array of None when it has no solution
            y_all = np.asarray(y_all, dtype=float)
        y = None if y_all is None else np.concatenate([y_all[:k], y_all[cap:]])
        return y, info.status, info.iter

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

    Candidates: no active row, each of the (up to) four distinct rows with the largest duals alone
    (a row's copies count once), and each pair of them.  A candidate is accepted when it is primal
    feasible and its multipliers are >= 0, which are the KKT conditions of this convex QP, so it is the exact optimum.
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
    # the (up to) four distinct rows of largest duals: OSQP splits an active row's multiplier among its copies (a
    # standing flow repeats one row at every sample), so the top four can be copies of one row, and every pair of
    # them is singular
    cand = [0 for _ in range(0)]
    for i in order:
        if dual[i] <= 1e-10 or len(cand) == 4:
            break
        ax, ay, c = _row(G, b, u_max, i)
        copy = False
        for j in cand:
            bx, by, d = _row(G, b, u_max, j)
            if abs(ax - bx) <= 1e-12 and abs(ay - by) <= 1e-12 and abs(c - d) <= 1e-12:
                copy = True
                break
        if not copy:
            cand.append(int(i))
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
