"""The command-history features (mbcbf.intention.commands, ``features.commands: history``): the filters against
the ODE they discretise, what they keep through a deadman pause and a pulse train, the slots of gamma_t they
fill on every path (FeatureStream, episode_from_steps), the mirror, and bad input."""
import math

import numpy as np
import pytest

from mbcbf.intention.commands import SLOTS, CommandHistory
from mbcbf.intention.config import DatasetConfig, FeatureConfig
from mbcbf.intention.features import MIRROR_SIGN, features, mirror
from mbcbf.intention.runtime import FeatureStream
from mbcbf.intention.training.dataset import episode_from_steps
from mbcbf.obstacles import Obstacle

HIST = FeatureConfig(frame="robot", obstacle_point="edge", commands="history", w_tau=1.0, v_tau=2.0)


def _euler(ts, us, tau, n_sub=2000):
    """dy/dt = (u_k - y) / tau over (t_{k-1}, t_k] with u_k held (the step's command), fine explicit Euler."""
    y = us[0]
    out = [y]
    for k in range(1, len(ts)):
        h = (ts[k] - ts[k - 1]) / n_sub
        for _ in range(n_sub):
            y += h * (us[k] - y) / tau
        out.append(y)
    return np.array(out)


def test_low_pass_matches_the_ode_on_an_uneven_grid():
    rng = np.random.default_rng(3)
    ts = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.15, 60)])  # a jittered 10 Hz grid
    us = np.c_[rng.uniform(-1, 1, len(ts)), rng.uniform(-1.5, 1.5, len(ts))]
    h = CommandHistory(w_tau=0.7, v_tau=1.9)
    got = np.array([h.update(t, u) for t, u in zip(ts, us)])
    np.testing.assert_allclose(got[:, 1], _euler(ts, us[:, 1], 0.7), atol=2e-4)
    np.testing.assert_allclose(got[:, 2], _euler(ts, us[:, 0], 1.9), atol=2e-4)


def test_v_hold_keeps_the_speed_let_go_at_through_a_deadman_pause():
    h = CommandHistory(1.0, 2.0)
    t = np.arange(0.0, 6.0, 0.1)
    v = np.where(t < 2.0, 0.7, np.where(t < 3.0, 0.0, 0.4))  # drive, a 1 s pause (zero), drive slower
    v[(t > 4.95) & (t < 5.45)] = 0.0  # a second pause
    held = np.array([h.update(s, (a, 0.0))[0] for s, a in zip(t, v)])
    last_nonzero = np.array([v[:k + 1][v[:k + 1] != 0][-1] for k in range(len(v))])
    np.testing.assert_array_equal(held, last_nonzero)
    stop = CommandHistory(1.0, 2.0)
    ramp = [max(0.6 - 0.1 * k, 0.0) for k in range(10)]  # slows down to a stop, then hands off the stick
    assert [stop.update(0.1 * k, (a, 0.0))[0] for k, a in enumerate(ramp)][-1] == pytest.approx(0.1)
    assert CommandHistory(1.0, 2.0).update(0.0, (0.0, 0.0))[0] == 0.0  # none yet


def test_pulse_and_continuous_steering_give_the_same_low_passed_turn():
    """Taps of +-1.5 rad/s for the share 0.4 of each 0.5 s (the held-out tapper's) against 0.6 rad/s held: after
    5 time constants w_low agrees within the ripple of a first-order filter under that pulse train."""
    tau, period, duty, w_pulse = 1.0, 0.5, 0.4, 1.5
    t = np.arange(0.0, 8.0, 0.02)
    pulse = np.where((t / period) % 1.0 < duty, w_pulse, 0.0)
    hp, hc = CommandHistory(tau, 2.0), CommandHistory(tau, 2.0)
    wp = np.array([hp.update(s, (0.5, w))[1] for s, w in zip(t, pulse)])
    wc = np.array([hc.update(s, (0.5, duty * w_pulse))[1] for s in t])
    late = t > 5 * tau
    # peak-to-peak ripple of a first-order filter under a square wave: amplitude * (1 - a)(1 - b) / (1 - ab)
    a, b = math.exp(-duty * period / tau), math.exp(-(1 - duty) * period / tau)
    ripple = w_pulse * (1 - a) * (1 - b) / (1 - a * b)
    assert np.max(np.abs(wp[late] - wc[late])) <= ripple + 0.02
    assert np.max(np.abs(pulse[late] - wc[late])) > 5 * ripple  # the raw command does not agree


def test_stream_fills_the_slots_on_the_feature_grid_and_resets():
    s = FeatureStream(HIST, rate=10.0)
    ref = CommandHistory(HIST.w_tau, HIST.v_tau)
    s.obstacles(0.0, [Obstacle(3.0, 0.5, radius=0.6)])
    rows = []
    for k in range(150):  # 50 Hz odometry, 10 Hz features: only the grid steps update the filters
        t = 0.02 * k
        u = (0.6 if k % 40 < 30 else 0.0, 0.8 * math.sin(0.3 * k))
        s.command(t, u)
        g = s.odometry(t, [0.01 * k, 0.0, 0.2, 0.0], [0.6, 0.1, 0.05, 0.0])
        if g is not None:
            rows.append(np.r_[g[[SLOTS["v_hold"], SLOTS["w_low"], SLOTS["v_low"]]], ref.update(t, u)])
            expected = features([0.01 * k, 0.0, 0.2, 0.0], [0.6, 0.1, 0.05, 0.0], u, s.obstacles_at(t), HIST,
                                rows[-1][3:])
            np.testing.assert_array_equal(g, expected)
    rows = np.array(rows)
    assert len(rows) == 30
    np.testing.assert_array_equal(rows[:, :3], rows[:, 3:])
    s.reset()
    s.command(10.0, (0.3, 0.2))
    s.obstacles(10.0, [])
    g = s.odometry(10.0, [0, 0, 0, 0], [0, 0, 0, 0])
    assert g[[2, 5, 6]].tolist() == [0.3, 0.2, 0.3]  # started again at its own command


def test_none_leaves_the_measured_slots_and_history_overwrites_them():
    pose, vel, u, obs = [1.0, 2.0, 0.4, 0.3], [0.5, 0.2, 0.1, 0.2], [0.5, 0.2], [Obstacle(3.0, 2.5, radius=0.6)]
    plain = features(pose, vel, u, obs, FeatureConfig(frame="robot", obstacle_point="edge"))
    hist = features(pose, vel, u, obs, HIST, (0.7, -0.3, 0.45))
    assert hist[[2, 5, 6]].tolist() == [0.7, -0.3, 0.45]
    np.testing.assert_array_equal(np.delete(hist, [2, 5, 6]), np.delete(plain, [2, 5, 6]))
    assert plain[5] != 0.0 and plain[6] == 0.1  # the lateral and vertical speeds, as measured
    with pytest.raises(ValueError, match="command history"):
        features(pose, vel, u, obs, HIST)


def test_mirror_of_the_history_is_the_history_of_the_mirrored_commands():
    rng = np.random.default_rng(5)
    us = np.c_[rng.uniform(-1, 1, 40), rng.uniform(-1.5, 1.5, 40)]
    a, b = CommandHistory(1.0, 2.0), CommandHistory(1.0, 2.0)
    for k, u in enumerate(us):
        ga = features([0, 0, 0, 0], [u[0], 0, 0, u[1]], u, [], HIST, a.update(0.1 * k, u))
        gb = features([0, 0, 0, 0], [u[0], 0, 0, -u[1]], [u[0], -u[1]], [], HIST, b.update(0.1 * k, (u[0], -u[1])))
        np.testing.assert_allclose(gb, mirror(ga), atol=1e-12)
    assert MIRROR_SIGN[SLOTS["w_low"]] == -1 and MIRROR_SIGN[SLOTS["v_hold"]] == MIRROR_SIGN[SLOTS["v_low"]] == 1


def test_episode_from_steps_runs_the_history_on_its_grid():
    t = np.arange(0.0, 3.0, 0.02)
    u = np.c_[np.where(t < 1.5, 0.6, 0.0), np.where(t < 1.5, 0.5 * np.sign(np.sin(8 * t)), 0.0)]
    pose = np.c_[0.6 * t, np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)]
    vel = np.c_[u[:, 0], np.zeros_like(t), np.zeros_like(t), u[:, 1]]
    ep = episode_from_steps("e", t, pose, vel, u, [], np.zeros(len(t), int), DatasetConfig(rate=10.0), HIST)
    ref = CommandHistory(1.0, 2.0)
    idx = np.searchsorted(t, ep.t + 1e-9, side="right") - 1
    expected = np.array([ref.update(s, u[i]) for s, i in zip(ep.t, idx)])
    np.testing.assert_allclose(ep.gamma[:, [2, 5, 6]], expected, atol=1e-12)
    assert ep.gamma[-1, 2] == pytest.approx(0.6)  # let go at 1.5 s: v_hold keeps 0.6


@pytest.mark.parametrize("kw, match", [({"commands": "all"}, "commands"), ({"w_tau": 0.0}, "w_tau"),
                                       ({"v_tau": math.inf}, "v_tau")])
def test_bad_settings(kw, match):
    with pytest.raises(ValueError, match=match):
        FeatureConfig(**kw)


def test_bad_history_input():
    h = CommandHistory(1.0, 2.0)
    h.update(1.0, (0.1, 0.0))
    with pytest.raises(ValueError, match="went back"):
        h.update(0.5, (0.1, 0.0))
    with pytest.raises(ValueError, match="finite"):
        h.update(2.0, (math.nan, 0.0))
    with pytest.raises(ValueError, match="w_tau"):
        CommandHistory(-1.0, 2.0)
