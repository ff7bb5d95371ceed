"""Fallback 4 with an obstacle that contains the robot (issue 11, item 1).

A perception ghost or a radius typo can give an obstacle that contains the robot.  No C_E then
holds x, and leaving that obstacle must never drive the robot into another one: closed loop, the
true h to the real obstacles stays >= 0 (before the fix the robot drove at v_max through the cone).
"""
import math

import numpy as np
import pytest

from mbcbf import Obstacle, barrier
from mbcbf.plant import unicycle_step
from mbcbf.reasons import Fallback

DT = 0.02


def closed_loop(filt, x0, u_des, real, ghost, steps):
    x, worst, fallbacks = np.array(x0, dtype=float), math.inf, set()
    for _ in range(steps):
        res = filt.filter(x, u_des, real + [ghost], 0)
        fallbacks.add(res.fallback)
        assert np.all(np.abs(res.u) <= filt.u_max + 1e-9)
        x = unicycle_step(x, res.u, DT)
        worst = min(worst, barrier(x, real))
    return worst, fallbacks


@pytest.mark.parametrize("radius, centre", [(40.0, (-35.0, 0.0)), (40.0, (-20.0, 0.0)), (60.0, (0.0, -55.0)),
                                            (40.0, (-30.0, 5.0))])
def test_a_containing_obstacle_never_drives_the_robot_into_the_cone(filt, radius, centre):
    cone = [Obstacle(3.0, 0.0, radius=0.6)]
    ghost = Obstacle(*centre, radius=radius)
    assert barrier([0.0, 0.0], [ghost]) < 0  # the robot is inside the ghost
    worst, fallbacks = closed_loop(filt, [0.0, 0.0, 0.0], [1.0, 0.0], cone, ghost, 300)
    assert Fallback.BEST_FLOW in fallbacks
    assert worst >= 0.0


def test_random_containing_obstacles_and_cones(filt, rng):
    for _ in range(6):
        heading = rng.uniform(-math.pi, math.pi)
        cones = [Obstacle(*(2.2 * np.array([math.cos(a), math.sin(a)])), radius=0.6)
                 for a in heading + rng.uniform(-0.5, 0.5, size=2)]  # ahead of the robot, 1.0-1.6 m clear
        if barrier([0.0, 0.0], cones) < 0.3:
            continue
        r = rng.uniform(10.0, 60.0)
        a = rng.uniform(-math.pi, math.pi)
        ghost = Obstacle(r * rng.uniform(0.2, 0.95) * math.cos(a), r * rng.uniform(0.2, 0.95) * math.sin(a), radius=r)
        assert barrier([0.0, 0.0], [ghost]) < 0
        worst, _ = closed_loop(filt, [0.0, 0.0, heading], [1.0, rng.uniform(-0.5, 0.5)], cones, ghost, 200)
        assert worst >= 0.0


def test_inside_only_one_obstacle_keeps_the_largest_min_h(filt):
    """With no obstacle outside the robot to protect, the rule is the old one: max min h."""
    cone = [Obstacle(3.0, 0.0, radius=0.6)]
    res = filt.filter([2.8, 0.1, 0.5], [1.0, 0.0], cone, 1)
    assert res.fallback is Fallback.BEST_FLOW
    assert res.backup == int(np.argmax([d.min_h for d in res.backups]))
