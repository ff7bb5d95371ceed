"""The pad as SDL (pygame 2) sees it: hot-plug, GameController mapping when SDL has one, and rumble.

No rospy here: ``nodes/joystick`` polls ``Pad.read()`` and publishes what it returns.  Set SDL_VIDEODRIVER
(e.g. "dummy") before importing when there is no display.
"""
import os
from typing import List, Optional, Tuple

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402
from pygame._sdl2 import controller as sdl_controller  # noqa: E402

from .joymap import SDL_AXIS, SDL_BUTTON, neutral_state, raw_state, xbox_state  # noqa: E402

State = Tuple[List[float], List[int]]


class Pad:
    """The first SDL joystick whose name contains ``dev_name`` ("" matches any).

    read() returns the joy-convention (axes, buttons) or None while no pad is connected; ``events`` collects
    "connected <name>" / "disconnected <name>" strings for the node to log.
    """

    def __init__(self, dev_name: str = "", deadzone: float = 0.05, prefer_controller: bool = True):
        self.dev_name = dev_name
        self.deadzone = deadzone
        self.prefer_controller = prefer_controller
        self.joystick = None
        self.controller = None
        self.name = ""
        self.events: List[str] = []
        self._neutral: Optional[State] = None
        pygame.init()
        pygame.joystick.init()
        sdl_controller.init()
        for index in range(pygame.joystick.get_count()):
            if self._open(index):
                break

    @property
    def connected(self) -> bool:
        return self.joystick is not None

    @property
    def neutral(self) -> Optional[State]:
        """The released reading of the last pad opened (what to publish after an unplug)."""
        return self._neutral

    def _open(self, index: int) -> bool:
        joystick = pygame.joystick.Joystick(index)
        if self.dev_name and self.dev_name not in joystick.get_name():
            return False
        self.joystick, self.name = joystick, joystick.get_name()
        if self.prefer_controller and sdl_controller.is_controller(index):
            self.controller = sdl_controller.Controller(index)
        axes, buttons = self._reading()
        self._neutral = neutral_state(len(axes), len(buttons), self.controller is not None)
        self.events.append(f"connected {self.name} ({'GameController' if self.controller else 'raw'} mapping)")
        return True

    def _close(self):
        self.events.append(f"disconnected {self.name}")
        if self.controller is not None:
            self.controller.quit()
        self.joystick = self.controller = None

    def _handle_events(self):
        for event in pygame.event.get((pygame.JOYDEVICEADDED, pygame.JOYDEVICEREMOVED)):
            if event.type == pygame.JOYDEVICEREMOVED and self.connected \
                    and event.instance_id == self.joystick.get_instance_id():
                self._close()
            elif event.type == pygame.JOYDEVICEADDED and not self.connected:
                self._open(event.device_index)
        pygame.event.pump()
        pygame.event.clear()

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
        """Process hot-plug events, then the current (axes, buttons), or None when no pad is connected."""
        self._handle_events()
        return self._reading() if self.connected else None

    def rumble(self, strong: float, weak: float, duration_ms: int) -> bool:
        """Drive the motors (intensities in [0, 1]) for duration_ms; (0, 0) stops them.  False if unsupported."""
        if not self.connected:
            return False
        if strong == 0.0 and weak == 0.0:
            self.joystick.stop_rumble()
            return True
        return bool(self.joystick.rumble(strong, weak, duration_ms))

    def close(self):
        if self.connected:
            self._close()
        sdl_controller.quit()
        pygame.joystick.quit()
