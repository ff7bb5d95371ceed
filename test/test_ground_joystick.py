"""The pad driver against an SDL virtual Xbox pad: mapping, deadzone, hot-plug (also from inside SDL's pump),
the autorepeat schedule, rumble reaching SDL, and the node's ROS wiring against a live master.

``python test/test_ground_joystick.py ros-harness OUT.json`` is the in-process node run that
test_node_against_a_live_master starts (a process of its own: rospy.init_node once per process).
"""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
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
from mbcbf.ground.pad import Pad, PadLoop  # noqa: E402
from mbcbf.ground.rumble import TYPE_RUMBLE, RumbleState  # noqa: E402
from mbcbf.ground.virtual_pad import PumpHook, VirtualPad  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DZ = 0.05
PAD_NAME = "mbcbf virtual Xbox pad"
RELEASED = ([0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11)


def joy_deadzone_reference(raw: int, deadzone: float) -> float:
    """joy_node.cpp, written out: shift by the unscaled deadzone, scale by -1/(1 - deadzone)/32767 (no clip)."""
    unscaled = 32767.0 * deadzone
    val = raw - unscaled if raw > unscaled else raw + unscaled if raw < -unscaled else 0.0
    return val * -1.0 / (1.0 - deadzone) / 32767.0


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


@pytest.mark.parametrize("raw", [-32768, -32767, -20000, -1000, 0, 1500, 1700, 16000, 32767])
def test_stick_axis_matches_joy_node_clipped_to_one(raw):
    """Equal to the joy node's value except at -32768, where the joy node gives 1.00003 and we clip to 1."""
    ref = joy_deadzone_reference(raw, DZ)
    assert stick_axis(raw, DZ) == pytest.approx(min(1.0, ref), abs=1e-9)
    if raw == -32768:
        assert ref == pytest.approx(1.0000321, abs=1e-7) and stick_axis(raw, DZ) == 1.0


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


# --- hot-plug inside SDL's pump -------------------------------------------------------------------------------
# The PumpHook's Update callback runs inside SDL_JoystickUpdate, i.e. inside whichever SDL_PumpEvents the driver
# makes; arm(k, ...) plugs or unplugs the pad inside the k-th pump from now.  Today's read() pumps once; the old
# one pumped three times (event.get, event.pump, event.clear) and lost what the 2nd and 3rd pumps queued.

@pytest.fixture()
def vpads():
    """pygame initialised; virtual pads appended to the list are unplugged afterwards."""
    pygame.init()
    pads = []
    yield pads
    for vpad in pads:
        vpad.detach()
    pygame.quit()


@pytest.fixture()
def hook_rig(vpads):
    hook = PumpHook()
    pad = Pad(dev_name=PAD_NAME, deadzone=DZ)
    yield hook, pad, vpads
    hook.close()
    pad.close()


def read_until_fired(hook, pad, max_reads=8):
    """read() until the armed action has run, then once more (the cycle after it); the last reading."""
    state = None
    for _ in range(max_reads):
        state = pad.read()
        if not hook.armed:
            break
    assert not hook.armed, "the hook never fired"
    if hook.error is not None:
        raise hook.error
    return pad.read() if state is None else state


@pytest.mark.parametrize("k", [1, 2, 3])
def test_pad_plugged_inside_a_pump_is_opened_and_unplugs_cleanly(hook_rig, k):
    hook, pad, pads = hook_rig
    assert not pad.connected  # the hook does not match dev_name
    vpad = VirtualPad(PAD_NAME)
    pads.append(vpad)
    hook.arm(k, vpad.plug)
    read_until_fired(hook, pad)
    assert pad.connected and pad.name == PAD_NAME, f"pad plugged in pump {k} not opened: {pad.events}"
    vpad.open()
    vpad.set_button("y", True)
    assert pad.read()[1][3] == 1
    vpad.detach()  # the old driver died here: SystemError from KeyError in pygame's device map
    assert pad.read() is None and pad.events[-1] == f"disconnected {PAD_NAME} (SDL removed it)"


@pytest.mark.parametrize("k", [1, 2, 3])
def test_pad_unplugged_inside_a_pump_is_noticed_and_the_next_one_opened(hook_rig, k):
    hook, pad, pads = hook_rig
    vpad = VirtualPad(PAD_NAME)
    pads.append(vpad)
    vpad.attach()
    vpad.set_axis("lefty", -32768)
    assert pad.read()[0][1] == 1.0 and pad.connected
    hook.arm(k, vpad.unplug)
    assert read_until_fired(hook, pad) is None, f"pad unplugged in pump {k} still read: {pad.events}"
    assert pad.events[-1] == f"disconnected {PAD_NAME} (SDL removed it)"
    vpad.release()
    second = VirtualPad(PAD_NAME)
    pads.append(second)
    second.attach()
    second.set_button("b", True)
    state = pad.read()
    assert state is not None and state[1][1] == 1 and state[0][1] == 0.0


def test_pad_survives_pygame_device_map_error_and_rescans(hook_rig):
    """A device whose arrival pygame never converted (its JOYDEVICEADDED cleared elsewhere) makes pygame's
    event.get raise SystemError (KeyError in its instance map) when it leaves.  That read is lost, our pad's own
    removal in it too: the driver must log it, see from SDL's device list that the pad is gone, and open it
    again when it is back."""
    _, pad, pads = hook_rig
    vpad, other = VirtualPad(PAD_NAME), VirtualPad("some other pad")
    pads.extend([vpad, other])
    vpad.attach()
    vpad.set_button("a", True)
    assert pad.read() is not None
    other.attach()
    pygame.event.clear()
    other.detach()        # pygame chokes on this one alone: our pad is still there and stays open
    state = pad.read()
    assert state is not None and state[1][0] == 1 and pad.connected
    assert pad.events[-1].startswith("SDL event read failed (SystemError"), pad.events
    other.attach()
    pygame.event.clear()  # pygame never sees the other pad arrive
    other.detach()
    vpad.detach()         # removed in the same read as the event pygame chokes on
    assert pad.read() is None and not pad.connected
    assert any(e.startswith("SDL event read failed (SystemError") for e in pad.events), pad.events
    assert pad.events[-1].startswith(f"disconnected {PAD_NAME} (SDL has it detached"), pad.events
    vpad.attach()
    vpad.set_axis("rightx", 32767)
    state = pad.read()
    assert state is not None and state[0][3] == pytest.approx(-1.0)


def test_disconnected_pad_rescans_when_its_arrival_event_was_lost(vpads):
    """No JOYDEVICEADDED at all (taken from the queue elsewhere): found when the device count changes, or at
    the latest after rescan_interval (here an unplug and a plug in one lost window keep the count)."""
    pads = vpads
    now = [0.0]
    pad = Pad(dev_name=PAD_NAME, deadzone=DZ, rescan_interval=1.0, clock=lambda: now[0])
    try:
        other, first, second = VirtualPad("some other pad"), VirtualPad(PAD_NAME), VirtualPad(PAD_NAME)
        pads.extend([other, first, second])
        other.attach()
        assert pad.read() is None
        first.attach()
        pygame.event.clear()
        assert pad.read() is not None          # the count went up
        first.detach()
        assert pad.read() is None
        other.detach()
        second.attach()
        pygame.event.clear()                    # count unchanged, no event
        now[0] = 0.5
        assert pad.read() is None
        now[0] = 1.0
        assert pad.read() is not None and pad.events[-1].startswith(f"connected {PAD_NAME}")
    finally:
        pad.close()


def test_a_failed_reading_closes_the_pad_and_the_next_read_reopens_it(vpads, monkeypatch):
    vpad = VirtualPad(PAD_NAME)
    vpads.append(vpad)
    vpad.attach()
    pad = Pad(dev_name=PAD_NAME, deadzone=DZ)
    try:
        assert pad.read() is not None
        with monkeypatch.context() as m:
            m.setattr(pad, "_reading", lambda: (_ for _ in ()).throw(pygame.error("Joystick not initialized")))
            assert pad.read() is None and not pad.connected
        assert pad.events[-1] == f"disconnected {PAD_NAME} (reading it failed: error: Joystick not initialized)"
        vpad.set_axis("leftx", -32768)
        state = pad.read()
        assert state is not None and state[0][0] == 1.0
    finally:
        pad.close()


# --- autorepeat schedule --------------------------------------------------------------------------------------

class Recorder:
    def __init__(self):
        self.published, self.logs = [], []

    def publish(self, state):
        self.published.append(state)


def held_stick_times(rate_hz=20.0, poll_hz=200.0, hold_s=3.0, lateness_s=0.002, seed=3):
    """Run PadLoop on an injected clock: polls on rospy.Rate's grid 1/poll_hz, each one late by a random
    0..lateness_s (a loaded machine), the stick held up from t = 0 for hold_s.  Publication times."""
    pygame.init()
    vpad = VirtualPad(PAD_NAME)
    vpad.attach()
    pad = Pad(dev_name=PAD_NAME, deadzone=DZ)
    rec = Recorder()
    loop = PadLoop(pad, PublishGate(rate_hz, 0.001), 1000, rec.publish, rec.logs.append, rec.logs.append)
    rng = np.random.default_rng(seed)
    times = []
    try:
        vpad.set_axis("lefty", -32768)
        for i in range(int(round(hold_s * poll_hz))):
            t = i / poll_hz + rng.uniform(0.0, lateness_s)
            if loop.step(t) is not None:
                times.append(t)
        assert all(state[0][1] == 1.0 for state in rec.published)
    finally:
        vpad.detach()
        pad.close()
        pygame.quit()
    return np.array(times)


def test_autorepeat_held_stick_gives_60_messages_in_3_s_at_20_hz():
    times = held_stick_times()
    assert abs(len(times) - 60) <= 1, f"{len(times)} messages in 3 s at 20 Hz"
    # each repeat sits on the 50 ms grid, at most one poll period plus the lateness after it
    late = times - 0.05 * np.round(times / 0.05)
    assert np.all(late >= -1e-12) and np.all(late <= 0.005 + 0.002 + 1e-12), late.max()


def test_autorepeat_skips_deadlines_a_stalled_loop_missed():
    gate = PublishGate(autorepeat_rate=20.0, coalesce_interval=0.0)
    assert gate.should_publish(0.0, "s")
    assert gate.should_publish(0.051, "s") and not gate.should_publish(0.099, "s")
    assert gate.should_publish(0.230, "s")       # stalled past 0.10, 0.15, 0.20: one message, not three
    assert not gate.should_publish(0.249, "s") and gate.should_publish(0.250, "s")  # schedule kept
    gate.reset()
    assert gate.should_publish(0.251, "s")       # after an unplug the first reading goes out at once


# --- unplug through the loop: one released Joy, then silence; a replug resumes ---------------------------------
# PadLoop on an injected clock, one cycle per 5 ms (poll_rate 200 Hz, the default), the left stick and the
# deadman held when the pad goes.  SDL marks a removed pad detached (and recentres its axes) inside the pump that
# notices the removal, and queues JOYDEVICEREMOVED then; "lost" takes that event off the queue again in the same
# pump, as when it never reaches the driver's read.  The driver must not wait for the event.

POLL_DT = 0.005


class LoopRig:
    """The PumpHook, a Pad that opens PAD_NAME only, and a PadLoop whose publications are recorded with the
    cycle they were made in (``published``: (cycle, state) pairs)."""

    def __init__(self, hook, prefer_controller=True):
        self.hook = hook
        self.cycle = 0
        self.pad = Pad(dev_name=PAD_NAME, deadzone=DZ, prefer_controller=prefer_controller,
                       clock=lambda: self.t)  # rescans on the loop's clock
        self.published, self.logs = [], []
        self.loop = PadLoop(self.pad, PublishGate(20.0, 0.001), 1000, self._publish, self.logs.append,
                            self.logs.append)

    def _publish(self, state):
        self.published.append((self.cycle, state))

    @property
    def t(self):
        return self.cycle * POLL_DT

    def step(self, n=1):
        for _ in range(n):
            self.loop.step(self.t)
            self.cycle += 1

    def step_until_fired(self, max_cycles=8):
        """Step until the hook's action has run; the cycle whose read held the pump it ran in."""
        for _ in range(max_cycles):
            self.step()
            if not self.hook.armed:
                if self.hook.error is not None:
                    raise self.hook.error
                return self.cycle - 1
        raise AssertionError("the hook never fired")

    def since(self, cycle):
        return [state for c, state in self.published if c >= cycle]


@pytest.fixture()
def loop_rig(vpads):
    """make(prefer_controller=True) -> (LoopRig, vpads); closed afterwards."""
    rigs = []

    def make(prefer_controller=True):
        rigs.append(LoopRig(PumpHook(), prefer_controller))
        return rigs[-1], vpads

    yield make
    for rig in rigs:
        rig.hook.close()
        rig.pad.close()


def plug_held(vpads, **buttons):
    """A virtual PAD_NAME plugged in, the left stick full forward and the given buttons pressed."""
    vpad = VirtualPad(PAD_NAME)
    vpads.append(vpad)
    vpad.attach()
    vpad.set_axis("lefty", -32768)
    for name, pressed in buttons.items():
        vpad.set_button(name, pressed)
    return vpad


def assert_replug_resumes(rig, vpads):
    vpad = VirtualPad(PAD_NAME)
    vpads.append(vpad)
    vpad.attach()
    vpad.set_button("b", True)
    start = rig.cycle
    rig.step(4)
    live = rig.since(start)
    assert live and live[0][1][1] == 1 and live[0][0][1] == 0.0, (live, rig.logs)


@pytest.mark.parametrize("mapping", ["GameController", "raw"])
@pytest.mark.parametrize("event", ["delivered", "lost"])
@pytest.mark.parametrize("where", ["inside pump 1", "inside pump 2", "between pumps"])
def test_unplug_with_the_stick_held_gives_one_released_joy_then_silence(loop_rig, where, event, mapping):
    """Wherever SDL notices the unplug (inside the pump of the driver's event read, or between two reads) and
    whether or not its JOYDEVICEREMOVED reaches that read: from the cycle of the unplug on, exactly one released
    Joy and then nothing (no stale full-stick reading, no repeats); a pad plugged in again is read at once."""
    rig, vpads = loop_rig(prefer_controller=mapping == "GameController")
    vpad = plug_held(vpads, leftshoulder=True)
    rig.step(20)
    held = rig.since(0)
    assert held and all(s[0][1] == 1.0 and sum(s[1]) == 1 for s in held), held
    released = rig.pad.neutral
    assert released == (RELEASED if mapping == "GameController" else ([0.0] * 6, [0] * 15))
    lose = event == "lost"
    if where == "between pumps":
        vpad.unplug(lose_event=lose)
        unplugged_at = rig.cycle
    else:
        rig.hook.arm(int(where[-1]), lambda: vpad.unplug(lose_event=lose))
        unplugged_at = rig.step_until_fired()
    rig.step(100)  # 0.5 s, ten autorepeat periods
    assert rig.since(unplugged_at) == [released], (rig.since(unplugged_at)[:3], rig.logs)
    disconnects = [line for line in rig.logs if line.startswith("disconnected")]
    assert len(disconnects) == 1 and disconnects[0].startswith(f"disconnected {PAD_NAME}"), rig.logs
    vpad.release()
    assert_replug_resumes(rig, vpads)


def test_unplug_with_a_second_pad_present_gives_the_released_joy_before_the_second_pads_readings(loop_rig):
    """The second matching pad is opened in the cycle of the unplug; the released Joy still goes out first."""
    rig, vpads = loop_rig()
    first = plug_held(vpads, leftshoulder=True)
    rig.step(20)
    second = VirtualPad(PAD_NAME)
    vpads.append(second)
    second.attach()
    second.set_button("b", True)
    rig.step(20)
    assert all(s[0][1] == 1.0 and s[1][1] == 0 for s in rig.since(0))  # still the first pad
    rig.hook.arm(1, first.unplug)
    unplugged_at = rig.step_until_fired()
    rig.step(3)
    after = rig.since(unplugged_at)
    assert len(after) == 2 and after[0] == RELEASED, (after, rig.logs)
    assert after[1][1][1] == 1 and after[1][0][1] == 0.0, after  # the second pad: B pressed, stick centred


def test_a_device_error_gives_one_released_joy_then_silence_and_the_pad_returns(loop_rig, monkeypatch):
    """A reading that pygame fails on, cycle after cycle: the pad is closed, one released Joy goes out, the
    re-opens fail quietly (no Joy), and once the pad reads again it is opened at the next rescan."""
    rig, vpads = loop_rig()
    plug_held(vpads)
    rig.step(20)
    failing_from = rig.cycle
    with monkeypatch.context() as m:
        m.setattr(rig.pad, "_reading", lambda: (_ for _ in ()).throw(pygame.error("Joystick not initialized")))
        rig.step(100)
    assert rig.since(failing_from) == [RELEASED], rig.since(failing_from)[:3]
    assert sum(line.startswith("disconnected") for line in rig.logs) == 1, rig.logs
    recovered_from = rig.cycle
    rig.step(int(rig.pad.rescan_interval / POLL_DT) + 1)
    back = rig.since(recovered_from)
    assert back and back[0][0][1] == 1.0, (back[:3], rig.logs)  # the stick is still held


# --- the node against a live master ---------------------------------------------------------------------------

def free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def run_ros_harness(out_path: str):
    """In this process: a virtual pad and nodes/joystick's JoystickNode, plus a Joy subscriber and a feedback
    publisher; writes what it saw to out_path (JSON)."""
    import importlib.machinery
    import threading
    import types

    import rospy
    from sensor_msgs.msg import Joy, JoyFeedback, JoyFeedbackArray

    pygame.init()
    vpad = VirtualPad(PAD_NAME)
    vpad.attach()
    hook = PumpHook()  # before the node's thread starts pumping
    rospy.init_node("joystick")
    rospy.set_param("~dev_name", PAD_NAME)
    loader = importlib.machinery.SourceFileLoader("joystick_node", os.path.join(ROOT, "nodes", "joystick"))
    module = types.ModuleType(loader.name)
    loader.exec_module(module)
    node = module.JoystickNode()
    received = []
    rospy.Subscriber("joy", Joy, lambda m: received.append((m.header.stamp.to_sec(), list(m.axes),
                                                            list(m.buttons))), queue_size=100)
    feedback = rospy.Publisher("joy/set_feedback", JoyFeedbackArray, queue_size=1)
    spin = threading.Thread(target=node.spin, daemon=True)
    spin.start()
    out = {}
    released = [list(RELEASED[0]), list(RELEASED[1])]

    def wait(predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not predicate():
            time.sleep(0.01)
        return predicate()

    try:
        out["first_joy"] = wait(lambda: bool(received), 15.0)
        vpad.set_axis("lefty", -32768)
        vpad.set_button("leftshoulder", True)
        time.sleep(0.5)
        t0 = rospy.get_time()
        time.sleep(3.2)
        window = [r for r in received if t0 <= r[0] < t0 + 3.0]
        out["held_count_3s"] = len(window)
        out["held_stamps"] = [r[0] for r in window]
        out["held_states_ok"] = all(r[1][1] == 1.0 and r[2][4] == 1 for r in window)
        out["feedback_connected"] = wait(lambda: feedback.get_num_connections() > 0, 5.0)
        feedback.publish(JoyFeedbackArray(array=[JoyFeedback(type=JoyFeedback.TYPE_RUMBLE, id=0, intensity=0.8),
                                                 JoyFeedback(type=JoyFeedback.TYPE_RUMBLE, id=1, intensity=0.4)]))
        out["rumble_reached"] = wait(lambda: (52428, 26214) in vpad.rumbles, 3.0)
        n = len(received)
        out["unplug_at"] = rospy.get_time()
        vpad.detach()
        time.sleep(0.6)
        out["after_unplug"] = [r[1:] for r in received[n:]]
        out["after_unplug_stamps"] = [r[0] for r in received[n:]]
        n = len(received)
        vpad.attach()
        out["replug_joy"] = wait(lambda: len(received) > n, 5.0)
        out["replug_state"] = list(received[n][1:]) if len(received) > n else None
        # unplugged inside the node's own event read, its removal event lost, the stick and the deadman held
        vpad.set_axis("lefty", -32768)
        vpad.set_button("leftshoulder", True)
        time.sleep(0.3)
        n, fired_at = len(received), []
        hook.arm(1, lambda: (vpad.unplug(lose_event=True), fired_at.append(rospy.get_time())))
        out["pump_unplug_fired"] = wait(lambda: bool(fired_at), 5.0)
        time.sleep(0.6)
        out["after_pump_unplug"] = [r[1:] for r in received[n:]]
        out["pump_unplug_at"] = fired_at[0] if fired_at else None
        out["after_pump_unplug_stamps"] = [r[0] for r in received[n:]]
        # the node stamps each Joy as it publishes, in the thread that runs the pump: a stale reading
        # published after the unplug is stamped after it, whatever the delivery delay
        out["stale_after_pump_unplug"] = sum(r[0] >= fired_at[0] and [r[1], r[2]] != released for r in
                                             received[n:]) if fired_at else None
        vpad.release()
    finally:
        rospy.signal_shutdown("harness done")
        spin.join(5.0)
        out["spin_ended"] = not spin.is_alive()
        with open(out_path, "w") as f:
            json.dump(out, f)


@pytest.mark.skipif(shutil.which("rosmaster") is None, reason="needs rosmaster")
def test_node_against_a_live_master(tmp_path):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=str(tmp_path))
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.STDOUT, start_new_session=True)
    out = tmp_path / "harness.json"
    try:
        proc = subprocess.run([sys.executable, os.path.abspath(__file__), "ros-harness", str(out)], env=env,
                              capture_output=True, text=True, timeout=90)
    finally:
        os.killpg(master.pid, signal.SIGTERM)  # not SIGINT: a background shell's children ignore it
        try:
            master.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(master.pid, signal.SIGKILL)
            master.wait()
    assert proc.returncode == 0 and out.exists(), proc.stdout[-3000:] + proc.stderr[-3000:]
    res = json.loads(out.read_text())
    assert res["first_joy"], res
    # Real time on a loaded machine: repeats stay on their 50 ms grid (each at most a poll period late), so a
    # 3 s window holds 60 of them, less any grid slot a stalled loop missed altogether (a gap of k slots
    # counts k - 1 missed), and their phases on the 50 ms circle agree (mean resultant length near 1).  The
    # old schedule (from the poll that met the deadline) gave 56-57 messages whose phase drifted all round.
    stamps = np.array(res["held_stamps"])
    missed = int(np.sum(np.maximum(0, np.round(np.diff(stamps) / 0.05) - 1)))
    coherence = float(np.abs(np.mean(np.exp(2j * np.pi * stamps / 0.05))))
    summary = {k: v for k, v in res.items() if k not in ("first_joy", "held_stamps")}
    assert res["held_states_ok"] and abs(len(stamps) + missed - 60) <= 2, (len(stamps), missed, summary)
    assert coherence >= 0.7, (coherence, len(stamps), missed)
    assert missed <= 12, f"the machine stalled the 200 Hz loop for {missed} autorepeat periods in 3 s"
    assert res["feedback_connected"] and res["rumble_reached"], res
    # one released Joy, then silence (a held one published before the unplug may still be on its way)
    after = [[list(a), list(b)] for a, b in res["after_unplug"]]
    released = [list(RELEASED[0]), list(RELEASED[1])]
    assert after[-1:] == [released] and after.count(released) == 1 and len(after) <= 2, res
    assert res["replug_joy"] and res["replug_state"][0][1] == 0.0, res  # a fresh pad: stick centred
    after = [[list(a), list(b)] for a, b in res["after_pump_unplug"]]
    assert res["pump_unplug_fired"] and res["stale_after_pump_unplug"] == 0, res
    assert after[-1:] == [released] and after.count(released) == 1 and len(after) <= 2, res
    assert res["spin_ended"], res


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "ros-harness":
        run_ros_harness(sys.argv[2])
    else:
        sys.exit(f"usage: {sys.argv[0]} ros-harness OUT.json")
