"""Driver-style families (issue 22): a population of driver styles to train on, and styles held out.

Each family draws the scenes of ``base`` (the same kinds and geometry ranges, mbcbf.intention.training
.data_families) and drives them in a style (mbcbf.sim.driver_styles.DriverStyle):

==============  ===================================================================================  ========
family          style                                                                                in training
==============  ===================================================================================  ========
population      drawn per episode from config/intention.yaml ``population:`` (mbcbf.intention        yes (for
                .population; a data set records it; the shipped model's since session 9): steering   a model
                pulse (p 0.3; period 0.3-0.6 s, w_pulse 0.8-1.2 rad/s) or continuous; reaction time  trained
                0.1-0.5 s; speed 0.6-0.9 m/s; deadman pauses (p 0.4; 0.03-0.25 per s, 0.3-1.2 s      on it)
                each); label press -0.6..+0.6 s from the motion; plan legs ended by arrival (p 0.3,
                dwell 0.5-1.5 s); a draw within 0.3 of a held-out style is drawn again.  LEGACY
                (the model before): reaction 0.1-0.4 s, pauses 0.03-0.1 per s of 0.3-0.8 s, presses
                -0.3..+0.3 s, no exclusion
style-tapper    pulse steering, period 0.5 s at 1.5 rad/s; reaction 0.45 s; 0.8 m/s; presses 0.5 s    no
                late
style-hesitant  continuous; reaction 0.5 s; 0.5 m/s; a 1 s deadman pause every ~5 s; presses 0.5 s    no
                early (the motion follows the press)
style-brisk     continuous; reaction 0.1 s; 1.0 m/s; plan legs end 0.5 s after arrival; on-time       no
==============  ===================================================================================  ========

Held out as STYLES, not only as parameter values.  Against LEGACY every held-out style lies outside the ranges
(tapper in tap rate, reaction time and press timing; hesitant in reaction time, speed, pause rate and length and
press timing; brisk in speed).  Against the configured ranges the tapper's tap rate (1.5 rad/s) and the hesitant's
and brisk's speeds (0.5, 1.0 m/s) lie outside; every other parameter of the three lies INSIDE (the tapper's
reaction 0.45 s and late presses, the hesitant's reaction 0.5 s, pauses and early presses, the brisk's reaction
0.1 s and dwell), and what keeps their combinations out is the exclusion: no draw comes within ``exclusion`` of
one in ``style_distance`` (each parameter's difference over the width of its range, Euclidean; infinite when a
habit differs) -- test_intent_styles checks both.
Every style steers with DriverParams' gain (k_heading 2.5; DriverStyle.k_heading can change it): a
population that also drew it in 1.5-4.0 scored worse on the held-out styles and families (docs/intention.md,
"Steering gain"), so the population does not draw it.
The labels are the presses (as on a bag): a late presser's label changes after its motion did.
"""
import math
from dataclasses import replace
from typing import List, Optional, Tuple

import numpy as np

from ...sim.config import DriverParams
from ...sim.driver_styles import DriverStyle
from ..population import LEGACY, PopulationConfig

HELD_OUT_STYLE = {
    "style-tapper": DriverStyle("tapper", steering="pulse", pulse_period=0.5, w_pulse=1.5, delay=0.45, speed=0.8,
                                label_lag=0.5),
    "style-hesitant": DriverStyle("hesitant", delay=0.5, speed=0.5, pause_rate=0.2, pause_length=1.0,
                                  label_lag=-0.5),
    "style-brisk": DriverStyle("brisk", delay=0.1, speed=1.0, arrival_ended=True, dwell=0.5),
}


def habit_parameters(style: DriverStyle) -> List[str]:
    """The population parameters that act on ``style``: reaction time, speed and press timing, and the tap period
    and rate (pulse steering), pause rate and length (pauses), dwell (arrival-ended legs)."""
    names = ["delay", "speed", "label_lag"]
    names += ["pulse_period", "w_pulse"] if style.steering == "pulse" else []
    names += ["pause_rate", "pause_length"] if style.pause_rate > 0 else []
    return names + (["dwell"] if style.arrival_ended else [])


def style_distance(a: DriverStyle, b: DriverStyle, pop: PopulationConfig = LEGACY) -> float:
    """How far style a lies from style b in the population's joint parameter space: inf when they differ in a habit
    (steering kind, pauses or not, arrival-ended legs or not); else the Euclidean norm of their differences in
    reaction time, speed and press timing (and tap period and rate, pause rate and length, dwell where both have
    that habit), each divided by the width of the population's range of it."""
    if a.steering != b.steering or (a.pause_rate > 0) != (b.pause_rate > 0) or a.arrival_ended != b.arrival_ended:
        return math.inf
    total = 0.0
    for name in habit_parameters(a):
        lo, hi = getattr(pop, name)
        d = getattr(a, name) - getattr(b, name)
        total += (d / (hi - lo)) ** 2 if hi > lo else (0.0 if d == 0 else math.inf)
    return math.sqrt(total)


def nearest_held_out(style: DriverStyle, pop: PopulationConfig = LEGACY) -> Tuple[str, float]:
    """(the held-out style family nearest to ``style``, its style_distance)."""
    return min(((f, style_distance(style, s, pop)) for f, s in HELD_OUT_STYLE.items()), key=lambda fd: fd[1])


def _draw(rng: np.random.Generator, pop: PopulationConfig) -> DriverStyle:
    u = rng.uniform
    pulse = u() < pop.p_pulse
    pauses = u() < pop.p_pauses
    arrival = u() < pop.p_arrival
    return DriverStyle("population", steering="pulse" if pulse else "continuous",
                       pulse_period=float(u(*pop.pulse_period)), w_pulse=float(u(*pop.w_pulse)),
                       delay=float(u(*pop.delay)), speed=float(u(*pop.speed)),
                       pause_rate=float(u(*pop.pause_rate)) if pauses else 0.0,
                       pause_length=float(u(*pop.pause_length)), label_lag=float(u(*pop.label_lag)),
                       arrival_ended=bool(arrival), dwell=float(u(*pop.dwell)))


def sample_style(rng: np.random.Generator, pop: PopulationConfig = LEGACY) -> DriverStyle:
    """One style of the training population ``pop``; a draw closer than pop.exclusion to a held-out style is drawn
    again (LEGACY draws exactly as the shipped model's population did)."""
    for _ in range(1000):
        style = _draw(rng, pop)
        if pop.exclusion <= 0 or nearest_held_out(style, pop)[1] >= pop.exclusion:
            return style
    raise ValueError(f"population.exclusion {pop.exclusion} leaves almost nothing of the population's ranges")


def style_case(family: str, rng: np.random.Generator, i: int, duration: float, kinds,
               params: Optional[DriverParams] = None, population: Optional[PopulationConfig] = None):
    """Episode i of a style family: a base scene (kind by the schedule of ``kinds``) in the family's style
    (population: drawn from ``population``, default LEGACY)."""
    from .data_families import BASE_RADIUS, _kind_case, _schedule

    pop = population if population is not None else LEGACY
    style = sample_style(rng, pop) if family == "population" else HELD_OUT_STYLE[family]
    base = params if params is not None else DriverParams()
    noise = rng.uniform(*pop.noise) if family == "population" else 1.0
    base = replace(base, noise_v=base.noise_v * noise, noise_w=base.noise_w * noise)
    sched = _schedule(kinds)
    return _kind_case(rng, sched[i % len(sched)], i, family, duration, base, BASE_RADIUS, style=style)


def outside_ranges(style: DriverStyle, pop: PopulationConfig = LEGACY) -> List[str]:
    """The parameters of ``style`` (those of its habits) that lie outside the population's ranges."""
    return [n for n in habit_parameters(style) if not getattr(pop, n)[0] <= getattr(style, n) <= getattr(pop, n)[1]]
