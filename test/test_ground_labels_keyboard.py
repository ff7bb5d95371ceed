"""Label buttons (rising edges, least-intervention button) and the keyboard bindings."""
import pytest

from mbcbf.ground.keyboard import KeyTeleop
from mbcbf.ground.labels import LEAST_INTERVENTION, LabelButtons


def pressed(*idx):
    b = [0] * 11
    for i in idx:
        b[i] = 1
    return b


def test_label_on_press_only():
    labels = LabelButtons([2, 3, 1], least_intervention_button=0)
    assert labels.step(pressed()) is None
    assert labels.step(pressed(3)) == 1          # Y -> k_b1
    assert labels.step(pressed(3)) is None       # held: no repeat
    assert labels.step(pressed(3, 2)) == 0       # X newly pressed -> k_b0
    assert labels.step(pressed()) is None
    assert labels.step(pressed(1)) == 2
    assert labels.step(pressed(0)) == LEAST_INTERVENTION
    assert labels.step([1]) is None              # shorter Joy: missing buttons are released


@pytest.mark.parametrize("buttons, li", [([2, 2, 1], -1), ([2, -1, 1], -1), ([], -1), ([2, 3, 1], 3)])
def test_bad_label_buttons(buttons, li):
    with pytest.raises(ValueError, match="label buttons"):
        LabelButtons(buttons, li)


def test_keyboard_bindings_speeds_and_timeout():
    keys = KeyTeleop(speed=0.5, turn=1.0, speed_limit=1.0, turn_limit=1.5)
    assert keys.press("i").command == (0.5, 0.0)
    assert keys.press("u").command == (0.5, 1.0)
    assert keys.press(",").command == (-0.5, 0.0)
    assert keys.press("m").command == (-0.5, -1.0)    # teleop_twist_keyboard's reversing convention
    assert keys.press("k").command == (0.0, 0.0)
    keys.press("l")
    assert keys.press("q").command == pytest.approx((0.0, -1.1))
    for _ in range(20):
        keys.press("w")
    assert keys.speed == 1.0 and keys.turn == pytest.approx(1.1)   # capped at speed_limit
    assert keys.press("1").label == 1 and keys.command == pytest.approx((0.0, -1.1))  # labels keep the command
    assert keys.timeout() == (0.0, 0.0)
    with pytest.raises(ValueError):
        KeyTeleop(speed=0.0)
