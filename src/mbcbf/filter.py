"""BackupFilter: the multiple-backup BCBF safety filter for one control step.

For the requested backup k_bi the filter computes the backup flow and its sensitivity
(mbcbf.flow), checks x in C_E^i (every h along the flow >= 0 and h_b(phi_T) >= 0), and solves
the BCBF-QP (mbcbf.qp).  The desired command is never passed through unfiltered:

1. x in C_E of the requested backup and its QP solved: use that QP's u.
2. Otherwise: the backups whose C_E holds x are tried, the ``prefer``-red one first (the
   supervisor passes the active backup), then the others by least intervention.  The first
   whose QP solves is used (``fallback = "other_backup"``).
3. x in some C_E but no QP solved: apply that backup's input k_b(x) itself, which keeps the
   robot safe by the definition of C_E (``fallback = "backup_input"``).
4. x in no C_E: apply the backup input whose flow does least harm (``fallback = "best_flow"``).
   Obstacles that contain x (h_j(x) < -membership_tol, e.g. a perception ghost, a radius typo or a
   wall whose margin the robot is inside)
   are never served at the cost of the others: the rule is lexicographic, (a) the flow's depth
   into obstacles x is outside of, min(0, min_tau h_j), (b) then min_tau h_j over the obstacles
   containing x, (c) then min_tau h_j over the obstacles x is outside of.  The candidates are
   each backup's flow against all obstacles and, when some obstacle contains x, against the
   obstacles x is outside of only (the backups react to the nearest obstacle, which is then the
   containing one).  With no containing obstacle this is the flow with the largest min h.

Without obstacles there is no constraint: u is u_des clipped to the bounds (``fallback =
"no_obstacles"``) and h is +inf.  NaN/inf in the state or command, a bad backup index or a bad
obstacle raise ValueError/TypeError.  A robot inside an obstacle (h < 0) is in no C_E, so case 4
applies: the backup input whose flow best increases h drives it out.
"""
import math
import time
from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np
from numba import njit

from .backups import DEFAULT_BACKUPS, BackupController
from .config import FilterConfig
from .geometry import wrap_angle
from .model import unicycle_step
from .footprint import kernel_params
from .obstacles import Obstacle, h_each, pack, reachable_flow
from .qp import BcbfQP, QPSolution

FALLBACKS = ("other_backup", "backup_input", "best_flow")  # FilterResult.fallback values that are fallbacks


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
    fallback: str  # "" when the requested backup's QP was used; else the rule applied
    qp_status: str
    active: np.ndarray  # indices of active BCBF rows of the used backup's QP
    intervention: float  # |u - u_des|
    solve_time: float  # wall time of the step [s]
    backups: List[BackupDiagnostics]
    unblocked: str = ""  # "switch" or "assist" when the anti-blocking law (BackupFilter.unblock) chose u
    assist_side: int = 0  # the steering assist's way round the obstacle: +1 counter-clockwise, -1 clockwise


class BackupFilter:
    """Safety filter over a set of backup controllers (default: the paper's k_b0, k_b1, k_b2)."""

    def __init__(self, config: Optional[FilterConfig] = None, backups: Sequence[BackupController] = DEFAULT_BACKUPS):
        self.config = config if config is not None else FilterConfig()
        if not isinstance(self.config, FilterConfig):
            raise TypeError(f"config must be a FilterConfig; got {type(self.config).__name__}")
        if not backups:
            raise ValueError("at least one backup controller is needed")
        self.backups = tuple(backups)
        c = self.config
        self.u_max = np.array([c.v_max, c.w_max])
        self._params = kernel_params(c.v_max, c.w_max, c.eps, c.footprint)  # the kernels' vector, footprint included
        self._weight = np.array(c.input_weight)  # W = diag(w_v, w_w) of the QP objective
        self._qps = {}  # backup -> BcbfQP (OSQP workspaces set up once)

    @property
    def n_backups(self) -> int:
        return len(self.backups)

    # ---------------------------------------------------------------- checks
    def _check(self, state, u_des, obstacles, backup):
        x = np.array(state, dtype=float)  # a fresh C-contiguous copy, as the kernels require
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise ValueError(f"state must be 3 finite numbers [x, y, theta]; got {state!r}")
        u = np.array(u_des, dtype=float)
        if u.shape != (2,) or not np.all(np.isfinite(u)):
            raise ValueError(f"u_des must be 2 finite numbers [v, w]; got {u_des!r}")
        self._check_index(backup)
        return x, u, pack(obstacles)

    def _check_index(self, backup):
        if isinstance(backup, bool) or not isinstance(backup, (int, np.integer)) or not 0 <= backup < self.n_backups:
            raise ValueError(f"backup must be an index in 0..{self.n_backups - 1}; got {backup!r}")

    # ---------------------------------------------------------------- flows
    def diagnose(self, x: np.ndarray, obs: np.ndarray, index: int) -> BackupDiagnostics:
        """Flow, sensitivity rows and C_E membership of one backup from state x."""
        c, bk = self.config, self.backups[index]
        # obstacles no flow can reach within T are skipped exactly (mbcbf.obstacles.reachable_flow)
        obs, phi, sens = reachable_flow(bk.flow, x, obs, self._params, c.horizon, c.n_samples, c.alpha)
        G, b, hs, hb = bk.rows(x, phi, sens, obs, self._params, c.alpha, c.alpha_b)
        min_h, h_x = _flow_minima(hs, obs.shape[0])
        tol = c.membership_tol
        return BackupDiagnostics(index, bool(min_h >= -tol and hb >= -tol), min_h, float(hb), phi[:, :3], G, b, h_x)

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

    def _backup_input(self, x, obs, index):
        u, du = np.zeros(2), np.zeros((2, 4))
        self.backups[index].control(np.append(x, 0.0), obs, self._params, u, du)
        return np.clip(u, -self.u_max, self.u_max)

    def _solve(self, diag: BackupDiagnostics, u_des, assist: bool = False) -> QPSolution:
        """diag's BCBF-QP for u_des; ``assist``: with the steering assist's objective weight
        (``unblock_assist_weight``) instead of ``input_weight`` -- the same constraints."""
        key = (diag.index, assist)
        qp = self._qps.get(key)
        if qp is None:
            c = self.config
            weight = c.unblock_assist_weight if assist else c.input_weight
            qp = self._qps[key] = BcbfQP(self.u_max, c.osqp_eps, c.osqp_max_iter, c.osqp_eps_refine, weight)
        return qp.solve(diag.G, diag.b, u_des)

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
            return self._result(t0, u, u_des, True, backup, backup, math.inf, "no_obstacles", "unconstrained",
                                np.zeros(0, dtype=int), [])
        diags = [self.diagnose(x, obs, i) for i in range(self.n_backups)]
        h = diags[0].h_x
        order = [backup] + ([prefer] if prefer is not None and prefer != backup else [])
        return self._decide(t0, x, u_des, obs, backup, h, diags, order)

    def least_intervention(self, state, u_des, obstacles: Sequence[Obstacle]) -> FilterResult:
        """Baseline selector: solve every backup whose C_E holds x and keep the smallest QP objective
        (u - u_des)^T W (u - u_des) (|u - u_des|^2 for W = I)."""
        t0 = time.perf_counter()
        x, u_des, obs = self._check(state, u_des, obstacles, 0)
        if len(obs) == 0:
            return self.filter(state, u_des, obstacles, 0)
        diags = [self.diagnose(x, obs, i) for i in range(self.n_backups)]
        h = diags[0].h_x
        best = self._best_qp(diags, u_des, range(self.n_backups))
        requested = best[0] if best else 0
        return self._decide(t0, x, u_des, obs, requested, h, diags, [requested], solved=best)

    def _best_qp(self, diags, u_des, candidates):
        """(index, QPSolution) of the C_E-holding candidate with the least intervention, or None."""
        best = None
        for i in candidates:
            if not diags[i].in_ce:
                continue
            sol = self._solve(diags[i], u_des)
            if sol.solved and (best is None or self._objective(sol.u, u_des) < self._objective(best[1].u, u_des)):
                best = (i, sol)
        return best

    def _objective(self, u, u_des) -> float:
        d = u - u_des
        return float(self._weight[0] * d[0] * d[0] + self._weight[1] * d[1] * d[1])

    # ---------------------------------------------------------------- never block the driver
    def progress_share(self, state, u, u_des, heading: bool = False) -> float:
        """The share of the driver's progress toward the intermediate goal x_g that u makes.

        x_g is the pose reached by holding u_des for ``unblock_horizon`` (the paper's intermediate
        goal); with the distance d(a, b) = |p_a - p_b| (+ ``unblock_heading_scale`` |theta_a - theta_b|
        when the driver asks to turn rather than to move, |v_des| < ``unblock_v_min``, or with
        ``heading``) the share is 1 - d(x_g, x_u) / d(x_g, x), x_u the pose reached holding u: 1 for
        u = u_des, about 0 for a robot held still, < 0 for one that moves away.
        """
        x = np.asarray(state, dtype=float)
        horizon = self.config.unblock_horizon
        turn = heading or abs(u_des[0]) < self.config.unblock_v_min
        scale = self.config.unblock_heading_scale if turn else 0.0
        g = unicycle_step(x, u_des, horizon)
        need = math.hypot(g[0] - x[0], g[1] - x[1]) + scale * abs(g[2] - x[2])
        if need < 1e-9:
            return 1.0
        p = unicycle_step(x, u, horizon)
        return 1.0 - (math.hypot(g[0] - p[0], g[1] - p[1]) + scale * abs(g[2] - p[2])) / need

    def blocks(self, state, result: FilterResult) -> bool:
        """Whether ``result`` blocks the driver: the driver asks to move (|v_des| >= unblock_v_min) or to
        turn (|w_des| >= unblock_w_min) and the safe input makes less than ``unblock_progress`` of the
        progress toward x_g."""
        c = self.config
        wants = abs(result.u_des[0]) >= c.unblock_v_min or abs(result.u_des[1]) >= c.unblock_w_min
        return wants and self.progress_share(state, result.u, result.u_des) < c.unblock_progress

    def unblock(self, state, result: FilterResult, obstacles: Sequence[Obstacle] = (),
                side: int = 0) -> Optional[FilterResult]:
        """The anti-blocking step: None unless ``result`` blocks the driver (``blocks``); then

        1. the result of the other backup whose C_E holds x, whose QP solves and whose input makes
           the most progress toward x_g, provided it makes ``unblock_margin`` more than ``result``;
        2. else, with ``unblock_assist_gain`` > 0 and the driver heading into the nearest obstacle
           (``obstacles``, at the step's time), the steering assist (``assist``): the QP of a backup
           whose C_E holds x is solved for the driver's speed with a turn rate that steers the robot
           round that obstacle (``assist_command``; ``side`` as there) -- the robot goes round
           instead of standing, as a person would steer;
        3. else None.

        Only backups whose C_E holds x are candidates and each is solved with its own BCBF-QP, so
        the result is exactly as safe as any supervisor switch (the paper's rule); the assist only
        moves the QP's target and objective weight, never its constraints.
        """
        if not result.feasible or not result.backups or not self.blocks(state, result):
            return None
        t0 = time.perf_counter() - result.solve_time
        x, u_des = np.asarray(state, dtype=float), result.u_des
        share = self.progress_share(x, result.u, u_des)
        best = self._most_progress(x, u_des, result.backups, exclude=result.backup)
        if best is not None and best[0] > share + self.config.unblock_margin:
            _, i, sol = best
            return self._unblocked(t0, sol, u_des, i, result, assisted=False)
        return self.assist(state, result, obstacles, side)

    def assist(self, state, result: FilterResult, obstacles: Sequence[Obstacle] = (),
               side: int = 0) -> Optional[FilterResult]:
        """The steering assist on its own (step 2 of ``unblock``), whether or not ``result`` blocks: None
        without a feasible result, with the assist off (``unblock_assist_gain`` = 0) or when the driver
        does not head into the nearest obstacle; else the C_E-holding backup whose QP input for the
        assist's target (``assist_command``) makes the most progress toward it.  That QP weighs its
        input by ``unblock_assist_weight``, so that it keeps the assist's turn rather than trading it
        for a little speed.  The result's ``assist_side`` is the way round it took (the Supervisor
        keeps it while the assist is on)."""
        if not result.feasible or not result.backups or self.config.unblock_assist_gain <= 0:
            return None
        t0 = time.perf_counter() - result.solve_time
        x, u_des = np.asarray(state, dtype=float), result.u_des
        found = self._assist_target(x, u_des, obstacles, side)
        if found is None:
            return None
        target, side = found
        # the assist's target is a turn along the edge: its progress counts the heading too, or a backup that
        # creeps on without turning (the robot pressed against the obstacle) would tie with one that turns
        best = self._most_progress(x, target, result.backups, exclude=None, prefer=result.backup, heading=True,
                                   assist=True)
        if best is None:
            return None
        _, i, sol = best
        res = self._unblocked(t0, sol, u_des, i, result, assisted=True)
        res.assist_side = side
        return res

    def _most_progress(self, x, u_target, diags, exclude=None, prefer=None, heading=False, assist=False):
        """(share, index, QPSolution) of the C_E-holding backup whose QP input for ``u_target`` makes the most
        progress toward u_target's x_g (``prefer`` wins ties within unblock_margin), or None."""
        found = []
        for d in diags:
            if d.index == exclude or not d.in_ce:
                continue
            sol = self._solve(d, u_target, assist)
            if sol.solved:
                found.append((self.progress_share(x, sol.u, u_target, heading), d.index, sol))
        if not found:
            return None
        best = max(found, key=lambda f: f[0])
        for f in found:
            if f[1] == prefer and f[0] >= best[0] - self.config.unblock_margin:
                return f
        return best

    def _unblocked(self, t0, sol, u_des, index, result, assisted):
        res = self._result(t0, sol.u, u_des, True, index, result.requested, result.h, "", sol.status, sol.active,
                           result.backups)
        res.unblocked = "assist" if assisted else "switch"
        return res

    def assist_command(self, state, u_des, obstacles: Sequence[Obstacle], side: int = 0) -> Optional[np.ndarray]:
        """The steering assist's target (v_des, w), or None when there is no obstacle or the driver is not
        heading into the nearest one (its intermediate goal x_g lies nearer that obstacle's centre than x).

        w = ``unblock_assist_gain`` * (heading error to the assist's direction round the nearest obstacle),
        on the side ``side`` (+1 counter-clockwise, -1 clockwise; 0: the way round the robot already heads,
        forward or, for a reversing driver, backward -- not the driver's momentary turn, which near the
        centre line is noise and, for a slow driver steering back at the goal, flips the side).  The
        direction keeps ``unblock_assist_clearance`` off the edge: for a standing obstacle seen from outside
        that ring it is the line from x that touches the ring (less of a turn away from the driver's goal
        than the edge's tangent); otherwise the edge's tangent, turned outward within the ring the more the
        nearer the edge (45 deg at the edge), so that the robot peels off the edge instead of riding it at
        h ~ 0 (where 50 Hz sampling dipped h a few 1e-5 m below 0); ``unblock_assist_outward`` of the
        outward normal is added in every case."""
        found = self._assist_target(np.asarray(state, dtype=float), u_des, obstacles, side)
        return None if found is None else found[0]

    def _assist_target(self, x, u_des, obstacles, side):
        """(target, side) of ``assist_command``, or None."""
        if not obstacles:
            return None
        c = self.config
        obs = min(obstacles, key=lambda o: math.hypot(x[0] - o.x, x[1] - o.y) - o.radius)
        n = np.array([x[0] - obs.x, x[1] - obs.y])
        dist = float(np.hypot(n[0], n[1]))
        g = unicycle_step(x, u_des, c.unblock_horizon)
        travel = g[:2] - x[:2]
        if dist < 1e-9 or float(np.hypot(travel[0], travel[1])) < 1e-9:
            return None
        n /= dist
        if float(np.dot(travel, n)) >= 0.0:  # not heading into it: not this obstacle that blocks
            return None
        tangent = np.array([-n[1], n[0]])  # counter-clockwise round the obstacle
        if side == 0:  # the way round the robot already heads (forward or backward, as the driver drives)
            sign = -1.0 if u_des[0] < 0 else 1.0
            side = 1 if sign * (tangent[0] * math.cos(x[2]) + tangent[1] * math.sin(x[2])) >= 0.0 else -1
        tangent = tangent if side > 0 else -tangent
        ring = obs.radius + c.unblock_assist_clearance
        if dist > ring and obs.vx == 0.0 and obs.vy == 0.0:
            # a standing obstacle, seen from outside the ring: the line from x that touches the ring,
            # asin(ring / dist) off the direction to the centre (a moving one is not passed on a line: along its edge)
            s = ring / dist
            direction = math.sqrt(1.0 - s * s) * (-n) + s * tangent
        else:  # along the edge, turned outward the more the nearer the edge within the ring (45 deg at the edge)
            direction = tangent + max(0.0, ring - dist) / c.unblock_assist_clearance * n
        direction = direction + c.unblock_assist_outward * n
        heading = math.atan2(direction[1], direction[0]) + (math.pi if u_des[0] < 0 else 0.0)
        err = wrap_angle(heading - x[2])
        w = float(np.clip(c.unblock_assist_gain * err, -c.w_max, c.w_max))
        return np.array([float(u_des[0]), w]), int(side)

    def _decide(self, t0, x, u_des, obs, requested, h, diags, order, solved=None):
        for i in order:
            if not diags[i].in_ce:
                continue
            sol = solved[1] if solved is not None and solved[0] == i else self._solve(diags[i], u_des)
            if sol.solved:
                reason = "" if i == requested else "other_backup"
                return self._result(t0, sol.u, u_des, True, i, requested, h, reason, sol.status, sol.active, diags)
        rest = [i for i in range(self.n_backups) if i not in order]
        best = self._best_qp(diags, u_des, rest)
        if best is not None:
            i, sol = best
            return self._result(t0, sol.u, u_des, True, i, requested, h, "other_backup", sol.status, sol.active, diags)
        holders = [i for i in order + rest if diags[i].in_ce]
        if holders:
            i, reason = holders[0], "backup_input"
            u = self._backup_input(x, obs, i)
        else:
            i, u, reason = *self._best_flow(x, obs, diags), "best_flow"
        return self._result(t0, u, u_des, False, i, requested, h, reason, reason, np.zeros(0, dtype=int), diags)

    def _best_flow(self, x, obs, diags):
        """(backup, k_b(x)) of fallback 4, lexicographic over the obstacles x is outside of first."""
        c = self.config
        tau = np.linspace(0.0, c.horizon, c.n_samples + 1)
        inside = h_each(x[None, :], np.zeros(1), obs, self._params)[0] < -c.membership_tol
        outside_obs = obs[~inside]
        candidates = [(d.index, d.flow, obs) for d in diags]
        if inside.any() and len(outside_obs):
            candidates += [(d.index, d.flow, outside_obs) for d in
                           (self.diagnose(x, outside_obs, i) for i in range(self.n_backups))]
        best, best_key = None, None
        for i, flow, against in candidates:
            h_min = h_each(flow, tau, obs, self._params).min(axis=0)  # min over the flow of each h_j, (n_obs,)
            out_min = h_min[~inside].min() if (~inside).any() else math.inf
            key = (min(0.0, out_min), h_min[inside].min() if inside.any() else 0.0, out_min)
            if best_key is None or key > best_key:
                best, best_key = (i, against), key
        i, against = best
        return i, self._backup_input(x, against, i)

    def _result(self, t0, u, u_des, feasible, used, requested, h, reason, status, active, diags):
        return FilterResult(
            u=u, u_des=u_des, feasible=feasible, backup=int(used), requested=int(requested), h=h,
            fallback=reason, qp_status=status, active=active, intervention=math.hypot(u[0] - u_des[0], u[1] - u_des[1]),
            solve_time=time.perf_counter() - t0, backups=diags,
        )


@njit(cache=True)
def _flow_minima(hs, n_obs):
    """(min h over the flow rows, h(x)): hs ends with the terminal row; rows 0..n_obs-1 sit at tau = 0."""
    return hs[:-1].min(), hs[:n_obs].min()
