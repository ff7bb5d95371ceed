"""Geometry for the rviz markers (numpy only): tanh(h) dials, the driver's intermediate goal, colours.

A dial is a flat gauge in the xy plane of the "global" frame (readable in rviz's top-down view): a half
annulus from angle pi (value -1, left) to 0 (value +1, right), filled from the left up to the value.
"""
import math
from typing import Sequence, Tuple

import numpy as np

from ..model import intermediate_goal

RGBA = Tuple[float, float, float, float]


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
    """The path to the driver's intermediate goal x_g: mbcbf.model.intermediate_goal at each of steps + 1 times
    from 0 to ``horizon`` (T_g, the filter's filter.unblock.horizon) at the desired (v, w).  state: (x, y, theta).
    Returns the path, shape (steps + 1, 3); x_g is its last row.  NaN/inf in state, v or w: ValueError."""
    if horizon < 0.0 or steps < 1:
        raise ValueError(f"need horizon >= 0 and steps >= 1; got {horizon}, {steps}")
    values = [float(c) for c in state[:3]] + [float(v), float(w)]
    if not all(math.isfinite(c) for c in values):
        raise ValueError(f"intermediate goal needs a finite state and command; got {values}")
    return np.array([intermediate_goal(values[:3], (v, w), t) for t in np.linspace(0.0, horizon, steps + 1)])
