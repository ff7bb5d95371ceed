"""BackupFilter: the multiple-backup BCBF safety filter for one control step.

For the requested backup k_bi the filter computes the backup flow and its sensitivity
(mbcbf.flow), checks x in C_E^i (every h along the flow >= 0 and h_b(phi_T) >= 0), and solves
the BCBF-QP (mbcbf.qp).  The desired command is never passed through unfiltered:

1. x in C_E of the requested backup and its QP solved: use that QP's u.
2. Otherwise: the backups whose C_E holds x are tried, the ``prefer``-red one first (the
   supervisor passes the active backup), then the others by least intervention.  The first
   whose QP solves is used (``fallback = Fallback.OTHER_BACKUP``).  Holding backups (k_b3, stop:
   ``evasive = False``, mbcbf.backups.stop) come after every evasive one, also as ``prefer``
   and in ``least_intervention``: they are the last resort of confined space, so that where an
   evasive backup works the filter does what the paper's three do (``holding_last``; false makes
   k_b3 one more backup among the others).
3. x in some C_E but no QP solved: apply that backup's input k_b(x) itself (evasive ones
   first), which keeps the robot safe by the definition of C_E (``Fallback.BACKUP_INPUT``) under its own
   feedback; since the command is held for a control period, the first whose input held for ``hold_check``
   keeps every h >= -membership_tol (stop's u = 0 is exact when held).
4. x in no C_E but outside every obstacle (``recovery``, on by default): every backup's BCBF-QP is solved
   anyway.  Outside C_E its rows still ask each h along the flow, and h_b, to climb back at rate alpha |h| (the
   CBF condition attracts toward the set from outside); the solved one with least intervention is used
   (``Fallback.RECOVER``).
5. Otherwise: apply the backup input whose flow does least harm (``Fallback.BEST_FLOW``).
   Obstacles that contain x (h_j(x) < -membership_tol, e.g. a perception ghost, a radius typo or a
   wall whose margin the robot is inside)
   are never served at the cost of the others: the rule is lexicographic, (a) the flow's depth
   into obstacles x is outside of, min(0, min_tau h_j), (b) then min_tau h_j over the obstacles
   containing x, (c) then min_tau h_j over the obstacles x is outside of.  The candidates are
   each backup's flow against all obstacles and, when some obstacle contains x, against the
   obstacles x is outside of only (the backups react to the nearest obstacle, which is then the
   containing one).  With no containing obstacle this is the flow with the largest min h.

Without obstacles there is no constraint: u is u_des clipped to the bounds (``Fallback.NO_OBSTACLES``,
not a fallback) and h is +inf.  NaN/inf in the state or command, a bad backup index or a bad
obstacle raise ValueError/TypeError.  A robot inside an obstacle (h < 0) is in no C_E, so case 5
applies: the backup input whose flow best increases h drives it out.
"""
import math
import time
from dataclasses import dataclass, field, replace
from typing import List, Optional, Sequence

import numpy as np
from numba import njit

from .backups import SIDESTEP, STOP, BackupController, backup_set, evasive
from .backups.stop import set_b3
from .config import FilterConfig
from .flow import circle_rows
from .footprint import kernel_params
from .obstacles import OR, OVX, OVY, OX, OY, Obstacle, as_packed, h_each
from .plant import unicycle, unicycle_step
from .qp import BcbfQP, QPSolution
from .reach import reachable_flow, split_minima
from .reasons import Fallback, Unblock


@dataclass
class BackupDiagnostics:
    """One backup's flow from the current state."""

    index: int
    in_ce: bool  # x in C_E of this backup
    min_h: float  # min over samples and obstacles of h(phi(tau_i)) [m]
    h_b: float  # h_b(phi(T))
    flow: np.ndarray  # phi(tau_i)[:3], shape (N+1, 3)
    G: np.ndarray = field(repr=False)  # BCBF rows G u >= b, shape (M, 2)
    b: np.ndarray = field(repr=False)  # shape (M,)
    h_x: float = field(repr=False, default=math.inf)  # h(x) itself (tau = 0), the same for every backup


@dataclass
class FilterResult:
    u: np.ndarray  # safe command [v, w], shape (2,)
    u_des: np.ndarray  # the desired command, shape (2,)
    feasible: bool  # a QP was solved for the backup actually used
    backup: int  # backup actually used
    requested: int  # backup asked for
    h: float  # h(x), min over obstacles
    fallback: Fallback  # Fallback.NONE ("") when the requested backup's QP was used; else the rule applied
    qp_status: str  # OSQP's status of the QP used; the fallback's own name when no QP was solved
    active: np.ndarray  # indices of active BCBF rows of the used backup's QP
    intervention: float  # |u - u_des|
    solve_time: float  # wall time of the step [s]
    backups: List[BackupDiagnostics]
    unblocked: Unblock = Unblock.NONE  # SWITCH or ASSIST when the never-block law (mbcbf.unblock) chose u
    assist_side: int = 0  # the steering assist's way round the obstacle: +1 counter-clockwise, -1 clockwise


class BackupFilter:
    """Safety filter over a set of backup controllers (default: ``config.backups``, the paper's k_b0, k_b1,
    k_b2 and k_b3 stop)."""

    def __init__(self, config: Optional[FilterConfig] = None, backups: Optional[Sequence[BackupController]] = None):
        self.config = config if config is not None else FilterConfig()
        if not isinstance(self.config, FilterConfig):
            raise TypeError(f"config must be a FilterConfig; got {type(self.config).__name__}")
        backups = backup_set(self.config.backups) if backups is None else backups
        if not backups:
            raise ValueError("at least one backup controller is needed")
        self.backups = tuple(backups)
        self.holding = tuple(i for i, b in enumerate(self.backups) if not evasive(b))  # k_b3 stop: no label
        self._last = self.holding if self.config.holding_last else ()  # tried after every evasive backup
        c = self.config
        # pass_by (mbcbf.flow.pass_rate) on the holding backups' rows only: their flows end standing; the paper's
        # three jump as their nearest obstacle changes, and alpha h's slack is what keeps their C_E (docs/filter.md)
        self._pass_by = tuple(c.pass_by if i in self.holding else 0.0 for i in range(len(self.backups)))
        self.u_max = np.array([c.v_max, c.w_max])
        # the kernels' vector, footprint included, then k_b4's tunables (read by it only)
        self._params = kernel_params(c.v_max, c.w_max, c.eps, c.footprint, c.sidestep.kernel_values())
        # best_flow_away: (k_b4's index, its kernels' vector with direction "away"), or None
        self._away = None
        k4 = next((i for i, b in enumerate(self.backups) if b is SIDESTEP), None)
        if c.best_flow_away and k4 is not None:
            away = list(c.sidestep.kernel_values())
            away[-1] = 0.0  # the direction flag (SidestepConfig.kernel_values): 0 = away
            self._away = (k4, kernel_params(c.v_max, c.w_max, c.eps, c.footprint, away))
        self._circles = len(c.footprint.circles)
        # W = diag(w_v, w_w) of the QP objective, this step's (_step_weight), and its key for the QP workspaces
        self._weights = {w: np.array(w) for w in (c.input_weight, c.static_weight) if w is not None}
        self._weight_key = c.input_weight
        self._weight = self._weights[c.input_weight]
        self._qps = {}  # backup -> BcbfQP (OSQP workspaces set up once)

    @property
    def n_backups(self) -> int:
        return len(self.backups)

    def _check(self, state, u_des, obstacles, backup):
        x = np.array(state, dtype=float)  # a fresh C-contiguous copy, as the kernels require
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise ValueError(f"state must be 3 finite numbers [x, y, theta]; got {state!r}")
        u = np.array(u_des, dtype=float)
        if u.shape != (2,) or not np.all(np.isfinite(u)):
            raise ValueError(f"u_des must be 2 finite numbers [v, w]; got {u_des!r}")
        self._check_index(backup)
        return x, u, as_packed(obstacles)  # Obstacle/Segment objects or the packed array itself

    def _check_index(self, backup):
        if isinstance(backup, bool) or not isinstance(backup, (int, np.integer)) or not 0 <= backup < self.n_backups:
            raise ValueError(f"backup must be an index in 0..{self.n_backups - 1}; got {backup!r}")

    # ---------------------------------------------------------------- flows
    def diagnose(self, x: np.ndarray, obs: np.ndarray, index: int, at_x=None) -> BackupDiagnostics:
        """Flow, sensitivity rows and C_E membership of one backup from state x; with a footprint of two or more
        circles the rows end with every circle's own row at x (mbcbf.flow.circle_rows).  ``at_x``: f(x) and g(x)
        (``_model_at``), which the circle rows read; the step computes them once for all its backups."""
        c, bk = self.config, self.backups[index]
        used, phi, sens = self._flow(x, obs, index)
        rows, used = _terminal_rows(bk, c, used, obs)
        G, b, hs, hb = rows(x, phi, sens, used, self._params, c.alpha, c.alpha_b, self._pass_by[index],
                            c.pass_heading)
        min_h, h_x = _flow_minima(hs, used.shape[0])
        if self._circles > 1:  # every footprint circle's own CBF row at x (mbcbf.flow.circle_rows)
            xdot, Gx = self._model_at(x) if at_x is None else at_x
            Gc, bc = circle_rows(xdot, Gx, phi[0], sens[0], used, self._params, c.alpha, c.circle_lead,
                                 self._pass_by[index], c.pass_heading)
            G, b = np.concatenate((G, Gc)), np.concatenate((b, bc))
        tol = c.membership_tol
        return BackupDiagnostics(index, bool(min_h >= -tol and hb >= -tol), min_h, float(hb), phi[:, :3], G, b, h_x)

    def _flow(self, x, obs, index):
        """(the obstacles used, phi, S) of one backup's flow from x: obstacles no flow can reach within T are
        skipped exactly (mbcbf.reach.reachable_flow, or the controller's own exact skip, e.g.
        mbcbf.backups.stop.reachable)."""
        c, bk = self.config, self.backups[index]
        reach = getattr(bk, "reachable", None)
        if reach is not None:
            return reach(bk.flow, x, obs, self._params, c)
        return reachable_flow(bk.flow, x, obs, self._params, c.horizon, c.n_samples, c.alpha)

    @staticmethod
    def _model_at(x):
        """(f(x), g(x)) of the unicycle, shapes (3,) and (3, 2)."""
        xdot, Gx = np.zeros(3), np.zeros((3, 2))
        unicycle(x, np.zeros(2), xdot, np.zeros((3, 3)), Gx)
        return xdot, Gx

    def _diagnose_all(self, x, obs):
        """Every backup's diagnose at x; f(x) and g(x) once for all of them."""
        at_x = self._model_at(x) if self._circles > 1 else None
        return [self.diagnose(x, obs, i, at_x) for i in range(self.n_backups)]

    def in_backup_set(self, state, obstacles: Sequence[Obstacle], backup: int) -> bool:
        """x in C_E of ``backup``: every h along its flow >= 0 and h_b(phi_T) >= 0 (within tol)."""
        x, _, obs = self._check(state, (0.0, 0.0), obstacles, backup)
        return True if len(obs) == 0 else self.diagnose(x, obs, backup).in_ce

    def backup_input(self, state, obstacles: Sequence[Obstacle], backup: int) -> np.ndarray:
        """k_b(x) of one backup controller, shape (2,)."""
        x, _, obs = self._check(state, (0.0, 0.0), obstacles, backup)
        if len(obs) == 0:
            raise ValueError("backup controllers reference an obstacle; none given")
        return self._backup_input(x, obs, backup)

    def follow(self, state, u_des, obstacles: Sequence[Obstacle], backup: int) -> Optional[FilterResult]:
        """Fallback 3 kept on (``FilterConfig.follow_backup``, mbcbf.supervisor): backup ``backup``'s own input
        k_b(x) if x is in its C_E and that input, held for ``hold_check``, keeps every h_j >= -membership_tol and
        (with ``hold_reversal``) does not drive the other way at the hold's end; None otherwise (the caller then
        takes the ordinary step).  Safe as rule 3 is: k_b(x) from a state of C_E follows a flow that stays clear."""
        t0 = time.perf_counter()
        x, u_des, obs = self._check(state, u_des, obstacles, backup)
        if len(obs) == 0:
            return None
        c = self.config
        diags = self._diagnose_all(x, obs)  # all of them: FilterResult.backups is read per backup (features, markers)
        if not diags[backup].in_ce:
            return None
        u = self._backup_input(x, obs, backup)
        if c.hold_check > 0.0:
            if self._held_low(x, u, self._hold_times(), obs) < -c.membership_tol:
                return None
            if c.hold_reversal and self._reverses(x, u, obs, backup):
                return None
        return self._result(t0, u=u, u_des=u_des, feasible=False, backup=backup, requested=backup, h=diags[0].h_x,
                            fallback=Fallback.BACKUP_INPUT, qp_status=FOLLOW, active=np.zeros(0, dtype=int),
                            backups=diags)

    def flow_fallback(self, state, u_des, obstacles: Sequence[Obstacle], result: FilterResult) -> FilterResult:
        """Fallback 5 (best_flow) at the state of ``result``, a step that took rule 4 (recover), from its diagnostics
        (``FilterConfig.best_flow_dwell``, mbcbf.supervisor): no backup's C_E holds x there, so rule 5 applies as it
        would with ``recovery: false``."""
        t0 = time.perf_counter()
        x, u_des, obs = self._check(state, u_des, obstacles, result.requested)
        i, u = self._best_flow(x, obs, result.backups, self._inside(x, obs))
        return self._result(t0, u=u, u_des=u_des, feasible=False, backup=i, requested=result.requested, h=result.h,
                            fallback=Fallback.BEST_FLOW, qp_status=Fallback.BEST_FLOW.value,
                            active=np.zeros(0, dtype=int), backups=result.backups)

    def _backup_input(self, x, obs, index, t: float = 0.0, params=None):
        """k_b(x) of backup ``index``, clipped to the bounds, with the obstacles moved on ``t`` seconds (``params``:
        another kernels' vector, e.g. best_flow_away's)."""
        u, du = np.zeros(2), np.zeros((2, 4))
        self.backups[index].control(np.append(x, t), obs, self._params if params is None else params, u, du)
        return np.clip(u, -self.u_max, self.u_max)

    def solve(self, diag: BackupDiagnostics, u_target, weight=None, keep_turn: bool = True) -> QPSolution:
        """diag's BCBF-QP for the target u_target with the objective weight ``weight`` (diag(w_v, w_w);
        default ``input_weight``): the never-block law's assist changes the target and weight, never
        the constraints.  The OSQP workspace of each (backup, weight) is set up once.  ``keep_turn`` false: no
        ``FilterConfig.keep_turn`` re-solve (the never-block law's back-off, whose reverse may need the other turn)."""
        weight = self._weight_key if weight is None else tuple(weight)
        key = (diag.index, weight)
        qp = self._qps.get(key)
        if qp is None:
            c = self.config
            qp = self._qps[key] = BcbfQP(self.u_max, c.osqp_eps, c.osqp_max_iter, c.osqp_eps_refine, weight)
        sol = qp.solve(diag.G, diag.b, u_target)
        keep = self.config.keep_turn
        if keep_turn and keep > 0.0 and self.backups[diag.index] is STOP and sol.solved and abs(u_target[1]) >= keep \
                and sol.u[1] * u_target[1] < 0.0:
            return self._keep_turn(qp, diag, u_target) or sol
        return sol

    @staticmethod
    def _keep_turn(qp: BcbfQP, diag: BackupDiagnostics, u_target) -> Optional[QPSolution]:
        """keep_turn: diag's QP with one more row, sign(w_target) w >= 0 (turn the target's way or not at all), or
        None when that has no solution.  With input_weight's cheap turn the stop backup's QP turned a long robot
        against the driver's own turn rather than brake (YAML lab 20 of seed 0: into a corner, pinned 7 s); the row
        only shrinks the feasible set, so every BCBF row of diag still holds."""
        side = math.copysign(1.0, u_target[1])
        kept = qp.solve(np.vstack([diag.G, [0.0, side]]), np.append(diag.b, 0.0), u_target)
        if not kept.solved:
            return None
        return replace(kept, active=kept.active[kept.active < len(diag.b)])  # the rows of diag only

    # ---------------------------------------------------------------- the step
    def filter(self, state, u_des, obstacles: Sequence[Obstacle], backup: int,
               prefer: Optional[int] = None) -> FilterResult:
        """Filter u_des for the requested backup; see the module docstring for the fallbacks."""
        t0 = time.perf_counter()
        x, u_des, obs = self._check(state, u_des, obstacles, backup)
        if prefer is not None:
            self._check_index(prefer)
        if len(obs) == 0:
            u = np.clip(u_des, -self.u_max, self.u_max)
            return self._result(t0, u=u, u_des=u_des, feasible=True, backup=backup, requested=backup, h=math.inf,
                                fallback=Fallback.NO_OBSTACLES, qp_status="unconstrained",
                                active=np.zeros(0, dtype=int), backups=[])
        self._step_weight(x, obs)
        diags = self._diagnose_all(x, obs)
        h = diags[0].h_x
        order = [backup] + ([prefer] if prefer is not None and prefer != backup and prefer not in self._last else [])
        return self._decide(t0, x, u_des, obs, backup, h, diags, order)

    def least_intervention(self, state, u_des, obstacles: Sequence[Obstacle]) -> FilterResult:
        """Baseline selector: solve every backup whose C_E holds x and keep the smallest QP objective
        (u - u_des)^T W (u - u_des) (|u - u_des|^2 for W = I)."""
        t0 = time.perf_counter()
        x, u_des, obs = self._check(state, u_des, obstacles, 0)
        if len(obs) == 0:
            return self.filter(state, u_des, obstacles, 0)
        self._step_weight(x, obs)
        diags = self._diagnose_all(x, obs)
        h = diags[0].h_x
        best = self._best_qp(diags, u_des, self._evasive(range(self.n_backups))) \
            or self._best_qp(diags, u_des, self._last)
        requested = best[0] if best else 0
        return self._decide(t0, x, u_des, obs, requested, h, diags, [requested], solved=best)

    def _best_qp(self, diags, u_des, candidates, in_ce: bool = True):
        """(index, QPSolution) of the C_E-holding candidate (any candidate: ``in_ce`` false) with the least
        intervention, or None."""
        best = None
        for i in candidates:
            if in_ce and not diags[i].in_ce:
                continue
            sol = self.solve(diags[i], u_des)
            if sol.solved and (best is None or self._objective(sol.u, u_des) < self._objective(best[1].u, u_des)):
                best = (i, sol)
        return best

    def _evasive(self, indices):
        return [i for i in indices if i not in self._last]

    def _holding(self, indices):
        return [i for i in indices if i in self._last]

    def _step_weight(self, x, obs):
        """This step's objective weight: ``static_weight`` while no moving obstacle is within
        ``static_weight_radius`` of the robot, else ``input_weight``."""
        c = self.config
        w = c.input_weight
        if c.static_weight is not None:
            moving = (obs[:, OVX] != 0.0) | (obs[:, OVY] != 0.0)
            gaps = np.hypot(obs[moving, OX] - x[0], obs[moving, OY] - x[1]) - obs[moving, OR]
            if not (gaps < c.static_weight_radius).any():
                w = c.static_weight
        self._weight_key, self._weight = w, self._weights[w]

    def _objective(self, u, u_des) -> float:
        d = u - u_des
        return float(self._weight[0] * d[0] * d[0] + self._weight[1] * d[1] * d[1])

    def _decide(self, t0, x, u_des, obs, requested, h, diags, order, solved=None):
        for i in order:
            if not diags[i].in_ce:
                continue
            sol = solved[1] if solved is not None and solved[0] == i else self.solve(diags[i], u_des)
            if sol.solved:
                reason = Fallback.NONE if i == requested else Fallback.OTHER_BACKUP
                return self._result(t0, u=sol.u, u_des=u_des, feasible=True, backup=i, requested=requested, h=h,
                                    fallback=reason, qp_status=sol.status, active=sol.active, backups=diags)
        rest = [i for i in range(self.n_backups) if i not in order]
        best = self._best_qp(diags, u_des, self._evasive(rest)) or self._best_qp(diags, u_des, self._holding(rest))
        if best is not None:
            i, sol = best
            return self._result(t0, u=sol.u, u_des=u_des, feasible=True, backup=i, requested=requested, h=h,
                                fallback=Fallback.OTHER_BACKUP, qp_status=sol.status, active=sol.active, backups=diags)
        holders = [i for i in self._evasive(order + rest) + self._holding(order + rest) if diags[i].in_ce]
        if holders:
            i, u, reason = *self._held_input(x, obs, holders), Fallback.BACKUP_INPUT
        else:
            inside = self._inside(x, obs)
            recovered = self._best_qp(diags, u_des, range(self.n_backups), in_ce=False) \
                if self.config.recovery and not inside.any() else None
            if recovered is not None:
                i, sol = recovered
                return self._result(t0, u=sol.u, u_des=u_des, feasible=True, backup=i, requested=requested, h=h,
                                    fallback=Fallback.RECOVER, qp_status=sol.status, active=sol.active,
                                    backups=diags)
            i, u, reason = *self._best_flow(x, obs, diags, inside), Fallback.BEST_FLOW
        return self._result(t0, u=u, u_des=u_des, feasible=False, backup=i, requested=requested, h=h,
                            fallback=reason, qp_status=reason.value, active=np.zeros(0, dtype=int), backups=diags)

    def _held_input(self, x, obs, holders):
        """(backup, k_b(x)) of fallback 3 among ``holders`` (the backups whose C_E holds x, in the rule's order): the
        first whose own input, held for ``hold_check`` seconds (the exact unicycle arc; obstacles moved on), keeps
        every h_j >= -membership_tol at the hold's middle and end -- k_b(x) is safe under its own feedback, a held
        full-speed input can cut a corner of it -- and, with ``hold_reversal``, whose own input at the hold's end does
        not drive the other way (``_reverses``).  If only reversing ones stay clear, x sits on the switching surface
        of the first one's feedback (its flow slides along it, standing): u = 0 under that backup if u = 0 held stays
        clear too, else that input.  If none stays clear, the one whose held step ends with the largest such h."""
        c = self.config
        if c.hold_check <= 0.0:
            return holders[0], self._backup_input(x, obs, holders[0])
        ts = self._hold_times()
        best, reversing = None, None
        for i in holders:
            u = self._backup_input(x, obs, i)
            low = self._held_low(x, u, ts, obs)
            if low >= -c.membership_tol:
                if not (c.hold_reversal and self._reverses(x, u, obs, i)):
                    return i, u
                reversing = reversing or (i, u)
            if best is None or low > best[0]:
                best = (low, i, u)
        if reversing is not None:
            still = np.zeros(2)
            return (reversing[0], still) if self._held_low(x, still, ts, obs) >= -c.membership_tol else reversing
        return best[1], best[2]

    def _held_low(self, x, u, ts, obs) -> float:
        """min h_j at the times ``ts`` of u held from x (the exact unicycle arc; obstacles moved on)."""
        return float(h_each(np.array([unicycle_step(x, u, t) for t in ts]), ts, obs, self._params).min())

    def _hold_times(self) -> np.ndarray:
        """The times a held input is checked at: the middle and the end of the ``hold_check`` hold."""
        return np.array([0.5 * self.config.hold_check, self.config.hold_check])

    def _reverses(self, x, u, obs, index, params=None) -> bool:
        """Whether backup ``index``'s own input, once u has been held from x for ``hold_check`` (the obstacles moved
        on), drives the other way from ``u``: its speed changes sign (``hold_reversal``)."""
        t = self.config.hold_check
        return float(u[0]) * float(self._backup_input(unicycle_step(x, u, t), obs, index, t, params)[0]) < 0.0

    def _inside(self, x, obs) -> np.ndarray:
        """Which obstacles contain x: h_j(x) < -membership_tol, shape (n_obs,)."""
        return h_each(x[None, :], np.zeros(1), obs, self._params)[0] < -self.config.membership_tol

    def _best_flow(self, x, obs, diags, inside):
        """(backup, k_b(x)) of fallback 5, lexicographic over the obstacles x is outside of first (``inside``:
        ``_inside(x, obs)``).  With ``best_flow_terminal`` the terminal set's violation min(0, h_b(phi_T)), against
        every obstacle (those containing x too, for the flows against the others alone), ranks right after the depth
        into obstacles; with ``best_flow_away`` k_b4's flow with direction "away" is one more
        candidate.  With ``hold_reversal`` a candidate whose own input drives the other way at its held step's end is
        passed over for the next best whose keys are each within ``reversal_tol`` of the best's (a straight-away flow
        between a person ahead and a wall behind slides along its switching surface; its input flips +-1 m/s every
        step and the robot, in effect standing, waits for the person in their lane)."""
        c = self.config
        tau = np.linspace(0.0, c.horizon, c.n_samples + 1)
        outside_obs = obs[~inside]
        # h_b(phi_T) against every obstacle, for the ranking with best_flow_terminal only (0: not read)
        terminal = (lambda i, end: self._terminal_h(i, end, obs)) if c.best_flow_terminal else (lambda i, end: 0.0)
        # (backup, flow phi[:, :3], the obstacles it was flowed against, its kernels' vector (None: own), h_b(phi_T))
        candidates = [(d.index, d.flow, obs, None, d.h_b) for d in diags]
        split = bool(inside.any()) and len(outside_obs) > 0  # also flow against the obstacles x is outside of alone
        if split:  # (their rows are not needed)
            for i in range(self.n_backups):
                phi = self._flow(x, outside_obs, i)[1]
                candidates.append((i, phi[:, :3], outside_obs, None, terminal(i, phi[-1])))
        if self._away is not None:
            k4, params = self._away
            against = outside_obs if split else obs
            phi = self.backups[k4].flow(x, against, params, c.horizon, c.n_samples)[0]
            candidates.append((k4, phi[:, :3], against, params, terminal(k4, phi[-1])))
        keyed, any_inside = [], bool(inside.any())
        for n, (i, flow, against, params, h_b) in enumerate(candidates):
            # min over the flow of h_j over the obstacles x is outside of (inf: none), and over those containing x
            out_min, in_min = split_minima(flow, tau, obs, self._params, inside)
            key = (min(0.0, out_min), in_min if any_inside else 0.0)
            key += (min(0.0, h_b), out_min) if c.best_flow_terminal else (out_min,)
            keyed.append((key, -n, i, against, params))
        keyed.sort(key=lambda k: k[:2], reverse=True)  # best key first; ties: the earlier candidate, as before
        best_key, _, i, against, params = keyed[0]
        if c.hold_reversal and c.hold_check > 0.0:
            for key, _, j, against_j, params_j in keyed:
                if any(k < b - c.reversal_tol for k, b in zip(key, best_key)):
                    break
                u = self._backup_input(x, against_j, j, params=params_j)
                if not self._reverses(x, u, against_j, j, params_j):
                    return j, u
        return i, self._backup_input(x, against, i, params=params)

    def _terminal_h(self, index, end, obs) -> float:
        """h_b at a flow's end state ``end`` (4 values) for backup ``index``, as its diagnose's rows compute it: k_b3's
        h_3 with ``terminal: stop`` (_ends_standing), else the backup's own set (h_3 for the holding ones too)."""
        bk = self.backups[index]
        h_b = set_b3 if _ends_standing(bk, self.config) else bk.backup_set
        return float(h_b(np.array(end, dtype=float), obs, self._params, np.zeros(4)))

    @staticmethod
    def _result(t0, **fields) -> FilterResult:
        """A FilterResult from keyword fields; intervention and solve_time (since ``t0``) are computed."""
        u, u_des = fields["u"], fields["u_des"]
        fields["backup"], fields["requested"] = int(fields["backup"]), int(fields["requested"])
        return FilterResult(intervention=math.hypot(u[0] - u_des[0], u[1] - u_des[1]),
                            solve_time=time.perf_counter() - t0, **fields)

    @staticmethod
    def rebuild(result: FilterResult, **changes) -> FilterResult:
        """``result`` with ``changes`` (e.g. another backup's QP input chosen by the never-block law); the
        intervention follows u."""
        res = replace(result, **changes)
        res.intervention = math.hypot(res.u[0] - res.u_des[0], res.u[1] - res.u_des[1])
        return res


FOLLOW = "kept_on"  # FilterResult.qp_status of BackupFilter.follow (SafetyStatus.qp_status: backup_input: kept_on)


def _terminal_rows(bk, config, used: np.ndarray, every: np.ndarray):
    """(the rows function, its obstacles) of backup ``bk``: its own, or with ``terminal: stop`` the rows ending in
    k_b3's h_3 ("the maneuver for T, then stop"), which every moving obstacle enters (the far-obstacle skip is exact
    for the flow over T only), so they are all kept."""
    if _ends_standing(bk, config):
        return bk.rows_stop, _with_moving(used, every)
    return bk.rows, used


def _ends_standing(bk, config) -> bool:
    """Whether backup ``bk``'s rows end in k_b3's h_3 instead of its own set (``terminal: stop``, an evasive backup)."""
    return config.terminal == "stop" and getattr(bk, "rows_stop", None) is not None


def _with_moving(used: np.ndarray, every: np.ndarray) -> np.ndarray:
    """``used`` (rows of ``every`` kept by the far-obstacle skip, in order) plus every moving obstacle it lacks.
    Only moving rows can match moving rows, and ``used`` is a subset of ``every``: when it holds as many moving rows
    as ``every`` it lacks none (the common case, without comparing rows)."""
    moving = every[(every[:, OVX] != 0.0) | (every[:, OVY] != 0.0)]
    have = used[(used[:, OVX] != 0.0) | (used[:, OVY] != 0.0)]
    if len(have) == len(moving):
        return used
    seen = {r.tobytes() for r in have}
    extra = [r for r in moving if r.tobytes() not in seen]
    return np.vstack([used, np.array(extra)]) if extra else used


@njit(cache=True)
def _flow_minima(hs, n_obs):
    """(min h over the flow rows, h(x)): hs ends with the terminal row; rows 0..n_obs-1 sit at tau = 0."""
    return hs[:-1].min(), hs[:n_obs].min()
