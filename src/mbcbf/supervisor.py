"""Supervisor: holds the active backup and switches only when the switch is safe.

Paper, "BCBF Modification": a switch from k_bi to k_bj is accepted only when x is in C_E^j
(the BCBF-QP constraints for k_bj hold), so the QP stays solvable across the switch.  The
filter's fallback order (requested, then the active backup) implements exactly this rule.

Never block the driver (``FilterConfig.unblock``, on by default): after the requested backup's
step, if its safe input blocks the driver -- the driver asks |v_des| >= ``unblock_v_min`` and the
input makes less than ``unblock_progress`` of the progress toward the driver's intermediate goal
x_g (u_des held for ``unblock_horizon``) -- the supervisor switches to the other backup whose C_E
holds x and whose QP input makes the most progress, if it makes ``unblock_margin`` more
(``BackupFilter.unblock``).  That backup is then kept for ``unblock_hold`` seconds whatever is
requested (hysteresis: no chatter between a blocking request and the law), unless it blocks in
turn.  When no backup helps and the driver heads into the nearest obstacle, the steering assist
solves a C_E-holding backup's QP for the driver's speed with a turn rate along the obstacle's edge,
so the robot goes round instead of standing (``unblock_assist_gain``; 0 turns it off).  Once on,
the assist stays on -- and keeps its way round -- while the driver still heads into the obstacle,
until ``unblock_assist_hold`` seconds after its last step, and goes first on those steps, blocked
or not: a slow driver (|v_des| < ``unblock_v_min``) who steers back into the obstacle is not
"blocked" on such a step (turning counts as progress), and taking its turn undid the assist's, so
the robot rocked at the edge (family slow-into-cone).  A request
for a blocking backup therefore never locks the robot in; the constraints are the BCBF constraints
of the backup used, as for every switch.  ``Supervisor(filt, unblock=False)`` turns the law off
(the single-backup baselines of ``mbcbf eval``).
"""
import math
import time
from typing import Optional, Sequence, Union

from .filter import BackupFilter, FilterResult
from .obstacles import Obstacle

LEAST_INTERVENTION = "least-intervention"


class Supervisor:
    """Wraps a BackupFilter with the active-backup state and the selector.

    ``step(state, u_des, obstacles, request, t)`` takes the requested backup index, or
    ``"least-intervention"`` to solve every backup and take the smallest QP objective; ``t`` is
    the step's time [s] for the hold of the anti-blocking law (default: the monotonic clock).
    """

    def __init__(self, filt: BackupFilter, initial: int = 0, unblock: Optional[bool] = None):
        filt._check_index(initial)
        self.filter = filt
        self.active = initial
        self.switches = 0
        self.unblock = filt.config.unblock if unblock is None else bool(unblock)
        self.unblocks = 0  # switches made by the anti-blocking law
        self._hold_until = -math.inf
        self._assist_until = -math.inf  # the steering assist stays on until then, while the driver heads in
        self._assist_side = 0  # its way round (FilterResult.assist_side) while it is on

    def step(self, state, u_des, obstacles: Sequence[Obstacle],
             request: Optional[Union[int, str]] = None, t: Optional[float] = None) -> FilterResult:
        """One control step; ``request=None`` keeps the active backup."""
        now = time.monotonic() if t is None else float(t)
        held = self.unblock and now < self._hold_until
        if request == LEAST_INTERVENTION and not held:
            res = self.filter.least_intervention(state, u_des, obstacles)
        else:
            target = self.active if request is None or request == LEAST_INTERVENTION or held else request
            res = self.filter.filter(state, u_des, obstacles, target, prefer=self.active)
        if self.unblock:
            # while the assist is on it goes first, blocked or not: a slow driver who steers back into the obstacle
            # is not blocked on that step (it only turns), and taking its turn (or a switch to a backup that
            # takes it) undid the assist's, so the robot rocked at the edge
            alt = self.filter.assist(state, res, obstacles, side=self._assist_side) \
                if now < self._assist_until else None
            if alt is None:
                alt = self.filter.unblock(state, res, obstacles)
            if alt is not None and alt.unblocked == "assist":
                self._assist_until = now + self.filter.config.unblock_assist_hold
                self._assist_side = alt.assist_side
            elif alt is None:
                self._assist_until = -math.inf  # the driver no longer heads into the obstacle: the assist is off
            if alt is not None:
                res = alt
                self.unblocks += 1
                if res.backup != self.active:
                    self._hold_until = now + self.filter.config.unblock_hold
        if res.backup != self.active:
            self.switches += 1
        self.active = res.backup
        return res
