"""The scripted pad driver: a simulated person at the pad, behind nodes/scripted_joy (no rospy).

A plan is a list of legs ``{intention, goal: [x, y], duration[, waypoints: [[x, y], ...]]}``
(mbcbf.sim.drivers intentions; the driver steers through the waypoints, then to the goal),
run one after the other and looped.  Each leg starts a fresh :class:`~mbcbf.sim.drivers.ScriptedDriver`
on a scenario from the robot's pose to the leg's goal, so the person "at the pad" reacts to where the
robot really is.  Its (v, w) is written as a Joy reading (sticks scaled back through the teleop
params, deadman held) and the label of each leg's intention is a press of that label's button.

:class:`StyledPad` drives the same plan in a :class:`~mbcbf.sim.driver_styles.DriverStyle` (the ``style`` param of
nodes/scripted_joy): the whole pad wrapped in a ``StyledDriver``, as the intention estimator's styled plan episodes
are (mbcbf.intention.training.data_families), so that collect.launch can record a bag of a held-out driver style:
pulse steering, reaction time, speed, deadman pauses (zero command) and the press timing (a late presser presses
``label_lag`` s after the leg began; an early one presses at the leg's start and moves ``-label_lag`` s later).
"""
import math
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..config import FromDict, check_number, from_mapping
from ..obstacles import Obstacle
from .config import SECTIONS, DriverParams
from .driver_styles import DriverStyle, StyledDriver
from .drivers import LABELS, make_driver
from .scenarios import Scenario


@dataclass(frozen=True)
class Leg:
    intention: str  # an mbcbf.sim.drivers intention (not change-mind: legs already change the mind)
    goal: Tuple[float, float]  # [m]
    duration: float  # [s]
    waypoints: Tuple[Tuple[float, float], ...] = ()  # [m], driven through before the goal

    def __post_init__(self):
        if self.intention not in LABELS:
            raise ValueError(f"leg intention must be one of {sorted(LABELS)}; got {self.intention!r}")
        if not 0 < self.duration < math.inf:
            raise ValueError(f"leg duration must be finite and > 0; got {self.duration!r}")

    @property
    def label(self) -> int:
        return LABELS[self.intention]


def legs_from(items: Sequence[Mapping[str, Any]]) -> List[Leg]:
    """Legs from a YAML list; ValueError naming the bad leg."""
    if not items:
        raise ValueError("the scripted driver needs at least one leg")
    out = []
    for i, item in enumerate(items):
        try:
            unknown = sorted(set(item) - {"intention", "goal", "duration", "waypoints"})
            if unknown:
                raise ValueError(f"unknown keys {unknown}")
            waypoints = tuple(tuple(float(c) for c in w) for w in item.get("waypoints") or ())
            if any(len(w) != 2 or not all(math.isfinite(c) for c in w) for w in waypoints):
                raise ValueError("waypoints must be finite [x, y] points")
            out.append(Leg(str(item["intention"]), tuple(float(g) for g in item["goal"]), float(item["duration"]),
                           waypoints))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"legs[{i}] needs intention, goal [x, y], duration and optional waypoints "
                             f"[[x, y], ...]; got {item!r} ({exc})") from exc
    return out


@dataclass(frozen=True)
class PadLayout:
    """Where the teleop node reads v and w and which buttons mean what (teleop_twist_joy names)."""

    axis_linear: int = 1
    scale_linear: float = 0.5
    axis_angular: int = 0
    scale_angular: float = 0.5
    enable_button: int = 0
    label_buttons: Tuple[int, ...] = (2, 3, 1)  # pad button per backup label
    n_axes: int = 8
    n_buttons: int = 11

    def joy(self, u, label: Optional[int]) -> Tuple[List[float], List[int]]:
        """(axes, buttons) that make teleop send u = [v, w] (sticks clipped to [-1, 1]), label pressed."""
        axes, buttons = [0.0] * self.n_axes, [0] * self.n_buttons
        axes[self.axis_linear] = float(np.clip(u[0] / self.scale_linear, -1.0, 1.0))
        axes[self.axis_angular] = float(np.clip(u[1] / self.scale_angular, -1.0, 1.0))
        if self.enable_button >= 0:
            buttons[self.enable_button] = 1
        if label is not None:
            buttons[self.label_buttons[label]] = 1
        return axes, buttons


class ScriptedPad:
    """``step(t, state) -> (u, label)``: the driver's (v, w) and the label pressed now (or None)."""

    def __init__(self, legs: Sequence[Leg], obstacles: Sequence[Obstacle], driver: DriverParams,
                 press_time: float = 0.3, seed: int = 0):
        self.legs, self.obstacles, self.params = list(legs), list(obstacles), driver
        self.press_time, self.seed = press_time, seed
        self.index, self.t_leg, self.driver, self.scenario = -1, 0.0, None, None

    def _start_leg(self, index: int, t: float, state) -> None:
        leg = self.legs[index % len(self.legs)]
        self.index, self.t_leg = index, t
        self.scenario = Scenario(start=tuple(state), obstacles=self.obstacles, goal=leg.goal, duration=leg.duration,
                                 name=f"leg{index}")
        self.driver = make_driver({"intention": leg.intention, "waypoints": [list(w) for w in leg.waypoints]},
                                  self.params, seed=self.seed + index)

    @property
    def leg(self) -> Leg:
        return self.legs[self.index % len(self.legs)]

    def step(self, t: float, state) -> Tuple[np.ndarray, Optional[int]]:
        if self.driver is None:
            self._start_leg(0, t, state)
        elif t - self.t_leg >= self.leg.duration:
            self._start_leg(self.index + 1, t, state)
        u = np.array(self.driver(t - self.t_leg, state, self.scenario))
        label = self.leg.label if t - self.t_leg < self.press_time else None
        return u, label


class _PadAsDriver:
    """A ScriptedPad as a driver callable with ``label(t)`` (the current leg's label), for StyledDriver."""

    def __init__(self, pad: ScriptedPad):
        self.pad = pad

    def reset(self, seed: Optional[int] = None) -> None:
        pass

    def __call__(self, t: float, state, scenario) -> Tuple[float, float]:
        u, _ = self.pad.step(t, state)
        return float(u[0]), float(u[1])

    def label(self, t: float) -> int:
        return self.pad.leg.label if self.pad.driver is not None else self.pad.legs[0].label


class StyledPad:
    """``step(t, state) -> (u, label)`` of a ScriptedPad driven in ``style`` (see the module docstring); the label
    button is held ``press_time`` s from each change of the label the styled driver presses."""

    def __init__(self, legs: Sequence[Leg], obstacles: Sequence[Obstacle], driver: DriverParams, style: DriverStyle,
                 press_time: float = 0.3, seed: int = 0):
        if style.arrival_ended:
            raise ValueError(f"scripted_joy: style {style.name!r} ends legs on arrival (arrival_ended), which the "
                             "scripted pad does not do: its legs end at their duration")
        self.style, self.press_time = style, press_time
        self.pad = ScriptedPad(legs, obstacles, style.params(driver), press_time, seed)
        self.driver = StyledDriver(_PadAsDriver(self.pad), style, seed=seed)
        self._label: Optional[int] = None
        self._since = 0.0

    def step(self, t: float, state) -> Tuple[np.ndarray, Optional[int]]:
        u = np.array(self.driver(t, state, None))
        label = int(self.driver.label(t))
        if label != self._label:
            self._label, self._since = label, t
        return u, (label if t - self._since < self.press_time else None)


def style_from(mapping: Optional[Mapping[str, Any]]) -> Optional[DriverStyle]:
    """A DriverStyle from the ``style`` param (its fields; unknown keys raise naming them), or None."""
    if mapping is None:
        return None
    if not isinstance(mapping, Mapping):
        raise ValueError(f"scripted_joy.style must be a mapping of DriverStyle fields; got {mapping!r}")
    return from_mapping(DriverStyle, mapping, what="style keys")


def make_pad(legs: Sequence[Leg], obstacles: Sequence[Obstacle], driver: DriverParams,
             style: Optional[DriverStyle] = None, press_time: float = 0.3, seed: int = 0):
    """The node's pad: a ScriptedPad, or a StyledPad when ``style`` is given."""
    if style is None:
        return ScriptedPad(legs, obstacles, driver, press_time, seed)
    return StyledPad(legs, obstacles, driver, style, press_time, seed)


def _pick(value, key: str, what: str):
    """teleop_twist_joy allows ``axis_linear: 1`` or ``axis_linear: {x: 1}``."""
    if isinstance(value, Mapping):
        if key not in value:
            raise ValueError(f"{what} needs a '{key}' entry; got {dict(value)!r}")
        return value[key]
    return value


def layout_from(params: Mapping[str, Any]) -> PadLayout:
    """PadLayout from teleop_twist_joy param names (axis_linear, scale_linear, axis_angular, scale_angular,
    enable_button) plus label_buttons, n_axes, n_buttons; missing keys keep the defaults."""
    kw = {}
    for name, key in (("axis_linear", "x"), ("scale_linear", "x"), ("axis_angular", "yaw"), ("scale_angular", "yaw")):
        if name in params:
            kw[name] = _pick(params[name], key, name)
    for name in ("enable_button", "n_axes", "n_buttons"):
        if name in params:
            kw[name] = int(params[name])
    if "label_buttons" in params:
        kw["label_buttons"] = tuple(int(b) for b in params["label_buttons"])
    layout = PadLayout(**kw)
    used = [layout.axis_linear, layout.axis_angular]
    if min(used) < 0 or max(used) >= layout.n_axes or layout.scale_linear == 0 or layout.scale_angular == 0:
        raise ValueError(f"pad layout has an axis outside 0..{layout.n_axes - 1} or a zero scale: {layout}")
    if max(layout.label_buttons + (layout.enable_button,)) >= layout.n_buttons or min(layout.label_buttons) < 0:
        raise ValueError(f"pad layout has a button outside 0..{layout.n_buttons - 1}: {layout}")
    return layout


MODES = ("joy", "twist")  # sensor_msgs/Joy through the teleop, or cmd_vel_desired + labels directly
LAYOUT_PARAMS = ("axis_linear", "scale_linear", "axis_angular", "scale_angular", "enable_button", "label_buttons",
                 "n_axes", "n_buttons")  # read by layout_from (config/xbox.yaml's names)


@dataclass(frozen=True)
class ScriptedJoyConfig(FromDict):
    """nodes/scripted_joy's own params (config/scripted_joy.yaml, where each is explained); its pad layout is
    ``layout_from``'s, its driver section ``driver`` (config/sim.yaml)."""

    mode: str = "joy"  # one of MODES
    rate: float = 50.0  # [Hz] publish rate
    start_delay: float = 2.0  # [s] wait this long after the first odometry (and the filter's first status) to drive
    wait_for_filter: bool = True  # start the plan's clock only once the safety filter publishes its first status
    press_time: float = 0.3  # [s] a label button is held this long at the start of each leg
    seed: int = 0  # seed of the drivers' noise (leg i uses seed + i)
    legs: Optional[Sequence[Mapping[str, Any]]] = None  # the plan (legs_from)
    driver: Optional[Mapping[str, Any]] = None  # DriverParams (config/sim.yaml, section driver)
    style: Optional[Mapping[str, Any]] = None  # a DriverStyle (mbcbf.sim.driver_styles) to drive the plan in

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"scripted_joy: mode must be one of {MODES}; got {self.mode!r}")
        check_number("scripted_joy", "rate", self.rate, strict=True)
        check_number("scripted_joy", "start_delay", self.start_delay)
        check_number("scripted_joy", "press_time", self.press_time)
        check_number("scripted_joy", "seed", self.seed, integer=True)
        if not isinstance(self.wait_for_filter, bool):
            raise ValueError(f"scripted_joy.wait_for_filter must be true or false; got {self.wait_for_filter!r}")
        if self.driver is not None and not isinstance(self.driver, Mapping):
            raise ValueError(f"scripted_joy.driver must be a mapping of DriverParams; got {self.driver!r}")
        style_from(self.style)  # a bad style is refused here, by name


def scripted_joy_config(params: Mapping[str, Any], foreign: Sequence[str] = ()) -> ScriptedJoyConfig:
    """ScriptedJoyConfig from the node's namespace, which the launch files fill with config/sim.yaml (its other
    sections are ignored), the pad layout (LAYOUT_PARAMS) and ``foreign``, the other keys of config/xbox.yaml
    (the node passes them); any other key raises ValueError naming it."""
    ignore = tuple(s for s in SECTIONS if s != "driver") + LAYOUT_PARAMS + tuple(foreign)
    return from_mapping(ScriptedJoyConfig, params, ignore=ignore, what="params")
