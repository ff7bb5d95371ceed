"""The scripted pad driven in a driver style (mbcbf.sim.scripted_pad.StyledPad; nodes/scripted_joy's ``style``), so
that collect.launch records bags of a held-out style; the plan files that do it hold the held-out styles."""
import os

import numpy as np
import pytest

from mbcbf import Obstacle
from mbcbf.config import REPO_ROOT, load_yaml
from mbcbf.intention.training.styles import HELD_OUT_STYLE
from mbcbf.plant import unicycle_step
from mbcbf.sim.config import DriverParams
from mbcbf.sim.driver_styles import DriverStyle
from mbcbf.sim.scripted_pad import ScriptedPad, StyledPad, legs_from, make_pad, scripted_joy_config, style_from

CONE = Obstacle(3.0, -3.0, radius=0.6)  # off the legs: no filter drives here
QUIET = DriverParams(noise_v=0.0, noise_w=0.0)
LEGS = legs_from([{"intention": "go-to-goal", "goal": [6.0, 1.0], "duration": 4.0},
                  {"intention": "back-away", "goal": [-2.0, 0.0], "duration": 3.0}])
DT = 0.02


def _drive(pad, seconds=7.0):
    """Drive the pad on an ideal unicycle at 50 Hz: times, commands (N, 2) and the label pressed (None: none)."""
    state, out = np.zeros(3), []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        u, label = pad.step(t, state)
        out.append((t, np.asarray(u, float), label))
        state = unicycle_step(state, np.asarray(u, float), DT)
    return np.array([o[0] for o in out]), np.array([o[1] for o in out]), [o[2] for o in out]


def _presses(t, labels):
    """(start time, label) of each press."""
    return [(float(t[i]), labels[i]) for i in range(len(labels))
            if labels[i] is not None and (i == 0 or labels[i - 1] != labels[i])]


def test_a_late_presser_presses_label_lag_after_the_leg_began():
    style = DriverStyle("late", label_lag=0.5)
    t, u, labels = _drive(StyledPad(LEGS, [CONE], QUIET, style, press_time=0.3))
    assert _presses(t, labels) == [(0.0, 0), (pytest.approx(4.5), 2)]  # the first press: the label at the start
    t0, u0, labels0 = _drive(ScriptedPad(LEGS, [CONE], QUIET, press_time=0.3))
    assert _presses(t0, labels0) == [(0.0, 0), (pytest.approx(4.0), 2)]
    np.testing.assert_allclose(u, u0)  # a late press changes no motion


def test_an_early_presser_moves_label_lag_after_the_press():
    style = DriverStyle("early", label_lag=-0.5)
    t, u, labels = _drive(StyledPad(LEGS, [CONE], QUIET, style))
    assert _presses(t, labels)[1] == (pytest.approx(4.0), 2)
    assert np.all(u[t < 0.5] == 0.0) and np.any(u[(t > 0.5) & (t < 1.0), 0] > 0)  # the motion follows the press
    assert np.all(u[(t >= 4.0) & (t < 4.5), 0] >= 0.0) and np.any(u[(t > 4.6) & (t < 5.5), 0] < 0.0)


def test_pulse_steering_taps_and_pauses_stop_the_command():
    tapper = DriverStyle("tap", steering="pulse", pulse_period=0.5, w_pulse=1.5)
    _, u, _ = _drive(StyledPad(LEGS, [CONE], QUIET, tapper))
    w = np.abs(u[:, 1])
    assert np.all((w == 0.0) | (w >= 1.5 - 1e-9)) and np.any(w >= 1.5 - 1e-9)  # taps of at least w_pulse, or none
    _, u0, _ = _drive(ScriptedPad(LEGS, [CONE], QUIET))
    assert np.any((np.abs(u0[:, 1]) > 1e-3) & (np.abs(u0[:, 1]) < 1.4))  # the continuous driver steers in between
    pauser = DriverStyle("pause", pause_rate=1.0, pause_length=0.5)
    t, u, _ = _drive(StyledPad(LEGS, [CONE], QUIET, pauser, seed=3))
    stopped = np.all(u == 0.0, axis=1) & (t > 0.5)
    assert stopped.sum() * DT > 0.5  # the deadman let go at least once for its pause length


def test_the_style_sets_reaction_and_speed_and_is_seeded():
    style = DriverStyle("slow", delay=0.5, speed=0.5)
    pad = StyledPad(LEGS, [CONE], QUIET, style)
    assert pad.pad.params.delay == 0.5 and pad.pad.params.speed == 0.5
    a, b = _drive(StyledPad(LEGS, [CONE], DriverParams(), style, seed=4)), \
        _drive(StyledPad(LEGS, [CONE], DriverParams(), style, seed=4))
    np.testing.assert_array_equal(a[1], b[1])


def test_node_params_take_a_style_and_refuse_a_bad_one():
    legs = [{"intention": "go-to-goal", "goal": [6.0, 1.0], "duration": 4.0}]
    c = scripted_joy_config({"legs": legs, "style": {"name": "t", "steering": "pulse"}})
    assert isinstance(make_pad(legs_from(c.legs), [CONE], QUIET, style_from(c.style)), StyledPad)
    assert isinstance(make_pad(legs_from(c.legs), [CONE], QUIET, style_from(None)), ScriptedPad)
    with pytest.raises(ValueError, match="style keys"):
        scripted_joy_config({"legs": legs, "style": {"steerin": "pulse"}})
    with pytest.raises(ValueError, match="DriverStyle.steering"):
        scripted_joy_config({"legs": legs, "style": {"steering": "jerky"}})
    with pytest.raises(ValueError, match="arrival_ended"):
        StyledPad(legs_from(legs), [CONE], QUIET, HELD_OUT_STYLE["style-brisk"])


@pytest.mark.parametrize("plan, family", [("collect_style_tapper.yaml", "style-tapper"),
                                          ("collect_style_hesitant.yaml", "style-hesitant")])
def test_the_collect_plans_hold_the_held_out_styles(plan, family):
    doc = load_yaml(os.path.join(REPO_ROOT, "config", plan))
    assert style_from(doc["style"]) == HELD_OUT_STYLE[family]
    c = scripted_joy_config(doc)
    assert len(legs_from(c.legs)) == 6
