"""An SDL virtual Xbox pad (SDL_JoystickAttachVirtualEx through ctypes) for tests without /dev/input.

It is attached to the libSDL2 that pygame loaded, so pygame sees it as a real device in this process, and
its Rumble callback records what ``Joystick.rumble`` sent.  ``PumpHook`` is a second virtual device whose
Update callback SDL calls from inside every SDL_JoystickUpdate (that is, inside every SDL_PumpEvents): tests
use it to plug or unplug the pad in the middle of a pump, where a real pad's hot-plug can land too.
Needs SDL >= 2.24 (pygame 2.6 bundles 2.28).
"""
import ctypes
import glob
import os
from typing import Callable, List, Optional, Tuple

import pygame

from .joymap import SDL_AXIS, SDL_BUTTON

SDL_JOYSTICK_TYPE_GAMECONTROLLER = 1
SDL_VIRTUAL_JOYSTICK_DESC_VERSION = 1
RUMBLE_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_uint16, ctypes.c_uint16)
UPDATE_FN = ctypes.CFUNCTYPE(None, ctypes.c_void_p)


class VirtualJoystickDesc(ctypes.Structure):
    """SDL_VirtualJoystickDesc of SDL 2.28 (SDL_joystick.h)."""

    _fields_ = [
        ("version", ctypes.c_uint16), ("type", ctypes.c_uint16), ("naxes", ctypes.c_uint16),
        ("nbuttons", ctypes.c_uint16), ("nhats", ctypes.c_uint16), ("vendor_id", ctypes.c_uint16),
        ("product_id", ctypes.c_uint16), ("padding", ctypes.c_uint16), ("button_mask", ctypes.c_uint32),
        ("axis_mask", ctypes.c_uint32), ("name", ctypes.c_char_p), ("userdata", ctypes.c_void_p),
        ("Update", UPDATE_FN), ("SetPlayerIndex", ctypes.c_void_p), ("Rumble", RUMBLE_FN),
        ("RumbleTriggers", ctypes.c_void_p), ("SetLED", ctypes.c_void_p), ("SendEffect", ctypes.c_void_p),
    ]


def pygame_sdl() -> ctypes.CDLL:
    """The libSDL2 bundled with pygame (site-packages/pygame.libs), or the system one for a distro pygame."""
    libs = os.path.join(os.path.dirname(os.path.dirname(pygame.__file__)), "pygame.libs")
    found = sorted(glob.glob(os.path.join(libs, "libSDL2-2*.so*")))
    lib = ctypes.CDLL(found[0] if found else "libSDL2-2.0.so.0")
    lib.SDL_JoystickAttachVirtualEx.argtypes = [ctypes.POINTER(VirtualJoystickDesc)]
    lib.SDL_JoystickAttachVirtualEx.restype = ctypes.c_int
    lib.SDL_JoystickDetachVirtual.argtypes = [ctypes.c_int]
    lib.SDL_JoystickGetDeviceInstanceID.argtypes = [ctypes.c_int]
    lib.SDL_JoystickGetDeviceInstanceID.restype = ctypes.c_int32
    lib.SDL_NumJoysticks.restype = ctypes.c_int
    lib.SDL_JoystickOpen.argtypes = [ctypes.c_int]
    lib.SDL_JoystickOpen.restype = ctypes.c_void_p
    lib.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
    lib.SDL_JoystickSetVirtualAxis.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int16]
    lib.SDL_JoystickSetVirtualButton.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    lib.SDL_FlushEvent.argtypes = [ctypes.c_uint32]
    lib.SDL_GetError.restype = ctypes.c_char_p
    return lib


def device_index(lib: ctypes.CDLL, instance_id: int) -> int:
    """The current SDL device index of a joystick instance (indices shift as devices come and go); -1: gone."""
    for index in range(lib.SDL_NumJoysticks()):
        if lib.SDL_JoystickGetDeviceInstanceID(index) == instance_id:
            return index
    return -1


class VirtualPad:
    """A GameController-type virtual pad with SDL's 6 axes and 15 buttons (indices: joymap.SDL_AXIS/BUTTON).

    Call pygame.init() first.  ``rumbles`` lists the (low, high) uint16 pairs the Rumble callback received.
    attach() = plug() + open(); detach() = unplug() + release().  plug() and unplug() alone are safe to call
    from inside an SDL Update callback (a PumpHook action); open() and release() are not.
    """

    def __init__(self, name: str = "mbcbf virtual Xbox pad"):
        self.lib = pygame_sdl()
        self.rumbles: List[Tuple[int, int]] = []
        self._rumble_cb = RUMBLE_FN(self._on_rumble)  # keep a reference: SDL holds the raw pointer
        self._name = name.encode()
        self.instance_id = -1
        self._handle = None

    def _on_rumble(self, _userdata, low: int, high: int) -> int:
        self.rumbles.append((low, high))
        return 0

    @property
    def plugged(self) -> bool:
        return self.instance_id >= 0

    def plug(self):
        """Attach the device: SDL queues JOYDEVICEADDED (and CONTROLLERDEVICEADDED)."""
        desc = VirtualJoystickDesc(
            version=SDL_VIRTUAL_JOYSTICK_DESC_VERSION, type=SDL_JOYSTICK_TYPE_GAMECONTROLLER,
            naxes=len(SDL_AXIS), nbuttons=len(SDL_BUTTON), nhats=0, vendor_id=0x045E, product_id=0x028E,
            name=self._name, Rumble=self._rumble_cb)
        index = self.lib.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if index < 0:
            raise RuntimeError(f"SDL_JoystickAttachVirtualEx failed: {self.lib.SDL_GetError().decode()}")
        self.instance_id = self.lib.SDL_JoystickGetDeviceInstanceID(index)

    def open(self):
        """Open our own handle (needed to set axes and buttons) and release the triggers."""
        if self._handle is None:
            self._handle = self.lib.SDL_JoystickOpen(device_index(self.lib, self.instance_id))
        self.set_axis("lefttrigger", -32768)   # a virtual axis starts at 0, which is a half-pressed trigger
        self.set_axis("righttrigger", -32768)

    def attach(self):
        self.plug()
        self.open()

    def unplug(self, lose_event: bool = False):
        """Detach the device: SDL marks it detached and queues JOYDEVICEREMOVED (and CONTROLLERDEVICEREMOVED).
        Our handle stays open until release().

        lose_event: then take every queued device-removed event off SDL's queue again, as when the event
        never reaches the driver's read (another reader of the queue, an event pygame failed to convert)."""
        if self.plugged:
            index = device_index(self.lib, self.instance_id)
            if index >= 0:
                self.lib.SDL_JoystickDetachVirtual(index)
            self.instance_id = -1
            if lose_event:
                self.lib.SDL_FlushEvent(pygame.JOYDEVICEREMOVED)
                self.lib.SDL_FlushEvent(pygame.CONTROLLERDEVICEREMOVED)

    def release(self):
        if self._handle is not None:
            self.lib.SDL_JoystickClose(self._handle)
            self._handle = None

    def detach(self):
        """Unplug: SDL sends JOYDEVICEREMOVED."""
        self.unplug()
        self.release()

    def set_axis(self, name: str, value: int):
        """name: a joymap.SDL_AXIS key; value: raw int16 (triggers span -32768 released .. 32767 pressed)."""
        self.lib.SDL_JoystickSetVirtualAxis(self._handle, SDL_AXIS[name], int(value))

    def set_button(self, name: str, pressed: bool):
        self.lib.SDL_JoystickSetVirtualButton(self._handle, SDL_BUTTON[name], int(bool(pressed)))


class PumpHook:
    """A one-axis virtual joystick, held open, whose Update callback SDL calls once per SDL_JoystickUpdate,
    i.e. inside every SDL_PumpEvents (pygame.event.get/pump/clear all pump).  ``updates`` counts the calls;
    arm(n, action) runs action() inside the n-th call from now (n = 1: the next pump).  Give the Pad a dev_name
    that does not match ``name`` so that it leaves the hook alone."""

    def __init__(self, name: str = "mbcbf pump hook"):
        self.lib = pygame_sdl()
        self.name = name
        self.updates = 0
        self.error: Optional[BaseException] = None  # what an action raised (ctypes would only print it)
        self._action: Optional[Callable[[], None]] = None
        self._fire_at = -1
        self._update_cb = UPDATE_FN(self._on_update)  # keep a reference: SDL holds the raw pointer
        desc = VirtualJoystickDesc(version=SDL_VIRTUAL_JOYSTICK_DESC_VERSION, type=0, naxes=1, nbuttons=0,
                                   nhats=0, name=name.encode(), Update=self._update_cb)
        index = self.lib.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if index < 0:
            raise RuntimeError(f"SDL_JoystickAttachVirtualEx failed: {self.lib.SDL_GetError().decode()}")
        self.instance_id = self.lib.SDL_JoystickGetDeviceInstanceID(index)
        self._handle = self.lib.SDL_JoystickOpen(index)  # SDL only updates open joysticks

    def _on_update(self, _userdata):
        self.updates += 1
        if self._action is not None and self.updates == self._fire_at:
            action, self._action = self._action, None
            try:
                action()
            except Exception as exc:  # noqa: BLE001 - re-raised by the test through .error
                self.error = exc

    def arm(self, n: int, action: Callable[[], None]):
        if n < 1:
            raise ValueError(f"n must be >= 1; got {n}")
        self._action, self._fire_at = action, self.updates + n

    @property
    def armed(self) -> bool:
        return self._action is not None

    def close(self):
        if self._handle is not None:
            self.lib.SDL_JoystickClose(self._handle)
            self.lib.SDL_JoystickDetachVirtual(device_index(self.lib, self.instance_id))
            self._handle = None
