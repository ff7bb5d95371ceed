"""Supervisor: holds the active backup and switches only when the switch is safe.

Paper, "BCBF Modification": a switch from k_bi to k_bj is accepted only when x is in C_E^j
(the BCBF-QP constraints for k_bj hold), so the QP stays solvable across the switch.  The
filter's fallback order (requested, then the active backup) implements exactly this rule.

After each BCBF step the never-block law (mbcbf.unblock.NeverBlock, ``FilterConfig.unblock``, on by
default) may pick another C_E-holding backup, or the steering assist, when the step's input blocks the
driver; a backup it chose is then kept for ``unblock.hold`` seconds whatever is requested.  Every input
is still the BCBF-QP solution of a backup whose C_E holds x.  ``Supervisor(filt, unblock=False)`` turns
the law off (the paper's plain switching, and the single-backup baselines of ``mbcbf eval``).

``FilterConfig.request_tolerance`` > 0 bounds what a request may cost the driver: every backup is solved as
for least intervention, and the requested one is used only when its C_E holds x and its QP objective
(u - u_des)^T W (u - u_des) exceeds the smallest one by at most the tolerance; otherwise the step is least
intervention's (``Fallback.OTHER_BACKUP``).  Either way the input is a C_E-holding backup's BCBF-QP solution, so
the switching rule above still holds.  0 (the default): the request is tried first, then the active backup.

``FilterConfig.follow_backup`` > 0 (off by default and in the building profile, docs/filter.md): when fallback 3 applied
a holding backup's own input (k_b3 stop, k_b4 sidestep: x in its C_E, no QP solvable), the supervisor keeps
applying that backup's input (BackupFilter.follow) for that long, while x stays in its C_E and the input passes rule
3's held checks; the QP is not tried meanwhile.  Otherwise the corridor's k_b4 alternates a QP step that backs the
robot off and a k_b4(x) step that drives it forward at full speed (docs/filter.md, "Fallbacks").  Not for the
evasive backups: following their full-speed maneuvers for 0.3 s lost a room goal (room 23 of seed 2).

``FilterConfig.best_flow_dwell`` > 0 (off by default, 0.3 s in the building profile): a step that takes fallback 5
(best_flow) while no dwell runs starts one; for that long the supervisor takes fallback 5
(BackupFilter.flow_fallback) where a step would take rule 4 (recover).  A rule-4 step after the dwell is the
filter's own, and any step other than fallback 5 ends the dwell.  Cornered in a person's lane the two otherwise
alternate step by step, rule 4's stop QP turning the heading straight back from best_flow's turn.
"""
import time
from typing import Optional, Sequence, Union

from .filter import BackupFilter, FilterResult
from .obstacles import Obstacle
from .reasons import Fallback
from .unblock import NeverBlock

LEAST_INTERVENTION = "least-intervention"


class Supervisor:
    """Wraps a BackupFilter with the active-backup state, the selector and the never-block law.

    ``step(state, u_des, obstacles, request, t)`` takes the requested backup index, or
    ``"least-intervention"`` to solve every backup and take the smallest QP objective; ``t`` is
    the step's time [s] for the law's holds (default: the monotonic clock).
    """

    def __init__(self, filt: BackupFilter, initial: int = 0, unblock: Optional[bool] = None):
        filt._check_index(initial)
        self.filter = filt
        self.active = initial
        self.switches = 0
        enabled = filt.config.unblock.enabled if unblock is None else bool(unblock)
        self.law: Optional[NeverBlock] = NeverBlock(filt) if enabled else None
        # (backup, until [s]): fallback 3's holding input kept on (FilterConfig.follow_backup)
        self.following: Optional[tuple] = None
        # until when [s] fallback 5 is taken for rule 4 (FilterConfig.best_flow_dwell), or None
        self.flowing: Optional[float] = None

    @property
    def unblock(self) -> bool:
        """Whether the never-block law runs."""
        return self.law is not None

    @property
    def unblocks(self) -> int:
        """Steps on which the never-block law chose the input."""
        return 0 if self.law is None else self.law.unblocks

    def step(self, state, u_des, obstacles: Sequence[Obstacle],
             request: Optional[Union[int, str]] = None, t: Optional[float] = None) -> FilterResult:
        """One control step; ``request=None`` keeps the active backup."""
        now = time.monotonic() if t is None else float(t)
        if self.following is not None:
            backup, until = self.following
            res = self.filter.follow(state, u_des, obstacles, backup) if now < until else None
            if res is not None:
                return self._done(res)
            self.following = None
        held = self.law is not None and self.law.holds(now)
        tolerance = self.filter.config.request_tolerance
        if request == LEAST_INTERVENTION and not held:
            res = self.filter.least_intervention(state, u_des, obstacles)
        elif tolerance > 0.0 and request is not None and not held:
            res = self._within_tolerance(state, u_des, obstacles, request, tolerance)
        else:
            target = self.active if request is None or request == LEAST_INTERVENTION or held else request
            res = self.filter.filter(state, u_des, obstacles, target, prefer=self.active)
        dwell = self.filter.config.best_flow_dwell
        if dwell > 0.0:
            if res.fallback is Fallback.RECOVER and self.flowing is not None and now < self.flowing:
                res = self.filter.flow_fallback(state, u_des, obstacles, res)
            elif res.fallback is Fallback.BEST_FLOW and (self.flowing is None or now >= self.flowing):
                self.flowing = now + dwell
            elif res.fallback is not Fallback.BEST_FLOW:
                self.flowing = None
        if self.law is not None:
            res = self.law.step(state, res, obstacles, self.active, now)
        follow = self.filter.config.follow_backup
        if follow > 0.0 and res.fallback is Fallback.BACKUP_INPUT and res.backup in self.filter.holding:
            self.following = (res.backup, now + follow)
        return self._done(res)

    def _done(self, res: FilterResult) -> FilterResult:
        if res.backup != self.active:
            self.switches += 1
        self.active = res.backup
        return res

    def _within_tolerance(self, state, u_des, obstacles, request: int, tolerance: float) -> FilterResult:
        """The requested backup's BCBF-QP input while its objective is within ``tolerance`` of least
        intervention's; else least intervention's step, marked as a fallback from the request."""
        t0 = time.perf_counter()
        filt = self.filter
        filt._check_index(request)
        best = filt.least_intervention(state, u_des, obstacles)
        if not best.backups:  # no obstacles: nothing to choose, the request stays the active backup
            return filt.rebuild(best, backup=request, requested=request)
        if best.backup == request:  # the request is the least intervention
            return filt.rebuild(best, requested=request)
        diag = best.backups[request]
        if best.feasible and diag.in_ce:
            sol = filt.solve(diag, best.u_des)
            if sol.solved and filt._objective(sol.u, best.u_des) <= filt._objective(best.u, best.u_des) + tolerance:
                return filt.rebuild(best, u=sol.u, backup=request, requested=request, fallback=Fallback.NONE,
                                    qp_status=sol.status, active=sol.active, solve_time=time.perf_counter() - t0)
        fallback = Fallback.OTHER_BACKUP if best.feasible else best.fallback
        return filt.rebuild(best, requested=request, fallback=fallback, solve_time=time.perf_counter() - t0)

