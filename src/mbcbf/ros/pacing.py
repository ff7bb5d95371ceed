"""When the filter node steps: on each odometry message, at most ``rate`` steps per second on average.

The node steps when odometry arrives (the freshest state) and, while odometry is missing, on its timer.
The rule before this module stepped on an odometry message only when 0.9 periods had passed since the last
step: 50 Hz odometry with a few milliseconds of jitter (one interval 23 ms, the next 17 ms) then lost the
step of every short interval -- 41-43 Hz of safe commands from 48-49 Hz of odometry, measured with
``python -m mbcbf.ros.bench`` on a loaded machine.  A token bucket keeps the cap on the average rate
(odometry at 100 Hz still gives ``rate`` steps per second) and lets a short interval through.
"""
from ..config import check_number


class StepPacer:
    """A token bucket: ``rate`` tokens per second, at most ``burst`` saved; a step spends one.

    ``ready(now)`` is True (and spends a token) when a step may run at ``now`` [s, a monotonic clock].
    With messages at or below ``rate`` every message steps, whatever their jitter, as long as the
    intervals' running sum stays within ``burst - 1`` periods of its schedule; faster messages are thinned
    to ``rate`` on average, never more than ``burst`` steps back to back.
    """

    def __init__(self, rate: float, burst: float = 2.0):
        check_number("StepPacer", "rate", rate, strict=True)  # [Hz]
        check_number("StepPacer", "burst", burst, low=1.0)  # [steps]
        self.period, self.burst = 1.0 / float(rate), float(burst)
        self._tokens, self._t = self.burst, None

    def ready(self, now: float) -> bool:
        """True, spending a token, when a step may run at ``now``; False (nothing spent) otherwise."""
        now = float(now)
        if self._t is not None and now > self._t:  # a clock that does not advance earns nothing
            self._tokens = min(self.burst, self._tokens + (now - self._t) / self.period)
        self._t = now if self._t is None else max(self._t, now)
        if self._tokens >= 1.0 - 1e-9:  # a message exactly one period later is never refused by rounding
            self._tokens -= 1.0
            return True
        return False
