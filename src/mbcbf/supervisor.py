"""Supervisor: holds the active backup and switches only when the switch is safe.

Paper, "BCBF Modification": a switch from k_bi to k_bj is accepted only when x is in C_E^j
(the BCBF-QP constraints for k_bj hold), so the QP stays solvable across the switch.  The
filter's fallback order (requested, then the active backup) implements exactly this rule.
"""
from typing import Optional, Sequence, Union

from .filter import BackupFilter, FilterResult
from .obstacles import Obstacle

LEAST_INTERVENTION = "least-intervention"


class Supervisor:
    """Wraps a BackupFilter with the active-backup state and the selector.

    ``step(state, u_des, obstacles, request)`` takes the requested backup index, or
    ``"least-intervention"`` to solve every backup and take the smallest |u - u_des|.
    """

    def __init__(self, filt: BackupFilter, initial: int = 0):
        filt._check_index(initial)
        self.filter = filt
        self.active = initial
        self.switches = 0

    def step(self, state, u_des, obstacles: Sequence[Obstacle],
             request: Optional[Union[int, str]] = None) -> FilterResult:
        """One control step; ``request=None`` keeps the active backup."""
        if request == LEAST_INTERVENTION:
            res = self.filter.least_intervention(state, u_des, obstacles)
        else:
            target = self.active if request is None else request
            res = self.filter.filter(state, u_des, obstacles, target, prefer=self.active)
        if res.backup != self.active:
            self.switches += 1
        self.active = res.backup
        return res
