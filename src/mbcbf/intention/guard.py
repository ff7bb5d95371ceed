"""Blocked-driver guard: while the chosen backup blocks the driver, ask for least intervention.

The paper's law requests kappa = argmax R.  Some backups block some maneuvers outright: k_b0
cannot turn through the head-on direction, whose thin wedge lies outside C_E^0, so the QP holds
the robot still while the driver keeps turning into it.  A model trained on driver labels keeps
requesting the blocking backup there.  The guard watches the filter's intervention |u - u_des|:
above ``threshold`` it requests the least-intervention selector for ``hold`` seconds, after which
the learned choice resumes.  The supervisor still switches only into a C_E that holds x, so the
guard changes which safe backup is used, never whether the command is filtered.
"""
import math


class BlockGuard:
    """``blocked(t, intervention)`` is True from a large intervention until ``hold`` s later."""

    def __init__(self, threshold: float, hold: float):
        if not (threshold >= 0 and hold >= 0 and math.isfinite(threshold) and math.isfinite(hold)):
            raise ValueError(f"BlockGuard needs finite threshold, hold >= 0; got {threshold!r}, {hold!r}")
        self.threshold, self.hold = threshold, hold
        self.reset()

    def reset(self) -> None:
        self._until = -math.inf

    def blocked(self, t: float, intervention: float) -> bool:
        if self.threshold > 0 and intervention > self.threshold:
            self._until = t + self.hold
        return t < self._until
