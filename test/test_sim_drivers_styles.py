"""Driver styles (mbcbf.sim.driver_styles) on hand-made inner drivers whose answers are known."""
import numpy as np
import pytest

from mbcbf.sim.config import DriverParams
from mbcbf.sim.driver_styles import DriverStyle, StyledDriver

DT = 0.02  # the simulator's 50 Hz


class Scripted:
    """An inner driver: command (v1, w1) and label 0 before t_switch, (v2, w2) and label 1 after."""

    def __init__(self, t_switch=2.0, u1=(0.5, 0.3), u2=(-0.5, 0.0)):
        self.t_switch, self.u1, self.u2 = t_switch, u1, u2

    def reset(self, seed=None):
        pass

    def __call__(self, t, state, scenario):
        return self.u1 if t < self.t_switch else self.u2

    def label(self, t):
        return 0 if t < self.t_switch else 1


def _run(driver, seconds):
    out = []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        u = driver(t, np.zeros(3), None)
        out.append((t, u[0], u[1], driver.label(t)))
    return np.array(out)


def test_pulse_steering_taps_with_the_same_mean_turn_rate():
    style = DriverStyle(steering="pulse", pulse_period=0.4, w_pulse=1.0)
    run = _run(StyledDriver(Scripted(t_switch=99.0), style), 4.0)
    w = run[:, 2]
    assert set(np.round(w, 9)) == {0.0, 1.0}  # taps of w_pulse or nothing
    assert w.mean() == pytest.approx(0.3, abs=1e-9)  # duty 0.3 of each 0.4 s cycle (20 steps: 6 on)
    fast = _run(StyledDriver(Scripted(t_switch=99.0, u1=(0.5, 1.4)), style), 1.0)
    assert np.allclose(fast[:, 2], 1.4)  # beyond w_pulse the stick stays over


def test_a_late_press_changes_the_label_after_the_motion():
    run = _run(StyledDriver(Scripted(), DriverStyle(label_lag=0.5)), 4.0)
    t_motion = run[np.argmax(run[:, 1] < 0), 0]
    t_label = run[np.argmax(run[:, 3] == 1), 0]
    assert t_motion == pytest.approx(2.0) and t_label == pytest.approx(2.5)


def test_an_early_press_changes_the_label_before_the_motion():
    run = _run(StyledDriver(Scripted(), DriverStyle(label_lag=-0.5)), 4.0)
    assert run[0, 1] == 0.0  # nothing meant 0.5 s before the start: no command yet
    assert run[np.argmax(run[:, 3] == 1), 0] == pytest.approx(2.0)
    assert run[np.argmax(run[:, 1] < 0), 0] == pytest.approx(2.5)
    assert np.allclose(run[(run[:, 0] >= 0.5) & (run[:, 0] < 2.5), 1:3], [0.5, 0.3])


def test_deadman_pauses_are_seeded_and_take_their_share():
    style = DriverStyle(pause_rate=0.5, pause_length=0.5)
    a = _run(StyledDriver(Scripted(t_switch=1e9), style, seed=1), 400.0)
    b = _run(StyledDriver(Scripted(t_switch=1e9), style, seed=1), 400.0)
    c = _run(StyledDriver(Scripted(t_switch=1e9), style, seed=2), 400.0)
    paused = (a[:, 1] == 0) & (a[:, 2] == 0)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # renewal process: on average 1 / rate between the end of one pause and the next -> share len / (1/rate + len)
    assert paused.mean() == pytest.approx(0.5 / (2.0 + 0.5), abs=0.04)
    runs, n = [], 0
    for z in paused:
        if z:
            n += 1
        elif n:
            runs.append(n * DT)
            n = 0
    runs = np.array(runs)  # each pause lasts pause_length (two back to back read as one longer run)
    assert np.all(runs >= 0.5 - DT - 1e-9) and np.median(runs) == pytest.approx(0.5, abs=DT + 1e-9)
    assert np.all(_run(StyledDriver(Scripted(t_switch=1e9), DriverStyle(), seed=1), 50.0)[:, 1] == 0.5)


def test_style_parameters_and_bad_values():
    p = DriverStyle(delay=0.45, speed=1.0).params(DriverParams(noise_v=0.2))
    assert (p.delay, p.speed, p.noise_v) == (0.45, 1.0, 0.2)
    for bad in ({"steering": "jerky"}, {"delay": -0.1}, {"pulse_period": 0.0}, {"label_lag": float("nan")}):
        with pytest.raises(ValueError, match="DriverStyle"):
            DriverStyle(**bad)


def test_the_styled_driver_passes_the_inner_drivers_attributes():
    from mbcbf.sim.drivers import ScriptedDriver

    inner = ScriptedDriver("stop-near")
    assert StyledDriver(inner, DriverStyle()).intention == "stop-near"
