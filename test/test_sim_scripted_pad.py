"""The scripted pad driver behind nodes/scripted_joy (mbcbf.sim.scripted_pad), without a master."""
import pytest

from mbcbf import Obstacle
from mbcbf.sim.config import DriverParams
from mbcbf.sim.scripted_pad import Leg, PadLayout, ScriptedPad, layout_from, legs_from

CONE = Obstacle(3.0, 0.0, radius=0.6)


def test_pad_layout_round_trips_through_the_teleop():
    from mbcbf.ground.teleop import TeleopConfig, TeleopJoy

    p = {"axis_linear": {"x": 1}, "scale_linear": {"x": 1.0}, "axis_angular": {"yaw": 0},
         "scale_angular": {"yaw": 1.5}, "enable_button": 4, "label_buttons": [2, 3, 1]}
    layout = layout_from(p)
    teleop = TeleopJoy(TeleopConfig.from_params({k: v for k, v in p.items() if k != "label_buttons"}))
    axes, buttons = layout.joy([0.6, -0.9], label=2)
    (lin, ang) = teleop.step(axes, buttons)
    assert lin[0] == pytest.approx(0.6) and ang[2] == pytest.approx(-0.9)
    assert buttons[1] == 1 and sum(buttons) == 2  # the label's button and the deadman
    assert layout.joy([5.0, 0.0], None)[0][1] == 1.0  # sticks saturate


def test_scripted_pad_legs_and_labels():
    legs = legs_from([{"intention": "go-to-goal", "goal": [6, 0.3], "duration": 2.0},
                      {"intention": "back-away", "goal": [-2, 0], "duration": 1.0}])
    assert legs[1] == Leg("back-away", (-2.0, 0.0), 1.0) and legs[1].label == 2
    pad = ScriptedPad(legs, [CONE], DriverParams(noise_v=0.0, noise_w=0.0), press_time=0.3)
    u, label = pad.step(0.0, [0.0, 0.0, 0.0])
    assert label == 0 and u[0] >= 0.0
    assert pad.step(0.5, [0.1, 0.0, 0.0])[1] is None
    u, label = pad.step(2.0, [1.0, 0.0, 0.0])
    assert label == 2 and pad.index == 1
    assert pad.step(3.0, [1.0, 0.0, 0.0])[1] == 0  # looped back to the first leg
    with pytest.raises(ValueError, match="legs\\[0\\]"):
        legs_from([{"intention": "fly", "goal": [0, 0], "duration": 1.0}])
    with pytest.raises(ValueError):
        layout_from({"axis_linear": 9})
    assert PadLayout().label_buttons == (2, 3, 1)
