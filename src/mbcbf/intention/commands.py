"""What the driver's commands did before this step: the command-history features (issue 22).

With ``features.commands: history`` (config/intention.yaml) the three slots of gamma_t that a planar robot
leaves constant -- z, ydot (the lateral velocity of a unicycle) and zdot, masked as dead in every model trained
without this setting -- carry instead:

=========  ============  =================================================================================
slot       name          value
=========  ============  =================================================================================
z  (2)     v_hold        the driver's v_des at the last step whose command was not zero (0 before the first):
                         through a deadman pause (teleop sends zero) it keeps the speed the driver let go at,
                         while a driver who stopped on purpose slowed down first (a small v_hold)
ydot (5)   w_low         w_des low-passed, first order, time constant ``w_tau``: the turn the driver means,
                         the same for pulse ("tapping") and continuous steering of the same mean turn rate
zdot (6)   v_low         v_des low-passed, time constant ``v_tau``: the speed habit over the last seconds,
                         longer than the window sees
=========  ============  =================================================================================

The filters run on the feature grid (``dt`` = the time since the previous step; the first step starts them at
its own command), so training data, bags, the simulator's "learned" selector and the intention node -- all fed
through mbcbf.intention.runtime.FeatureStream -- compute the same values.  Under the mirror y -> -y only w_low
changes sign, as ydot did (mbcbf.intention.features.MIRROR_SIGN stays as it was).
"""
import math
from typing import Optional, Tuple

COMMANDS = ("none", "history")
SLOTS = {"v_hold": 2, "w_low": 5, "v_low": 6}  # gamma_t indices the history overwrites


class CommandHistory:
    """The running v_hold, w_low, v_low of one command stream (see the module docstring)."""

    def __init__(self, w_tau: float, v_tau: float):
        for name, tau in (("w_tau", w_tau), ("v_tau", v_tau)):
            if not (isinstance(tau, (int, float)) and math.isfinite(tau) and tau > 0):
                raise ValueError(f"CommandHistory.{name} must be finite and > 0; got {tau!r}")
        self.w_tau, self.v_tau = float(w_tau), float(v_tau)
        self.reset()

    def reset(self) -> None:
        self._t: Optional[float] = None
        self.v_hold = self.w_low = self.v_low = 0.0

    def update(self, t: float, u) -> Tuple[float, float, float]:
        """(v_hold, w_low, v_low) after the command u = [v_des, w_des] at time t [s] (non-decreasing)."""
        v, w = float(u[0]), float(u[1])
        if not (math.isfinite(t) and math.isfinite(v) and math.isfinite(w)):
            raise ValueError(f"CommandHistory.update needs a finite t and command; got t={t!r}, u={u!r}")
        if self._t is None:
            self.w_low, self.v_low = w, v
        else:
            dt = t - self._t
            if dt < 0:
                raise ValueError(f"CommandHistory.update: t went back from {self._t} to {t}")
            a_w, a_v = 1.0 - math.exp(-dt / self.w_tau), 1.0 - math.exp(-dt / self.v_tau)
            self.w_low += a_w * (w - self.w_low)
            self.v_low += a_v * (v - self.v_low)
        if v != 0.0 or w != 0.0:
            self.v_hold = v
        self._t = float(t)
        return self.v_hold, self.w_low, self.v_low
