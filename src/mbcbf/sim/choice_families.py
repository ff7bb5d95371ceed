"""Scenario families where the choice of backup changes what the driver gets (issue 22, item 2).

Registered into ``mbcbf.sim.families.FAMILIES`` (a separate block at the end of that module), with the
same seeding rule.  In each, one backup's set pulls the robot somewhere the driver does not want to go,
so a selector that asks for the driver's backup should serve it better than least intervention, which
picks the smallest |u - u_des| of the moment:

=================  ====================================================================================
family             what the driver does, and what the wrong backup does (n = 4, seed 0, `mbcbf eval`)
=================  ====================================================================================
stop-fast          drives at 1 m/s straight at a cone and brakes late (k_stop 2.0) to stop ``margin``
                   (0.3-0.5 m) in front of it (label k_b1).  The goal is that stop point (tolerance
                   0.15 m), so reaching it means stopping where the driver wanted.  Turn-away (k_b0)
                   swerves the robot off its line to keep a way round open: k_b0 alone reaches 0 %
                   (k_b1, k_b2: 100 %)
stop-angled        the same at 0.8 m/s with the cone 0.3-0.7 m off the start's heading line, so the
                   driver turns into its stop point as it brakes; k_b0 alone reaches 25 %
stop-then-pass     stops in front of a cone (k_b1) 2.5-3.5 m ahead, then after 4-5 s passes it left or
                   right to a goal behind it (k_b0): the right backup changes mid-run.  k_b0 alone
                   reaches 50 %, k_b1 0 %, k_b2 25 % (blocked 37-69 % of the run)
back-away-fast     reverses at 1 m/s (label k_b2) from a cone 0.2-0.4 m ahead to a goal 2.5-3.5 m
                   behind; k_b0 intervenes (integrated 0.43 s vs 0), the others do not: a weak case
=================  ====================================================================================

Tried and dropped because no backup changed anything there (every selector and single backup gave the
same run): reversing from a cone 0.1-0.3 m ahead to a goal behind and to the side, and the same with the
goal on the cone's side so that the front swings toward it.  In this plant (a unicycle without
acceleration limits) stopping and reversing away are free, so no backup's set pulls a reversing driver.

The stop families end after ``STOP_DURATION`` s at most (a stopped driver has nothing left to do).
"""
from typing import Callable, Dict

import numpy as np

from .. import Obstacle
from .scenarios import Scenario

STOP_DURATION = 12.0  # [s]
STOP_TOLERANCE = 0.15  # the stop point counts as reached within this [m]


def _stop_scenario(rng, duration, name, speed, k_stop, offset):
    u = rng.uniform
    d, r = u(3.0, 4.5), u(0.5, 0.8)
    margin = float(u(0.3, 0.5))
    side = 1.0 if rng.random() < 0.5 else -1.0
    cone = Obstacle(d, side * u(*offset), radius=r)
    p_o = np.array([cone.x, cone.y])
    stop = p_o - p_o / np.linalg.norm(p_o) * (r + margin)  # the driver's stop point (ScriptedDriver.stop_point)
    driver = {"intention": "stop-near", "speed": speed, "k_stop": k_stop, "margin": margin}
    return Scenario(start=(0.0, 0.0, u(-0.05, 0.05)), obstacles=[cone], goal=(float(stop[0]), float(stop[1])),
                    tolerance=STOP_TOLERANCE, duration=min(duration, STOP_DURATION), name=name, driver=driver)


def stop_fast(rng, duration):
    return _stop_scenario(rng, duration, "stop-fast", 1.0, 2.0, (0.0, 0.15))


def stop_angled(rng, duration):
    return _stop_scenario(rng, duration, "stop-angled", 0.8, 1.5, (0.3, 0.7))


def back_away_fast(rng, duration):
    u = rng.uniform
    r, gap = u(0.5, 0.8), u(0.2, 0.4)
    cone = Obstacle(r + gap, u(-0.2, 0.2), radius=r)
    goal = (-u(2.5, 3.5), u(-0.5, 0.5))
    return Scenario(start=(0.0, 0.0, u(-0.1, 0.1)), obstacles=[cone], goal=goal, duration=duration,
                    name="back-away-fast", driver={"intention": "back-away", "speed": 1.0})


def stop_then_pass(rng, duration):
    u = rng.uniform
    d, r = u(2.5, 3.5), u(0.5, 0.8)
    then = "pass-left" if rng.random() < 0.5 else "pass-right"
    cone = Obstacle(d, u(-0.1, 0.1), radius=r)
    goal = (2.0 * d + u(-0.5, 0.5), u(-0.5, 0.5))
    driver = {"intention": "change-mind", "first": "stop-near", "then": then, "at": float(u(4.0, 5.0))}
    return Scenario(start=(0.0, 0.0, u(-0.05, 0.05)), obstacles=[cone], goal=goal, duration=duration,
                    name="stop-then-pass", driver=driver)


CHOICE_FAMILIES: Dict[str, Callable[[np.random.Generator, float], Scenario]] = {
    "stop-fast": stop_fast,
    "stop-angled": stop_angled,
    "back-away-fast": back_away_fast,
    "stop-then-pass": stop_then_pass,
}
STOP_FAMILIES = ("stop-fast", "stop-angled")  # the driver means to stop: its stop is not "blocked"

__all__ = ["CHOICE_FAMILIES", "STOP_FAMILIES", "STOP_DURATION", "STOP_TOLERANCE"]
