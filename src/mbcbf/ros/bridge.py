"""The GVR-Bot bridge logic behind nodes/gvrbot_bridge (no rospy).

Every tick (fixed ``rate``) the bridge sends one drive command:

- the latest safe command clamped to |v| <= v_max, |w| <= w_max;
- zero when the safe command is older than ``timeout`` (watchdog) or none came yet;
- zero while the e-stop is engaged; the e-stop latches until it is released explicitly;
- angular.z multiplied by ``angular_sign`` (+1 or -1: the drive computer's yaw convention);
- optionally the track speeds v_l = v - w s/2, v_r = v + w s/2 with s = slip * track_separation.

ROS 1 has no authentication: any node may publish on any topic.  The bridge therefore takes drive
commands only from the publishers named in ``command_sources`` (the filter node) and a release of
the e-stop only from ``estop_release_sources``; anyone may engage the e-stop.  The publisher is the
``callerid`` of the message's connection header, which a hostile node on the network can forge:
this keeps a stray or misconfigured node (a second teleop, a replayed bag) off the drive, it is
no protection against an attacker (docs/robot.md, "Security").
"""
import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

OK, WATCHDOG, ESTOP, NO_COMMAND = "ok", "watchdog", "estop", "no_command"
ANY_SOURCE = "*"  # in a source list: any publisher (insecure; tests and demos only)


class Refused(Exception):
    """A message from a publisher that may not send it (see the module docstring)."""


def source_list(name: str, value, empty: bool = False) -> Tuple[str, ...]:
    """A list of publisher names (callerids, or '*') as a tuple; ValueError naming ``name`` otherwise."""
    if isinstance(value, str) or not isinstance(value, Sequence) or (not value and not empty) \
            or not all(isinstance(s, str) and s for s in value):
        raise ValueError(f"{name} must be a {'' if empty else 'non-empty '}list of node names (or '*'); "
                         f"got {value!r}")
    return tuple(value)


@dataclass(frozen=True)
class BridgeConfig:
    """Params of the bridge (config/bridge.yaml)."""

    rate: float = 50.0  # drive command rate [Hz]
    timeout: float = 0.25  # watchdog: safe command older than this -> zero [s]
    v_max: float = 1.0  # |v| clamp [m/s]
    w_max: float = 1.5  # |w| clamp [rad/s]
    angular_sign: float = 1.0  # +1 or -1, multiplies angular.z sent to the drive computer
    track_separation: float = 0.42  # s, distance between the track centres [m]
    slip: float = 1.0  # multiplier on s for skid steering (> 1 when the tracks slip)
    publish_tracks: bool = False  # also publish [v_l, v_r]
    command_sources: Tuple[str, ...] = ("/safety_filter",)  # callerids whose safe commands are driven
    estop_release_sources: Tuple[str, ...] = ("/estop_panel",)  # callerids that may release the e-stop
    drive_topic: str = "/cmd_vel"  # the drive computer's geometry_msgs/Twist topic (launch/robot.launch sets it)

    def __post_init__(self):
        if not isinstance(self.drive_topic, str) or not self.drive_topic:
            raise ValueError(f"BridgeConfig.drive_topic must be a topic name; got {self.drive_topic!r}")
        for name in ("rate", "timeout", "v_max", "w_max", "track_separation", "slip"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"BridgeConfig.{name} must be a finite number > 0; got {value!r}")
        if self.angular_sign not in (1, -1) or isinstance(self.angular_sign, bool):
            raise ValueError(f"BridgeConfig.angular_sign must be 1 or -1; got {self.angular_sign!r}")
        if not isinstance(self.publish_tracks, bool):
            raise ValueError(f"BridgeConfig.publish_tracks must be true or false; got {self.publish_tracks!r}")
        for name in ("command_sources", "estop_release_sources"):
            object.__setattr__(self, name, source_list(f"BridgeConfig.{name}", getattr(self, name)))


def track_speeds(u, separation: float, slip: float = 1.0) -> Tuple[float, float]:
    """Left and right track speeds [m/s] of u = [v, w]: v -/+ w * slip * separation / 2."""
    half = 0.5 * slip * separation * float(u[1])
    return float(u[0]) - half, float(u[0]) + half


class Bridge:
    """Latest safe command + e-stop -> the drive command of one tick."""

    def __init__(self, config: BridgeConfig):
        self.config = config
        self.u_max = np.array([config.v_max, config.w_max])
        self._u = None  # (u (2,), receive time)
        self.estop = False

    def allowed(self, sources: Tuple[str, ...], source: str) -> bool:
        return ANY_SOURCE in sources or source in sources

    def on_command(self, u, t: float, source: str = ""):
        """A safe command from publisher ``source``; Refused unless it is in ``command_sources``."""
        if not self.allowed(self.config.command_sources, source):
            raise Refused(f"drive command from {source or 'an unknown publisher'!r} refused "
                          f"(command_sources: {list(self.config.command_sources)})")
        arr = np.asarray(u, dtype=float)
        if arr.shape != (2,) or not np.all(np.isfinite(arr)):
            raise ValueError(f"safe command must be 2 finite numbers [v, w]; got {u!r}")
        self._u = (arr, float(t))

    def on_estop(self, engaged: bool, source: str = ""):
        """True (from anyone) engages the e-stop; it stays engaged until a False from a release source."""
        if not engaged and self.estop and not self.allowed(self.config.estop_release_sources, source):
            raise Refused(f"e-stop release from {source or 'an unknown publisher'!r} refused "
                          f"(estop_release_sources: {list(self.config.estop_release_sources)})")
        self.estop = bool(engaged)

    def command(self, now: float) -> Tuple[np.ndarray, str]:
        """The physical (v, w) to drive, shape (2,), and why: ok, watchdog, estop or no_command."""
        if self.estop:
            return np.zeros(2), ESTOP
        if self._u is None:
            return np.zeros(2), NO_COMMAND
        u, t = self._u
        if now - t > self.config.timeout:
            return np.zeros(2), WATCHDOG
        return np.clip(u, -self.u_max, self.u_max), OK

    def drive(self, u: np.ndarray) -> np.ndarray:
        """What the drive computer gets: [v, angular_sign * w], shape (2,)."""
        return np.array([u[0], self.config.angular_sign * u[1]])

    def tracks(self, u: np.ndarray) -> Tuple[float, float]:
        return track_speeds(u, self.config.track_separation, self.config.slip)
