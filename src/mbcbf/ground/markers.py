"""Geometry for the rviz markers (numpy only): tanh(h) dials, the driver's intermediate goal, colours.

A dial is a flat gauge in the xy plane of the "global" frame (readable in rviz's top-down view): a half
annulus from angle pi (value -1, left) to 0 (value +1, right), filled from the left up to the value.
"""
import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from ..config import FromDict, check_number
from ..plant import intermediate_goal

RGBA = Tuple[float, float, float, float]


def _numbers(name: str, value: Any, size: int) -> Tuple[float, ...]:
    """``value`` as a tuple of ``size`` finite numbers; ValueError naming ``name`` otherwise."""
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        out = ()
    if len(out) != size or not all(math.isfinite(v) for v in out) or isinstance(value, (str, bytes)):
        raise ValueError(f"markers.{name} must be {size} finite numbers; got {value!r}")
    return out


@dataclass(frozen=True)
class MarkersConfig(FromDict):
    """The rviz display's params (nodes/markers; config/ground.yaml, section markers, where each is explained).
    x_g's horizon is the filter's filter.unblock.horizon, not a param here."""

    frame: str = "global"  # fixed frame of every marker
    rate: float = 10.0  # [Hz] MarkerArray publish rate
    lifetime: float = 0.5  # [s] a marker not renewed for this long disappears
    n_backups: int = 4  # backup flows subscribed: /mbcbf/backup_flow/k0 .. k{n-1}
    robot_length: float = 0.9  # [m] footprint drawn for the robot
    robot_width: float = 0.55  # [m]
    obstacle_buffer: float = 0.45  # [m] part of an obstacle's radius that is the robot's buffer
    static_obstacles: Tuple[Any, ...] = ()  # obstacles always drawn: {x, y, radius[, vx, vy]}
    static_obstacles_from: str = ""  # ... or, when static_obstacles is empty, the list in this param ("" = none)
    obstacle_sources: Optional[Tuple[str, ...]] = None  # None: the filter's (/safety_filter/obstacle_sources)
    goal_steps: int = 20  # integration points of the x_g path
    flow_colors: Tuple[RGBA, ...] = ((1.0, 0.5, 0.0, 1.0), (0.2, 0.8, 0.2, 1.0), (0.7, 0.3, 1.0, 1.0),
                                     (0.9, 0.15, 0.15, 1.0))  # RGBA per backup controller
    flow_width: float = 0.04  # [m] line width of an inactive flow
    dial_radius: float = 0.6  # [m] radius of the tanh(h) dial
    dial_offset: Tuple[float, float] = (-0.6, 1.9)  # [m] dial centre relative to the robot
    reward_offset: Tuple[float, float] = (1.6, 1.4)  # [m] reward bars' origin relative to the robot

    def __post_init__(self):
        for name in ("frame", "static_obstacles_from"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"markers.{name} must be a string; got {getattr(self, name)!r}")
        if not self.frame:
            raise ValueError("markers.frame must be a non-empty frame name; got ''")
        for name in ("rate", "robot_length", "robot_width", "flow_width", "dial_radius"):
            check_number("markers", name, getattr(self, name), strict=True)
        for name in ("lifetime", "obstacle_buffer"):
            check_number("markers", name, getattr(self, name))
        for name in ("n_backups", "goal_steps"):
            check_number("markers", name, getattr(self, name), low=1, integer=True)
        if isinstance(self.static_obstacles, (str, bytes)) or not isinstance(self.static_obstacles, (list, tuple)):
            raise ValueError(f"markers.static_obstacles must be a list of {{x, y, radius}}; "
                             f"got {self.static_obstacles!r}")
        object.__setattr__(self, "static_obstacles", tuple(self.static_obstacles))
        if isinstance(self.flow_colors, (str, bytes)) or not isinstance(self.flow_colors, (list, tuple)) \
                or not self.flow_colors:
            raise ValueError(f"markers.flow_colors must be a list of RGBA; got {self.flow_colors!r}")
        object.__setattr__(self, "flow_colors", tuple(_numbers("flow_colors", c, 4) for c in self.flow_colors))
        object.__setattr__(self, "dial_offset", _numbers("dial_offset", self.dial_offset, 2))
        object.__setattr__(self, "reward_offset", _numbers("reward_offset", self.reward_offset, 2))


def dial_angle(value: float) -> float:
    """value in [-1, 1] (clipped) -> angle [rad] on the gauge: pi at -1, pi/2 at 0, 0 at +1."""
    return 0.5 * math.pi * (1.0 - float(np.clip(value, -1.0, 1.0)))


def arc_points(center: Sequence[float], radius: float, a0: float, a1: float, n: int) -> np.ndarray:
    """n >= 2 points on the circle around center (x, y, z) from angle a0 to a1; shape (n, 3)."""
    if n < 2 or radius <= 0.0:
        raise ValueError(f"need n >= 2 and radius > 0; got {n}, {radius}")
    a = np.linspace(a0, a1, n)
    c = np.asarray(center, dtype=float)
    return np.column_stack([c[0] + radius * np.cos(a), c[1] + radius * np.sin(a), np.full(n, c[2])])


def sector_triangles(center: Sequence[float], r_in: float, r_out: float, a0: float, a1: float,
                     n: int) -> np.ndarray:
    """An annular sector r_in..r_out between angles a0 and a1 as a TRIANGLE_LIST: shape (6 (n - 1), 3), 2
    triangles per step, each counter-clockwise seen from +z (rviz lights the front face; the back one is dark)."""
    if not 0.0 <= r_in < r_out:
        raise ValueError(f"need 0 <= r_in < r_out; got {r_in}, {r_out}")
    a0, a1 = min(a0, a1), max(a0, a1)
    outer = arc_points(center, r_out, a0, a1, n)
    inner = arc_points(center, r_in, a0, a1, n) if r_in > 0.0 else np.repeat([np.asarray(center, float)], n, 0)
    tris = [np.stack([inner[:-1], outer[:-1], outer[1:]], 1), np.stack([inner[:-1], outer[1:], inner[1:]], 1)]
    return np.concatenate(tris, axis=1).reshape(-1, 3)


def dial_color(value: float) -> RGBA:
    """Red at value <= 0 (at or past the boundary), through yellow at 0.5, to green at 1."""
    s = float(np.clip(value, 0.0, 1.0))
    return (min(1.0, 2.0 * (1.0 - s)), min(1.0, 2.0 * s), 0.0, 1.0)


def goal_path(state: Sequence[float], v: float, w: float, horizon: float, steps: int) -> np.ndarray:
    """The path to the driver's intermediate goal x_g: mbcbf.plant.intermediate_goal at each of steps + 1 times
    from 0 to ``horizon`` (T_g, the filter's filter.unblock.horizon) at the desired (v, w).  state: (x, y, theta).
    Returns the path, shape (steps + 1, 3); x_g is its last row.  NaN/inf in state, v or w: ValueError."""
    if horizon < 0.0 or steps < 1:
        raise ValueError(f"need horizon >= 0 and steps >= 1; got {horizon}, {steps}")
    values = [float(c) for c in state[:3]] + [float(v), float(w)]
    if not all(math.isfinite(c) for c in values):
        raise ValueError(f"intermediate goal needs a finite state and command; got {values}")
    return np.array([intermediate_goal(values[:3], (v, w), t) for t in np.linspace(0.0, horizon, steps + 1)])
