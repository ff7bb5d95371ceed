"""Joy -> Twist with teleop_twist_joy's parameters and deadman.

teleop_twist_joy (ros-teleop), written for plain numbers:

- ``axis_linear`` {x, y, z} and ``axis_angular`` {yaw, pitch, roll} pick Joy axes (an int means x / yaw);
  ``scale_linear``, ``scale_angular`` (and ``*_turbo``) scale them.  A missing or out-of-range axis gives 0.
- The turbo button (``enable_turbo_button`` >= 0) held: turbo scales.  Else the deadman
  ``enable_button`` held (or ``require_enable_button`` false): normal scales.  Else, once, a zero Twist
  ("when enable button is released, immediately send a single no-motion command") and then nothing.

The teleop shares its namespace with the pad driver and the label buttons (config/xbox.yaml): ``from_params``
rejects the near misses of its own keys by name (``enable_buton`` would silently make button 0, A, the
deadman); the node reads its params through mbcbf.ground.xbox, which also rejects keys of no section.
"""
import difflib
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Sequence, Tuple, Union

from ..config import check_number

LINEAR_KEYS = ("x", "y", "z")
ANGULAR_KEYS = ("roll", "pitch", "yaw")
TELEOP_KEYS = ("axis_linear", "scale_linear", "scale_linear_turbo", "axis_angular", "scale_angular",
               "scale_angular_turbo", "enable_button", "enable_turbo_button", "require_enable_button", "joy_timeout")
Twist6 = Tuple[Tuple[float, float, float], Tuple[float, float, float]]  # ((vx, vy, vz), (wx, wy, wz))
ZERO: Twist6 = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def _as_map(value: Union[int, float, Mapping], default_key: str, keys: Sequence[str], what: str) -> Dict[str, float]:
    if isinstance(value, Mapping):
        unknown = set(value) - set(keys)
        if unknown:
            raise ValueError(f"{what} has unknown keys {sorted(unknown)}; allowed {list(keys)}")
        return {k: value[k] for k in value}
    return {default_key: value}


@dataclass(frozen=True)
class TeleopConfig:
    """teleop_twist_joy's parameters; ``from_params`` accepts its YAML as is."""

    axis_linear: Dict[str, int] = field(default_factory=lambda: {"x": 1})
    scale_linear: Dict[str, float] = field(default_factory=lambda: {"x": 0.5})
    scale_linear_turbo: Dict[str, float] = field(default_factory=lambda: {"x": 1.0})
    axis_angular: Dict[str, int] = field(default_factory=lambda: {"yaw": 0})
    scale_angular: Dict[str, float] = field(default_factory=lambda: {"yaw": 0.5})
    scale_angular_turbo: Dict[str, float] = field(default_factory=dict)  # empty: same as scale_angular
    enable_button: int = 0
    enable_turbo_button: int = -1
    require_enable_button: bool = True
    joy_timeout: float = 0.5  # [s] no Joy for this long while driving -> one zero Twist (0 = no watchdog)

    @classmethod
    def from_params(cls, p: Mapping) -> "TeleopConfig":
        for key in p:
            near = difflib.get_close_matches(str(key), TELEOP_KEYS, n=1, cutoff=0.8)
            if key not in TELEOP_KEYS and near:
                raise ValueError(f"unknown teleop param {key!r}: did you mean {near[0]!r}? (config/xbox.yaml)")
        lin = {k: _as_map(p[k], "x", LINEAR_KEYS, k) for k in ("axis_linear", "scale_linear",
                                                               "scale_linear_turbo") if k in p}
        ang = {k: _as_map(p[k], "yaw", ANGULAR_KEYS, k) for k in ("axis_angular", "scale_angular",
                                                                  "scale_angular_turbo") if k in p}
        flat = {k: p[k] for k in ("enable_button", "enable_turbo_button", "require_enable_button", "joy_timeout")
                if k in p}
        cfg = cls(**lin, **ang, **flat)
        check_number("teleop_joy", "joy_timeout", cfg.joy_timeout)
        if cfg.enable_button < 0 and cfg.require_enable_button:
            raise ValueError(f"enable_button must be >= 0 when require_enable_button; got {cfg.enable_button}")
        return cfg


def _axis(axes: Sequence[float], axis_map: Mapping[str, int], scale_map: Mapping[str, float], key: str) -> float:
    if key not in axis_map or key not in scale_map:
        return 0.0
    index = int(axis_map[key])
    return float(axes[index]) * float(scale_map[key]) if 0 <= index < len(axes) else 0.0


def _pressed(buttons: Sequence[int], index: int) -> bool:
    return 0 <= index < len(buttons) and bool(buttons[index])


def joy_to_twist(cfg: TeleopConfig, axes: Sequence[float], turbo: bool) -> Twist6:
    """The scaled Twist for one Joy reading (normal or turbo scales)."""
    lin_scale = cfg.scale_linear_turbo if turbo else cfg.scale_linear
    ang_scale = (cfg.scale_angular_turbo or cfg.scale_angular) if turbo else cfg.scale_angular
    linear = tuple(_axis(axes, cfg.axis_linear, lin_scale, k) for k in LINEAR_KEYS)
    angular = tuple(_axis(axes, cfg.axis_angular, ang_scale, k) for k in ANGULAR_KEYS)
    return linear, angular  # type: ignore[return-value]


class TeleopJoy:
    """The deadman state machine: ``step(axes, buttons)`` -> the Twist to publish, or None to publish nothing."""

    def __init__(self, cfg: TeleopConfig):
        self.cfg = cfg
        self.sent_disable_msg = False

    def step(self, axes: Sequence[float], buttons: Sequence[int]) -> Optional[Twist6]:
        cfg = self.cfg
        if cfg.enable_turbo_button >= 0 and _pressed(buttons, cfg.enable_turbo_button):
            self.sent_disable_msg = False
            return joy_to_twist(cfg, axes, turbo=True)
        if not cfg.require_enable_button or _pressed(buttons, cfg.enable_button):
            self.sent_disable_msg = False
            return joy_to_twist(cfg, axes, turbo=False)
        return self.stop()

    def stop(self) -> Optional[Twist6]:
        """Deadman released or input gone stale: a single zero Twist, then None."""
        if self.sent_disable_msg:
            return None
        self.sent_disable_msg = True
        return ZERO
