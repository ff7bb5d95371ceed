"""The pad as SDL (pygame 2) sees it: hot-plug, GameController mapping when SDL has one, and rumble.

No rospy here: ``nodes/joystick`` runs ``PadLoop.step`` at poll_rate and publishes what it hands over.  Set
SDL_VIDEODRIVER (e.g. "dummy") before importing when there is no display.

Hot-plug: SDL notices devices while it pumps (SDL_PumpEvents, which runs SDL_JoystickUpdate and the drivers'
device detection) and queues JOYDEVICEADDED/REMOVED then.  Each cycle makes exactly one read of SDL's queue,
``pygame.event.get()``: one pump, then every queued event taken and looked at.  There is no second pump
followed by a clear, so no device event can be queued by a pump and then thrown away unread.  pygame's own
bookkeeping can still fail on a device event (``SystemError`` from a ``KeyError`` in its instance map when
it never saw the device arrive); the read is then logged and whatever else that read held is lost.

So the driver does not rely on the removal event: after a read, whatever it held or lost, it asks SDL
whether the open pad is still attached.  SDL marks a pad detached in the very pump that notices its removal
(wherever in SDL_JoystickUpdate that happens), so an unplug is seen in the cycle whose read made that pump.
A GameController is asked after every read (SDL_GameControllerGetAttached, about 2 us).  A raw joystick can
only be looked for in SDL's device list, and pygame's ``Joystick(i)`` takes an SDL reference each time it is
called, so it is looked for only when that read failed, held a device event, or the device count changed
since the previous read (an unplug lowers it; the one case left is a removal and an arrival in one pump with
both events lost).
The cycle that closes the pad reads nothing (``read()`` gives None), so that the loop publishes the released
state once even when another pad (one already plugged in) is opened in the same cycle.  While no pad is open
the device list is scanned again whenever its count changes, a device arrives, a read failed, or
``rescan_interval`` has passed.
"""
import math
import os
import threading
import time
from typing import Callable, Iterable, List, Optional, Tuple

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402
from pygame._sdl2 import controller as sdl_controller  # noqa: E402

from .joymap import SDL_AXIS, SDL_BUTTON, PublishGate, neutral_state, raw_state, xbox_state  # noqa: E402
from .rumble import RumbleState  # noqa: E402

State = Tuple[List[float], List[int]]
# What pygame raises from its event and device calls when SDL and its own bookkeeping disagree.
SDL_ERRORS = (pygame.error, SystemError, KeyError)


class Pad:
    """The first SDL joystick whose name contains ``dev_name`` ("" matches any).

    read() returns the joy-convention (axes, buttons) or None while no pad is connected; ``events`` collects
    "connected <name> ..." / "disconnected <name> (<why>)" (one per unplug) / "SDL event read failed ..."
    strings for the node to log.
    clock: monotonic seconds, for rescan_interval.
    """

    def __init__(self, dev_name: str = "", deadzone: float = 0.05, prefer_controller: bool = True,
                 rescan_interval: float = 1.0, clock: Callable[[], float] = time.monotonic):
        if rescan_interval <= 0.0:
            raise ValueError(f"rescan_interval must be > 0; got {rescan_interval}")
        self.dev_name = dev_name
        self.deadzone = deadzone
        self.prefer_controller = prefer_controller
        self.rescan_interval = rescan_interval
        self.clock = clock
        self.joystick = None
        self.controller = None
        self.name = ""
        self.events: List[str] = []
        self._neutral: Optional[State] = None
        self._scanned_count = -1
        self._scanned_at = -math.inf
        self._read_count = -1  # device count at the previous read
        pygame.init()
        pygame.joystick.init()
        sdl_controller.init()
        self._scan()

    @property
    def connected(self) -> bool:
        return self.joystick is not None

    @property
    def neutral(self) -> Optional[State]:
        """The released reading of the last pad opened (what to publish after an unplug)."""
        return self._neutral

    def _open(self, index: int) -> bool:
        try:
            joystick = pygame.joystick.Joystick(index)
            name = joystick.get_name()
        except SDL_ERRORS:  # gone between the count and the open
            return False
        if self.dev_name and self.dev_name not in name:
            joystick.quit()  # not ours: give SDL's reference back
            return False
        try:
            controller = sdl_controller.Controller(index) if self.prefer_controller \
                and sdl_controller.is_controller(index) else None
        except SDL_ERRORS:
            return False
        self.joystick, self.name, self.controller = joystick, name, controller
        try:
            axes, buttons = self._reading()
        except SDL_ERRORS:
            if controller is not None:
                controller.quit()
            self.joystick = self.controller = None
            return False
        self._neutral = neutral_state(len(axes), len(buttons), self.controller is not None)
        self.events.append(f"connected {self.name} ({'GameController' if self.controller else 'raw'} mapping)")
        return True

    def _close(self, why: str):
        self.events.append(f"disconnected {self.name} ({why})")
        if self.controller is not None:
            try:
                self.controller.quit()
            except SDL_ERRORS:
                pass  # already gone on SDL's side: nothing left to give back
        self.joystick = self.controller = None

    def _scan(self):
        """Open the first matching pad SDL lists (only while none is open)."""
        count = pygame.joystick.get_count()
        self._scanned_count, self._scanned_at = count, self.clock()
        for index in range(count):
            if self._open(index):
                return

    def _attached(self) -> bool:
        """Whether SDL still has our pad attached (asked directly: its removal event may not reach us).
        A raw joystick is looked for in SDL's device list by instance id (see the module docstring)."""
        try:
            if self.controller is not None:
                return bool(self.controller.attached())
            ours = self.joystick.get_instance_id()
            return any(pygame.joystick.Joystick(i).get_instance_id() == ours
                       for i in range(pygame.joystick.get_count()))
        except SDL_ERRORS:
            return False

    def _handle_events(self) -> bool:
        """The one read of SDL's queue this cycle (see the module docstring), then hot-plug bookkeeping.
        True when it closed the open pad."""
        closed = False
        try:
            events = pygame.event.get()  # one SDL_PumpEvents, then every queued event
        except SDL_ERRORS as exc:
            self.events.append(f"SDL event read failed ({type(exc).__name__}: {exc}; cause "
                               f"{exc.__cause__ or exc.__context__!r}); checking the pad list directly")
            events = None
        arrived = events is None  # a failed read may have held an arrival
        device_event = events is None
        for event in events or ():
            if event.type == pygame.JOYDEVICEREMOVED:
                device_event = True
                if self.connected and event.instance_id == self.joystick.get_instance_id():
                    self._close("SDL removed it")
                    closed = True
            elif event.type == pygame.JOYDEVICEADDED:
                arrived = device_event = True
        count = pygame.joystick.get_count()
        count_changed, self._read_count = count != self._read_count, count
        if self.connected and (self.controller is not None or device_event or count_changed) \
                and not self._attached():
            self._close("SDL has it detached; its removal event did not reach this read")
            closed = True
        if not self.connected and (closed or arrived or count != self._scanned_count
                                   or self.clock() - self._scanned_at >= self.rescan_interval):
            self._scan()
        return closed

    def _reading(self) -> State:
        if self.controller is not None:
            axes = [self.controller.get_axis(i) for i in range(len(SDL_AXIS))]
            buttons = [self.controller.get_button(i) for i in range(len(SDL_BUTTON))]
            return xbox_state(axes, buttons, self.deadzone)
        js = self.joystick
        return raw_state([js.get_axis(i) for i in range(js.get_numaxes())],
                         [js.get_button(i) for i in range(js.get_numbuttons())],
                         [js.get_hat(i) for i in range(js.get_numhats())], self.deadzone)

    def read(self) -> Optional[State]:
        """Process hot-plug events, then the current (axes, buttons), or None when no pad is connected or
        the open one was closed in this read (a pad opened in the same read is read from the next one on).

        A reading that pygame fails on closes the pad (None now) and scans again on the next read."""
        if self._handle_events() or not self.connected:
            return None
        try:
            return self._reading()
        except SDL_ERRORS as exc:
            self._close(f"reading it failed: {type(exc).__name__}: {exc}")
            self._scanned_at = -math.inf  # scan again next cycle
            return None

    def rumble(self, strong: float, weak: float, duration_ms: int) -> bool:
        """Drive the motors (intensities in [0, 1]) for duration_ms; (0, 0) stops them.  False if unsupported."""
        if not self.connected:
            return False
        try:
            if strong == 0.0 and weak == 0.0:
                self.joystick.stop_rumble()
                return True
            return bool(self.joystick.rumble(strong, weak, duration_ms))
        except SDL_ERRORS:
            return False

    def close(self):
        if self.connected:
            self._close("driver shut down")
        sdl_controller.quit()
        pygame.joystick.quit()


class PadLoop:
    """One poll cycle of the pad driver, without rospy (nodes/joystick calls step() at poll_rate).

    publish(state) sends a Joy; info(text) and warn(text) log.  Unplugged (however the pad went: see Pad): the
    released reading is published once, in the cycle that noticed it, one warning says so, and nothing is
    published until a pad is read again.  Rumble requests (request_rumble, from any thread) are applied in
    step(), so that SDL is used from one thread only.
    """

    def __init__(self, pad: Pad, gate: PublishGate, rumble_ms: int, publish: Callable[[State], None],
                 info: Callable[[str], None], warn: Callable[[str], None]):
        self.pad, self.gate, self.rumble_ms = pad, gate, rumble_ms
        self.publish, self.info, self.warn = publish, info, warn
        self.rumble = RumbleState()
        self._rumble_pending = False
        self._lock = threading.Lock()  # request_rumble runs in a subscriber thread
        self.was_connected = pad.connected
        self.rumble_failed = False  # set when the pad refused a rumble; the node clears it when it has warned

    def request_rumble(self, feedback: Iterable[Tuple[int, int, float]]):
        """feedback: sensor_msgs/JoyFeedback (type, id, intensity) triples."""
        with self._lock:
            self.rumble.update(feedback)
            self._rumble_pending = True

    def _log_events(self):
        """One line per event; an unplug's line also says what was published for it."""
        for event in self.pad.events:
            if event.startswith("connected"):
                self.info(event)
            elif event.startswith("disconnected"):
                self.warn(f"{event}: published the released state once; waiting for a pad")
            else:
                self.warn(event)
        self.pad.events.clear()

    def _apply_rumble(self):
        with self._lock:
            if not self._rumble_pending:
                return
            self._rumble_pending = False
            strong, weak = self.rumble.strong, self.rumble.weak
        if not self.pad.rumble(strong, weak, self.rumble_ms):
            self.rumble_failed = True

    def step(self, t: float) -> Optional[State]:
        """t: time [s] (the node's clock).  Returns the state published this cycle, or None."""
        state = self.pad.read()
        if state is None:
            published = None
            if self.was_connected and self.pad.neutral is not None:
                published = self.pad.neutral
                self.publish(published)
            self.was_connected = False
            self.gate.reset()
            self._log_events()
            return published
        self._log_events()
        self.was_connected = True
        self._apply_rumble()
        if self.gate.should_publish(t, state):
            self.publish(state)
            return state
        return None
