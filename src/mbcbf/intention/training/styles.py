"""Driver-style families (issue 22): a population of driver styles to train on, and styles held out.

Each family draws the scenes of ``base`` (the same kinds and geometry ranges, mbcbf.intention.training
.data_families) and drives them in a style (mbcbf.sim.driver_styles.DriverStyle):

==============  ===================================================================================  ========
family          style                                                                                in training
==============  ===================================================================================  ========
population      drawn per episode: steering pulse (p 0.3; period 0.3-0.6 s, w_pulse 0.8-1.2 rad/s) or  yes (for
                continuous; reaction time 0.1-0.4 s; speed 0.6-0.9 m/s; deadman pauses (p 0.4; 0.03-  a model
                0.1 per s, 0.3-0.8 s each); label press -0.3..+0.3 s from the motion; plan legs ended  trained
                by arrival (p 0.3, dwell 0.5-1.5 s)                                                   on it)
style-tapper    pulse steering, period 0.5 s at 1.5 rad/s; reaction 0.45 s; 0.8 m/s; presses 0.5 s    no
                late
style-hesitant  continuous; reaction 0.5 s; 0.5 m/s; a 1 s deadman pause every ~5 s; presses 0.5 s    no
                early (the motion follows the press)
style-brisk     continuous; reaction 0.1 s; 1.0 m/s; plan legs end 0.5 s after arrival; on-time       no
==============  ===================================================================================  ========

The held-out styles lie outside the population's ranges: tapper in tap rate, reaction time and press timing;
hesitant in reaction time, speed, pause rate and length and press timing; brisk in speed (with the shortest
dwell and arrival-ended legs) -- test_intent_styles checks it.  Every style steers with DriverParams' gain
(k_heading 2.5; DriverStyle.k_heading can change it): a population that also drew it in 1.5-4.0, so that some
of its drivers weave as the hesitant one does (gain x reaction time up to 1.6 against 1.25), scored worse on the
held-out styles and families (docs/intention.md, "Steering gain"), so the population does not draw it.
The labels are the presses (as on a bag): a late presser's label changes after its motion did.
"""
from dataclasses import replace
from typing import Optional

import numpy as np

from ...sim.config import DriverParams
from ...sim.driver_styles import DriverStyle

HELD_OUT_STYLE = {
    "style-tapper": DriverStyle("tapper", steering="pulse", pulse_period=0.5, w_pulse=1.5, delay=0.45, speed=0.8,
                                label_lag=0.5),
    "style-hesitant": DriverStyle("hesitant", delay=0.5, speed=0.5, pause_rate=0.2, pause_length=1.0,
                                  label_lag=-0.5),
    "style-brisk": DriverStyle("brisk", delay=0.1, speed=1.0, arrival_ended=True, dwell=0.5),
}


def sample_style(rng: np.random.Generator) -> DriverStyle:
    """One style of the training population (the ranges in the module docstring)."""
    u = rng.uniform
    pulse = u() < 0.3
    pauses = u() < 0.4
    arrival = u() < 0.3
    return DriverStyle("population", steering="pulse" if pulse else "continuous",
                       pulse_period=float(u(0.3, 0.6)), w_pulse=float(u(0.8, 1.2)), delay=float(u(0.1, 0.4)),
                       speed=float(u(0.6, 0.9)), pause_rate=float(u(0.03, 0.1)) if pauses else 0.0,
                       pause_length=float(u(0.3, 0.8)), label_lag=float(u(-0.3, 0.3)), arrival_ended=bool(arrival),
                       dwell=float(u(0.5, 1.5)))


def style_case(family: str, rng: np.random.Generator, i: int, duration: float, kinds,
               params: Optional[DriverParams] = None):
    """Episode i of a style family: a base scene (kind by the schedule of ``kinds``) in the family's style."""
    from .data_families import BASE_RADIUS, _kind_case, _schedule

    style = sample_style(rng) if family == "population" else HELD_OUT_STYLE[family]
    base = params if params is not None else DriverParams()
    noise = rng.uniform(0.5, 1.5) if family == "population" else 1.0
    base = replace(base, noise_v=base.noise_v * noise, noise_w=base.noise_w * noise)
    sched = _schedule(kinds)
    return _kind_case(rng, sched[i % len(sched)], i, family, duration, base, BASE_RADIUS, style=style)
