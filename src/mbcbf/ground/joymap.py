"""SDL pad readings -> the ROS joy node's conventions.

The joy node (joystick_drivers) publishes axes in [-1, 1] with stick up and stick left positive, triggers at
+1 when released and -1 when fully pressed, and the d-pad as two axes (left and up positive).  For an Xbox
360 pad under the Linux xpad driver its layout is (the layout written here for SDL GameControllers)::

    axes    0 left stick left/right   1 left stick up/down    2 LT
            3 right stick left/right  4 right stick up/down   5 RT
            6 d-pad left/right        7 d-pad up/down
    buttons 0 A  1 B  2 X  3 Y  4 LB  5 RB  6 back  7 start  8 guide  9 left stick  10 right stick

SDL reports stick axes with up and left negative (int16, -32768..32767), GameController triggers in 0..32767
and hats as (x, y) with right and up positive.
"""
import math
from dataclasses import dataclass
from typing import List, Sequence, Tuple

from ..config import FromDict, check_number

AXIS_MAX = 32767.0

# pygame.CONTROLLER_AXIS_* / CONTROLLER_BUTTON_* values (SDL_GameControllerAxis/Button), fixed by SDL's ABI.
SDL_AXIS = {"leftx": 0, "lefty": 1, "rightx": 2, "righty": 3, "lefttrigger": 4, "righttrigger": 5}
SDL_BUTTON = {"a": 0, "b": 1, "x": 2, "y": 3, "back": 4, "guide": 5, "start": 6, "leftstick": 7,
              "rightstick": 8, "leftshoulder": 9, "rightshoulder": 10, "dpup": 11, "dpdown": 12,
              "dpleft": 13, "dpright": 14}

# The joy node's Xbox layout: (kind, SDL name) per joy axis; "stick" axes are negated, "trigger" axes mapped
# 0..1 -> +1..-1, "dpad" axes are a (positive button, negative button) pair.
XBOX_AXES: Tuple[Tuple[str, object], ...] = (
    ("stick", "leftx"), ("stick", "lefty"), ("trigger", "lefttrigger"),
    ("stick", "rightx"), ("stick", "righty"), ("trigger", "righttrigger"),
    ("dpad", ("dpleft", "dpright")), ("dpad", ("dpup", "dpdown")),
)
XBOX_BUTTONS: Tuple[str, ...] = ("a", "b", "x", "y", "leftshoulder", "rightshoulder", "back", "start", "guide",
                                 "leftstick", "rightstick")


@dataclass(frozen=True)
class PadConfig(FromDict):
    """The pad driver's params (nodes/joystick; config/xbox.yaml, "joystick driver")."""

    dev_name: str = ""  # use the first pad whose SDL name contains this ("" = any pad)
    prefer_gamecontroller: bool = True  # SDL's GameController mapping (the layout above) when SDL knows the pad
    deadzone: float = 0.05  # stick deadzone as a fraction of full scale, in [0, 1)
    autorepeat_rate: float = 20.0  # [Hz] republish the unchanged state this often (0 = only on change)
    coalesce_interval: float = 0.001  # [s] publish a change at most this often
    poll_rate: float = 200.0  # [Hz] how often SDL is polled
    rescan_interval: float = 1.0  # [s] while no pad is open, scan SDL's device list at least this often
    rumble_duration: float = 1.0  # [s] each rumble command lasts this long unless renewed or stopped
    frame_id: str = "joy"  # header.frame_id of the Joy messages

    def __post_init__(self):
        for name in ("dev_name", "frame_id"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"joystick.{name} must be a string; got {getattr(self, name)!r}")
        if not isinstance(self.prefer_gamecontroller, bool):
            raise TypeError(f"joystick.prefer_gamecontroller must be true or false; got {self.prefer_gamecontroller!r}")
        for name in ("autorepeat_rate", "coalesce_interval", "rumble_duration"):
            check_number("joystick", name, getattr(self, name))
        for name in ("poll_rate", "rescan_interval"):
            check_number("joystick", name, getattr(self, name), strict=True)
        if check_number("joystick", "deadzone", self.deadzone) >= 1.0:
            raise ValueError(f"joystick.deadzone must be in [0, 1); got {self.deadzone!r}")


def apply_deadzone(value: float, deadzone: float) -> float:
    """The joy node's deadzone: 0 inside |value| <= deadzone, rescaled so that the output still spans [-1, 1]."""
    if not 0.0 <= deadzone < 1.0:
        raise ValueError(f"deadzone must be in [0, 1); got {deadzone}")
    magnitude = abs(value) - deadzone
    if magnitude <= 0.0:
        return 0.0
    return max(-1.0, min(1.0, (magnitude / (1.0 - deadzone)) * (1.0 if value > 0 else -1.0)))


def stick_axis(raw: float, deadzone: float) -> float:
    """SDL stick axis (int16, up/left negative) -> joy axis in [-1, 1], up/left positive.

    Clipped to [-1, 1]: at raw -32768 (int16 reaches one step further down than up) the joy node gives
    (32768 - 32767 dz) / (32767 (1 - dz)) = 1.00003 for dz = 0.05; here it is 1.0, as sensor_msgs/Joy's
    documented range and the teleop's scale (full stick = v_max) expect."""
    return apply_deadzone(-max(-1.0, raw / AXIS_MAX), deadzone)


def trigger_axis(raw: float) -> float:
    """SDL GameController trigger (0 released .. 32767 pressed) -> joy axis (+1 released .. -1 pressed)."""
    return 1.0 - 2.0 * min(1.0, max(0.0, raw / AXIS_MAX))


def hat_axes(hat: Tuple[int, int]) -> Tuple[float, float]:
    """SDL hat (x right +1, y up +1) -> joy axes (left/right with left positive, up/down with up positive)."""
    return float(-hat[0]), float(hat[1])


def xbox_state(sdl_axes: Sequence[float], sdl_buttons: Sequence[bool], deadzone: float
               ) -> Tuple[List[float], List[int]]:
    """SDL GameController readings -> the joy node's Xbox layout.

    sdl_axes: shape (6,), raw int values indexed by SDL_AXIS; sdl_buttons: shape (15,), indexed by SDL_BUTTON.
    Returns (axes, buttons), lengths 8 and 11.
    """
    if len(sdl_axes) < len(SDL_AXIS) or len(sdl_buttons) < len(SDL_BUTTON):
        raise ValueError(f"need {len(SDL_AXIS)} axes and {len(SDL_BUTTON)} buttons; got "
                         f"{len(sdl_axes)} and {len(sdl_buttons)}")
    axes = []
    for kind, name in XBOX_AXES:
        if kind == "stick":
            axes.append(stick_axis(sdl_axes[SDL_AXIS[name]], deadzone))
        elif kind == "trigger":
            axes.append(trigger_axis(sdl_axes[SDL_AXIS[name]]))
        else:
            plus, minus = name
            axes.append(float(bool(sdl_buttons[SDL_BUTTON[plus]])) - float(bool(sdl_buttons[SDL_BUTTON[minus]])))
    buttons = [int(bool(sdl_buttons[SDL_BUTTON[name]])) for name in XBOX_BUTTONS]
    return axes, buttons


def raw_state(axes: Sequence[float], buttons: Sequence[bool], hats: Sequence[Tuple[int, int]], deadzone: float
              ) -> Tuple[List[float], List[int]]:
    """A plain SDL joystick (no GameController mapping): every axis negated as by the joy node, hats appended
    as two axes each.  axes are pygame's floats in [-1, 1]."""
    out = [apply_deadzone(-max(-1.0, min(1.0, a)), deadzone) for a in axes]
    for hat in hats:
        out.extend(hat_axes(hat))
    return out, [int(bool(b)) for b in buttons]


def neutral_state(n_axes: int, n_buttons: int, xbox: bool) -> Tuple[List[float], List[int]]:
    """What a released pad reads: sticks 0, Xbox triggers at +1, no buttons.  Published on unplug."""
    axes = [0.0] * n_axes
    if xbox:
        for i, (kind, _) in enumerate(XBOX_AXES[:n_axes]):
            if kind == "trigger":
                axes[i] = 1.0
    return axes, [0] * n_buttons


class PublishGate:
    """When to publish a Joy, as the joy node decides: a change once coalesce_interval has passed since the
    last publication, and otherwise a repeat every 1/autorepeat_rate seconds (autorepeat_rate 0: only on
    change).

    Repeats run on a fixed schedule: each deadline is one period after the previous deadline (or after the
    last change published), not after the poll that happened to meet it, so polling at poll_rate delays
    single repeats by up to one poll period but never stretches the period (20 Hz stays 20 Hz, not 18-19 Hz).
    Deadlines a stalled loop missed altogether are skipped, not sent in a burst.
    """

    def __init__(self, autorepeat_rate: float, coalesce_interval: float):
        if autorepeat_rate < 0.0 or coalesce_interval < 0.0:
            raise ValueError(f"autorepeat_rate and coalesce_interval must be >= 0; got {autorepeat_rate}, "
                             f"{coalesce_interval}")
        self.period = 1.0 / autorepeat_rate if autorepeat_rate > 0.0 else math.inf
        self.coalesce_interval = coalesce_interval
        self.reset()

    def reset(self):
        """Forget the last publication (after an unplug): the next reading is published at once."""
        self._last_t = -math.inf
        self._last_state = None
        self._deadline = math.inf

    def should_publish(self, t: float, state: object) -> bool:
        """t: time [s]; state: any comparable reading.  Records a publication when it returns True."""
        if state != self._last_state and t - self._last_t >= self.coalesce_interval:
            self._deadline = t + self.period
        elif t >= self._deadline:
            # next deadline: the first one on this schedule after t (skips those a stall missed)
            self._deadline += self.period * (math.floor((t - self._deadline) / self.period) + 1)
        else:
            return False
        self._last_t, self._last_state = t, state
        return True
