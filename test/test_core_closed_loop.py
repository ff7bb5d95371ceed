"""Closed loop at 50 Hz with a zero-order hold: h >= -1e-3 m against adversarial drivers.

The exact unicycle is integrated in closed form on 10 sub-steps per control period, and h is
checked at every sub-step with the obstacles moving on.
"""
import math

import numpy as np

from mbcbf import LEAST_INTERVENTION, Obstacle, Supervisor, barrier
from mbcbf.reasons import Fallback

RATE, SUB, DURATION = 50.0, 10, 4.0


def unicycle_exact(x, u, dt):
    v, w = u
    th = x[2]
    if abs(w) < 1e-9:
        return np.array([x[0] + v * dt * math.cos(th), x[1] + v * dt * math.sin(th), th])
    return np.array([x[0] + v / w * (math.sin(th + w * dt) - math.sin(th)),
                     x[1] - v / w * (math.cos(th + w * dt) - math.cos(th)), th + w * dt])


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def make_driver(kind, rng):
    state = {"u": rng.uniform(-1, 1, size=2)}

    def driver(x, obs):
        o = min(obs, key=lambda o: barrier(x, [o]))
        bearing = math.atan2(o.y - x[1], o.x - x[0])
        if kind == "straight":  # straight at the cone, full speed
            return np.array([1.0, 3.0 * wrap(bearing - x[2])])
        if kind == "reverse":  # back into it
            return np.array([-1.0, 3.0 * wrap(bearing + math.pi - x[2])])
        state["u"] = np.clip(state["u"] + rng.normal(0, 0.3, size=2), -1.5, 1.5)  # random, beyond the bounds
        return state["u"] * [1.0, 1.5]

    return driver


def random_scene(rng):
    obs = []
    for _ in range(int(rng.integers(1, 3))):
        moving = rng.random() < 0.5
        speed, heading = (rng.uniform(0.05, 0.3), rng.uniform(-math.pi, math.pi)) if moving else (0.0, 0.0)
        obs.append(Obstacle(rng.uniform(-2, 2), rng.uniform(-2, 2), speed * math.cos(heading),
                            speed * math.sin(heading), rng.uniform(0.4, 0.8)))
    return obs


def episode(filt, rng):
    obs = random_scene(rng)
    for _ in range(200):  # a start inside some C_E
        r, a = rng.uniform(0.8, 3.5), rng.uniform(-math.pi, math.pi)
        o = obs[0]
        x = np.array([o.x + (o.radius + r) * math.cos(a), o.y + (o.radius + r) * math.sin(a),
                      rng.uniform(-math.pi, math.pi)])
        holders = [i for i in range(3) if barrier(x, obs) > 0.3 and filt.in_backup_set(x, obs, i)]
        if holders:
            break
    else:
        raise AssertionError("no safe start found")
    sup = Supervisor(filt, initial=holders[0])
    driver = make_driver(["straight", "reverse", "random"][int(rng.integers(3))], rng)
    request, min_h, fallbacks = holders[0], math.inf, 0
    for k in range(int(DURATION * RATE)):
        t = k / RATE
        now = [o.at(t) for o in obs]
        if rng.random() < 1.0 / RATE:  # a new request about every second
            request = LEAST_INTERVENTION if rng.random() < 0.2 else int(rng.integers(3))
        res = sup.step(x, driver(x, now), now, request)
        fallbacks += res.fallback is not Fallback.NONE
        assert np.all(np.abs(res.u) <= [1.0 + 1e-9, 1.5 + 1e-9])
        for j in range(1, SUB + 1):
            x = unicycle_exact(x, res.u, 1.0 / (RATE * SUB))
            min_h = min(min_h, barrier(x, obs, t + j / (RATE * SUB)))
    return min_h, fallbacks


def test_500_random_episodes_stay_safe(filt):
    rng = np.random.default_rng(2024)
    worst, total_fallbacks = math.inf, 0
    for n in range(500):
        min_h, fb = episode(filt, rng)
        worst, total_fallbacks = min(worst, min_h), total_fallbacks + fb
        assert min_h >= -1e-3, f"episode {n}: min h = {min_h:.5f}"
    print(f"500 episodes: worst min h = {worst:.5f} m, fallback steps = {total_fallbacks}")
