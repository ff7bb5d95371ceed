"""The pad driver against an SDL virtual Xbox pad: mapping, deadzone, hot-plug and rumble reaching SDL."""
import os

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
pygame = pytest.importorskip("pygame")

from mbcbf.ground.joymap import (  # noqa: E402
    PublishGate,
    apply_deadzone,
    neutral_state,
    stick_axis,
    trigger_axis,
)
from mbcbf.ground.pad import Pad  # noqa: E402
from mbcbf.ground.rumble import TYPE_RUMBLE, RumbleState  # noqa: E402
from mbcbf.ground.virtual_pad import VirtualPad  # noqa: E402

DZ = 0.05


def joy_deadzone_reference(raw: int, deadzone: float) -> float:
    """joy_node.cpp, written out: shift by the unscaled deadzone, scale by -1/(1 - deadzone)/32767, clip."""
    unscaled = 32767.0 * deadzone
    val = raw - unscaled if raw > unscaled else raw + unscaled if raw < -unscaled else 0.0
    return max(-1.0, min(1.0, val * -1.0 / (1.0 - deadzone) / 32767.0))


@pytest.fixture()
def rig():
    pygame.init()
    vpad = VirtualPad()
    vpad.attach()
    pad = Pad(deadzone=DZ)
    yield vpad, pad
    vpad.detach()
    pad.close()
    pygame.quit()


@pytest.mark.parametrize("raw", [-32768, -20000, -1000, 0, 1500, 1700, 16000, 32767])
def test_stick_axis_matches_joy_node(raw):
    assert stick_axis(raw, DZ) == pytest.approx(joy_deadzone_reference(raw, DZ), abs=1e-4)


def test_deadzone_rejects_bad_values():
    with pytest.raises(ValueError, match="deadzone"):
        apply_deadzone(0.5, 1.0)


def test_trigger_and_neutral_conventions():
    assert trigger_axis(0) == 1.0 and trigger_axis(32767) == -1.0
    axes, buttons = neutral_state(8, 11, xbox=True)
    assert axes == [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0] and buttons == [0] * 11


def test_virtual_pad_maps_to_joy_xbox_layout(rig):
    vpad, pad = rig
    assert pad.connected and pad.controller is not None
    axes, buttons = pad.read()
    assert axes == [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0] and buttons == [0] * 11
    vpad.set_axis("lefty", -32768)       # SDL: stick fully up
    vpad.set_axis("leftx", 32767)        # SDL: stick fully right
    vpad.set_axis("righttrigger", 32767)  # fully pressed
    vpad.set_button("leftshoulder", True)
    vpad.set_button("x", True)
    vpad.set_button("dpleft", True)
    axes, buttons = pad.read()
    assert axes[1] == pytest.approx(1.0) and axes[0] == pytest.approx(-1.0)  # up and left positive
    assert axes[5] == pytest.approx(-1.0) and axes[2] == pytest.approx(1.0)
    assert axes[6] == 1.0 and axes[7] == 0.0
    assert [i for i, b in enumerate(buttons) if b] == [2, 4]  # X, LB
    vpad.set_axis("lefty", int(0.03 * 32767))  # inside the deadzone
    assert pad.read()[0][1] == 0.0


def test_unplug_gives_none_and_replug_resumes(rig):
    vpad, pad = rig
    vpad.set_button("a", True)
    assert pad.read()[1][0] == 1
    neutral = pad.neutral
    vpad.detach()
    assert pad.read() is None and not pad.connected
    assert pad.events[-1].startswith("disconnected")
    assert neutral == ([0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11)
    vpad.attach()
    vpad.set_axis("righty", 32767)  # SDL: right stick down
    state = pad.read()
    assert state is not None and pad.events[-1].startswith("connected")
    assert state[0][4] == pytest.approx(-1.0) and state[1][0] == 0


def test_rumble_reaches_sdl(rig):
    vpad, pad = rig
    fb = RumbleState()
    strong, weak = fb.update([(TYPE_RUMBLE, 0, 0.5), (TYPE_RUMBLE, 1, 1.0), (0, 0, 0.9), (TYPE_RUMBLE, 2, 0.7)])
    assert (strong, weak) == (0.5, 1.0)
    assert pad.rumble(strong, weak, 1000)
    assert vpad.rumbles[-1] == (int(0.5 * 0xFFFF), 0xFFFF)  # low frequency = strong motor
    strong, weak = fb.update([(TYPE_RUMBLE, 1, 0.0), (TYPE_RUMBLE, 0, 2.0)])
    assert (strong, weak) == (1.0, 0.0)
    fb.update([(TYPE_RUMBLE, 0, 0.0)])
    assert fb.off and pad.rumble(0.0, 0.0, 1000)
    assert vpad.rumbles[-1] == (0, 0)


def test_publish_gate_autorepeat_and_coalesce():
    gate = PublishGate(autorepeat_rate=10.0, coalesce_interval=0.02)
    assert gate.should_publish(0.0, "a")
    assert not gate.should_publish(0.01, "b")   # change within coalesce_interval: held back
    assert gate.should_publish(0.025, "b")      # ... and published once it has passed
    assert not gate.should_publish(0.05, "b")
    assert gate.should_publish(0.126, "b")      # autorepeat after 1/10 s
    quiet = PublishGate(autorepeat_rate=0.0, coalesce_interval=0.0)
    assert quiet.should_publish(0.0, 1) and not quiet.should_publish(100.0, 1) and quiet.should_publish(100.0, 2)
