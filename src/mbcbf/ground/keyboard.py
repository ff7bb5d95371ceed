"""teleop_twist_keyboard's key bindings (Debian has no teleop_twist_keyboard), plus label keys.

    u i o      forward left / forward / forward right      q/z  all speeds x1.1 / x0.9
    j k l      turn left / stop / turn right               w/x  linear speed x1.1 / x0.9
    m , .      back right / back / back left               e/c  angular speed x1.1 / x0.9
    0 1 2      label backup k_b0 / k_b1 / k_b2             any other key: stop

As in teleop_twist_keyboard, "m" and "." reverse with w of the opposite sign to "u" and "o".
"""
from dataclasses import dataclass
from typing import Optional, Tuple

from ..config import FromDict, check_number

MOVE_BINDINGS = {"i": (1, 0), "o": (1, -1), "j": (0, 1), "l": (0, -1), "u": (1, 1), ",": (-1, 0),
                 ".": (-1, 1), "m": (-1, -1)}
SPEED_BINDINGS = {"q": (1.1, 1.1), "z": (0.9, 0.9), "w": (1.1, 1.0), "x": (0.9, 1.0), "e": (1.0, 1.1),
                  "c": (1.0, 0.9)}
LABEL_KEYS = {"0": 0, "1": 1, "2": 2}
HELP = __doc__.split("\n\n")[1]


@dataclass(frozen=True)
class KeyboardConfig(FromDict):
    """The keyboard teleop's params (nodes/teleop_keyboard; config/ground.yaml, section teleop_keyboard).
    speed_limit, turn_limit None: the filter's v_max, w_max (config/default.yaml, loaded into its namespace)."""

    speed: float = 0.5  # [m/s] initial forward speed per key
    turn: float = 1.0  # [rad/s] initial turn rate per key
    speed_limit: Optional[float] = None  # [m/s] cap of the speed keys (None: filter.v_max)
    turn_limit: Optional[float] = None  # [rad/s] cap of the turn keys (None: filter.w_max)
    repeat_rate: float = 20.0  # [Hz] cmd_vel_desired publish rate
    key_timeout: float = 0.6  # [s] no key for this long -> stop (0 = never)

    def __post_init__(self):
        for name in ("speed", "turn", "repeat_rate"):
            check_number("teleop_keyboard", name, getattr(self, name), strict=True)
        check_number("teleop_keyboard", "key_timeout", self.key_timeout)
        for name in ("speed_limit", "turn_limit"):
            if getattr(self, name) is not None:
                check_number("teleop_keyboard", name, getattr(self, name), strict=True)


@dataclass
class KeyAction:
    """What one key did: the new (v, w) command [m/s, rad/s] unless None, and a backup label unless None."""

    command: Optional[Tuple[float, float]] = None
    label: Optional[int] = None


class KeyTeleop:
    """speed [m/s] and turn [rad/s] per unit key direction, capped at speed_limit / turn_limit."""

    def __init__(self, speed: float = 0.5, turn: float = 1.0, speed_limit: float = 1.0, turn_limit: float = 1.5):
        if min(speed, turn, speed_limit, turn_limit) <= 0.0:
            raise ValueError(f"speeds and limits must be > 0; got {speed}, {turn}, {speed_limit}, {turn_limit}")
        self.speed_limit, self.turn_limit = speed_limit, turn_limit
        self.speed, self.turn = min(speed, speed_limit), min(turn, turn_limit)
        self.direction = (0, 0)

    @property
    def command(self) -> Tuple[float, float]:
        return self.direction[0] * self.speed, self.direction[1] * self.turn

    def press(self, key: str) -> KeyAction:
        if key in LABEL_KEYS:
            return KeyAction(label=LABEL_KEYS[key])
        if key in SPEED_BINDINGS:
            fs, ft = SPEED_BINDINGS[key]
            self.speed = min(self.speed_limit, self.speed * fs)
            self.turn = min(self.turn_limit, self.turn * ft)
        else:
            self.direction = MOVE_BINDINGS.get(key, (0, 0))
        return KeyAction(command=self.command)

    def timeout(self) -> Tuple[float, float]:
        """No key within key_timeout: stop."""
        self.direction = (0, 0)
        return self.command
