"""Driver styles: how a person at the pad drives, on top of what they want (issue 22).

A ``DriverStyle`` is a set of seeded, documented parameters; ``StyledDriver(inner, style)`` applies it to any
driver callable with ``label(t)`` (a ``mbcbf.sim.drivers.ScriptedDriver``, or the plan driver of
mbcbf.intention.training.data_families).  ``style.params(base)`` gives the ``DriverParams`` the inner driver
should be built with (reaction time and speed are the inner driver's own parameters).

=================  ============================================================================================
parameter          what the driver does
=================  ============================================================================================
steering           "continuous": the stick follows w; "pulse": the driver taps the stick -- +-w_pulse for the
                   share min(|w| / w_pulse, 1) of each pulse_period, 0 the rest (the same mean turn rate)
pulse_period       [s] one tap cycle (pulse steering)
w_pulse            [rad/s] the turn rate of a tap (pulse steering)
delay              [s] the reaction time: DriverParams.delay (acts on the odometry seen that long ago)
k_heading          [rad/s per rad] the steering gain: DriverParams.k_heading (None: the inner driver's own);
                   a high gain with a long reaction time weaves (the delayed heading loop overshoots)
speed              [m/s] the habitual speed: DriverParams.speed
pause_rate         [1/s] deadman pauses: the driver lets go of the deadman (command 0) at random times, a
                   Poisson process of this rate (0: never)
pause_length       [s] how long each pause lasts
label_lag          [s] the label press against the motion: > 0 presses late (the label at t is the intention
                   at t - label_lag); < 0 presses early (the motion follows the press: the command at t is the
                   one the driver meant at t - |label_lag|; 0 before that)
arrival_ended      plan legs end once the driver has arrived and held still for ``dwell`` s, not at their
                   duration (the plan driver reads it; a single-scenario driver ignores it)
dwell              [s] see arrival_ended
=================  ============================================================================================

The pauses are seeded by ``reset(seed)`` (``np.random.default_rng([seed, 22])``; the inner driver gets
``seed``), so a styled run is reproducible.
"""
import math
from collections import deque
from dataclasses import dataclass, replace
from typing import Optional, Tuple

import numpy as np

from .config import DriverParams, _check_number

STEERING = ("continuous", "pulse")


@dataclass(frozen=True)
class DriverStyle:
    """A driver's habits (see the module docstring)."""

    name: str = "default"
    steering: str = "continuous"
    pulse_period: float = 0.4
    w_pulse: float = 1.0
    delay: float = 0.2
    speed: float = 0.8
    k_heading: Optional[float] = None
    pause_rate: float = 0.0
    pause_length: float = 0.5
    label_lag: float = 0.0
    arrival_ended: bool = False
    dwell: float = 1.0

    def __post_init__(self):
        if self.steering not in STEERING:
            raise ValueError(f"DriverStyle.steering must be one of {STEERING}; got {self.steering!r}")
        for name in ("pulse_period", "w_pulse", "speed", "pause_length", "dwell"):
            _check_number("DriverStyle", name, getattr(self, name), strict=True)
        for name in ("delay", "pause_rate"):
            _check_number("DriverStyle", name, getattr(self, name))
        _check_number("DriverStyle", "label_lag", self.label_lag, low=-math.inf)
        if self.k_heading is not None:
            _check_number("DriverStyle", "k_heading", self.k_heading, strict=True)

    def params(self, base: Optional[DriverParams] = None) -> DriverParams:
        """The inner driver's parameters: ``base`` with this style's reaction time and speed (and steering gain)."""
        out = replace(base if base is not None else DriverParams(), delay=float(self.delay), speed=float(self.speed))
        return out if self.k_heading is None else replace(out, k_heading=float(self.k_heading))


class StyledDriver:
    """``inner`` driven with a style's steering, pauses and label timing (see the module docstring)."""

    def __init__(self, inner, style: DriverStyle, seed: Optional[int] = None):
        self.inner, self.style = inner, style
        self.reset(seed)

    def __getattr__(self, name):  # stop_point, intention, ...: the inner driver's
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)

    def reset(self, seed: Optional[int] = None) -> None:
        if callable(getattr(self.inner, "reset", None)):
            self.inner.reset(seed)
        self.rng = np.random.default_rng([0 if seed is None else int(seed) % (2 ** 31), 22])
        self._history = deque()  # (t, u, label) of the inner driver
        self._pause_at = self._next_pause(0.0)

    def _next_pause(self, t: float) -> float:
        rate = self.style.pause_rate
        return math.inf if rate <= 0 else t + float(self.rng.exponential(1.0 / rate))

    def _recorded(self, t: float):
        """The last (t, u, label) recorded at or before t (None before the first)."""
        out = None
        for item in self._history:
            if item[0] > t + 1e-9:
                break
            out = item
        return out

    def __call__(self, t: float, state, scenario) -> Tuple[float, float]:
        s = self.style
        u = tuple(float(c) for c in self.inner(t, state, scenario))
        self._history.append((t, u, int(self.inner.label(t))))
        keep = abs(s.label_lag) + 1.0
        while len(self._history) > 2 and self._history[1][0] < t - keep:
            self._history.popleft()
        if s.label_lag < 0:
            past = self._recorded(t + s.label_lag)
            u = past[1] if past is not None else (0.0, 0.0)
        v, w = u
        if s.steering == "pulse" and w != 0.0:
            duty = min(abs(w) / s.w_pulse, 1.0)
            on = (t / s.pulse_period + 1e-9) % 1.0 < duty - 1e-9  # the tolerance: a 50 Hz grid lands on the edges
            w = math.copysign(max(abs(w), s.w_pulse), w) if on else 0.0
        while t >= self._pause_at + s.pause_length:
            self._pause_at = self._next_pause(self._pause_at + s.pause_length)
        if self._pause_at <= t:
            return 0.0, 0.0  # the deadman let go: teleop sends zero
        return float(v), float(w)

    def label(self, t: float) -> int:
        """The label pressed at t: the intention at t - label_lag when the press is late."""
        if self.style.label_lag > 0:
            past = self._recorded(t - self.style.label_lag)
            if past is not None:
                return past[2]
            if self._history:
                return self._history[0][2]
        return int(self.inner.label(t))
