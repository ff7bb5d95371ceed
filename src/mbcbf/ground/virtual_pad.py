"""An SDL virtual Xbox pad (SDL_JoystickAttachVirtualEx through ctypes) for tests without /dev/input.

It is attached to the libSDL2 that pygame loaded, so pygame sees it as a real device in this process, and
its Rumble callback records what ``Joystick.rumble`` sent.  Needs SDL >= 2.24 (pygame 2.6 bundles 2.28).
"""
import ctypes
import glob
import os
from typing import List, Tuple

import pygame

from .joymap import SDL_AXIS, SDL_BUTTON

SDL_JOYSTICK_TYPE_GAMECONTROLLER = 1
SDL_VIRTUAL_JOYSTICK_DESC_VERSION = 1
RUMBLE_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_uint16, ctypes.c_uint16)


class VirtualJoystickDesc(ctypes.Structure):
    """SDL_VirtualJoystickDesc of SDL 2.28 (SDL_joystick.h)."""

    _fields_ = [
        ("version", ctypes.c_uint16), ("type", ctypes.c_uint16), ("naxes", ctypes.c_uint16),
        ("nbuttons", ctypes.c_uint16), ("nhats", ctypes.c_uint16), ("vendor_id", ctypes.c_uint16),
        ("product_id", ctypes.c_uint16), ("padding", ctypes.c_uint16), ("button_mask", ctypes.c_uint32),
        ("axis_mask", ctypes.c_uint32), ("name", ctypes.c_char_p), ("userdata", ctypes.c_void_p),
        ("Update", ctypes.c_void_p), ("SetPlayerIndex", ctypes.c_void_p), ("Rumble", RUMBLE_FN),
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
    lib.SDL_JoystickOpen.argtypes = [ctypes.c_int]
    lib.SDL_JoystickOpen.restype = ctypes.c_void_p
    lib.SDL_JoystickClose.argtypes = [ctypes.c_void_p]
    lib.SDL_JoystickSetVirtualAxis.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int16]
    lib.SDL_JoystickSetVirtualButton.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint8]
    lib.SDL_GetError.restype = ctypes.c_char_p
    return lib


class VirtualPad:
    """A GameController-type virtual pad with SDL's 6 axes and 15 buttons (indices: joymap.SDL_AXIS/BUTTON).

    Call pygame.init() first.  ``rumbles`` lists the (low, high) uint16 pairs the Rumble callback received.
    """

    def __init__(self, name: str = "mbcbf virtual Xbox pad"):
        self.lib = pygame_sdl()
        self.rumbles: List[Tuple[int, int]] = []
        self._rumble_cb = RUMBLE_FN(self._on_rumble)  # keep a reference: SDL holds the raw pointer
        self._name = name.encode()
        self.index = -1
        self._handle = None

    def _on_rumble(self, _userdata, low: int, high: int) -> int:
        self.rumbles.append((low, high))
        return 0

    def attach(self):
        desc = VirtualJoystickDesc(
            version=SDL_VIRTUAL_JOYSTICK_DESC_VERSION, type=SDL_JOYSTICK_TYPE_GAMECONTROLLER,
            naxes=len(SDL_AXIS), nbuttons=len(SDL_BUTTON), nhats=0, vendor_id=0x045E, product_id=0x028E,
            name=self._name, Rumble=self._rumble_cb)
        self.index = self.lib.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if self.index < 0:
            raise RuntimeError(f"SDL_JoystickAttachVirtualEx failed: {self.lib.SDL_GetError().decode()}")
        self._handle = self.lib.SDL_JoystickOpen(self.index)
        self.set_axis("lefttrigger", -32768)   # a virtual axis starts at 0, which is a half-pressed trigger
        self.set_axis("righttrigger", -32768)

    def detach(self):
        """Unplug: SDL sends JOYDEVICEREMOVED."""
        if self._handle is not None:
            self.lib.SDL_JoystickClose(self._handle)
            self.lib.SDL_JoystickDetachVirtual(self.index)
            self._handle = None

    def set_axis(self, name: str, value: int):
        """name: a joymap.SDL_AXIS key; value: raw int16 (triggers span -32768 released .. 32767 pressed)."""
        self.lib.SDL_JoystickSetVirtualAxis(self._handle, SDL_AXIS[name], int(value))

    def set_button(self, name: str, pressed: bool):
        self.lib.SDL_JoystickSetVirtualButton(self._handle, SDL_BUTTON[name], int(bool(pressed)))
