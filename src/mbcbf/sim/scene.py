"""The scene the simulated sensors see: vertical cylinders and wall panels, and rays cast against them.

A ray from origin o in direction d (world frame) hits cylinder (c, r, height) at the smallest s > 0
with |o_xy + s d_xy - c| = r and 0 <= o_z + s d_z <= height; the ground z = 0 at s = -o_z / d_z.
A wall (``Panel``: a vertical rectangle over the segment p1 p2, from the ground to its height; the
walls and box edges of an mbcbf.maps.Map, ``panels_from_map``) is hit at the smallest s > 0 with
o_xy + s d_xy = p1 + a (p2 - p1), 0 <= a <= 1 and 0 <= o_z + s d_z <= height.  The sensors themselves
(cameras, laser, noise): mbcbf.sim.sensors, which re-exports every name here.
"""
import math
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from ..config import FromDict, check_finite


@dataclass(frozen=True)
class Cylinder(FromDict):
    """A vertical cylinder of the scene: centre (x, y) at t = 0 [m], velocity [m/s], radius and height [m]."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    radius: float = 0.15
    height: float = 1.0

    def __post_init__(self):
        check_finite("Cylinder", self, ("x", "y", "vx", "vy", "radius", "height"))
        if self.radius <= 0 or self.height <= 0:
            raise ValueError(f"Cylinder radius and height must be > 0; got {self.radius!r}, {self.height!r}")

    def centre(self, t: float) -> np.ndarray:
        """Centre at time t [s], shape (2,)."""
        return np.array([self.x + self.vx * t, self.y + self.vy * t])


@dataclass(frozen=True)
class Panel(FromDict):
    """A vertical wall over the segment (x1, y1)-(x2, y2) [m], from the ground to ``height`` [m]; static."""

    x1: float
    y1: float
    x2: float
    y2: float
    height: float = 2.0

    def __post_init__(self):
        check_finite("Panel", self, ("x1", "y1", "x2", "y2", "height"))
        if self.height <= 0 or math.hypot(self.x2 - self.x1, self.y2 - self.y1) < 1e-3:
            raise ValueError(f"Panel needs a height > 0 and a length >= 1 mm; got {self!r}")


def panels_from_map(the_map) -> List[Panel]:
    """The walls and box edges of an mbcbf.maps.Map as Panels (their heights from the map)."""
    return [Panel(w.segment.x1, w.segment.y1, w.segment.x2, w.segment.y2, w.height) for w in the_map.all_walls()]


def cylinders_from_map(the_map) -> List[Cylinder]:
    """The discs of an mbcbf.maps.Map as Cylinders (physical radius, no margin; positions at t = 0)."""
    return [Cylinder(d.x, d.y, d.vx, d.vy, d.radius, d.height) for d in the_map.discs]


def cast(origin, dirs, centres, radii, heights, ground: bool = True, panels: Sequence[Panel] = ()) -> np.ndarray:
    """Range to the first hit of each ray (inf for none), shape (N,).

    origin (3,) and dirs (N, 3) unit vectors in the world frame; centres (M, 2), radii (M,),
    heights (M,) of the cylinders at the time of the measurement; ``panels`` the walls.
    """
    o = np.asarray(origin, dtype=float)
    d = np.asarray(dirs, dtype=float).reshape(-1, 3)
    best = np.full(d.shape[0], np.inf)
    if ground:
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(d[:, 2] < -1e-12, -o[2] / d[:, 2], np.inf)
        best = np.minimum(best, np.where(s > 0, s, np.inf))
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    for (cx, cy), r, hgt in zip(np.asarray(centres, dtype=float).reshape(-1, 2), radii, heights):
        ox, oy = o[0] - cx, o[1] - cy
        b = d[:, 0] * ox + d[:, 1] * oy
        c0 = ox * ox + oy * oy - r * r
        disc = b * b - a * c0
        hit = (disc >= 0) & (a > 1e-12)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(hit, (-b - np.sqrt(np.where(hit, disc, 0.0))) / np.where(a > 1e-12, a, 1.0), np.inf)
        if c0 < 0:  # origin inside the cylinder: everything is blocked at zero range
            s = np.zeros_like(s)
        with np.errstate(invalid="ignore"):
            z = o[2] + s * d[:, 2]
        s = np.where((s > 0) & (z >= 0) & (z <= hgt), s, np.inf)
        best = np.minimum(best, s)
    for p in panels:
        best = np.minimum(best, _panel_range(o, d, p))
    return best


def _panel_range(o, d, p: Panel) -> np.ndarray:
    """Range along each ray to the panel p (inf for a miss), shape (N,): o_xy + s d_xy = p1 + a e."""
    ex, ey = p.x2 - p.x1, p.y2 - p.y1
    wx, wy = p.x1 - o[0], p.y1 - o[1]
    denom = d[:, 0] * ey - d[:, 1] * ex  # cross(d_xy, e); 0 for rays parallel to the wall (or vertical)
    ok = np.abs(denom) > 1e-12
    safe = np.where(ok, denom, 1.0)
    s = (wx * ey - wy * ex) / safe  # cross(w, e) / cross(d, e)
    a = (wx * d[:, 1] - wy * d[:, 0]) / safe  # cross(w, d) / cross(d, e)
    z = o[2] + s * d[:, 2]
    hit = ok & (s > 0) & (a >= 0) & (a <= 1) & (z >= 0) & (z <= p.height)
    return np.where(hit, s, np.inf)


def panels_within(panels: Sequence[Panel], o, reach: float) -> List[Panel]:
    """The panels some point of which lies within ``reach`` of o in the plane: a farther one returns nothing
    the sensor keeps (returns beyond range_max are dropped), so casting against it is skipped."""
    out = []
    for p in panels:
        ex, ey = p.x2 - p.x1, p.y2 - p.y1
        a = min(max(((o[0] - p.x1) * ex + (o[1] - p.y1) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        if math.hypot(o[0] - p.x1 - a * ex, o[1] - p.y1 - a * ey) <= reach:
            out.append(p)
    return out


def scene_arrays(scene: Sequence[Cylinder], t: float):
    if not scene:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0)
    return (np.array([c.centre(t) for c in scene]), np.array([c.radius for c in scene]),
            np.array([c.height for c in scene]))


def true_h(state, scene: Sequence[Cylinder], t: float, buffer: float) -> float:
    """Ground-truth h: min over cylinders of |p - c(t)| - (radius + buffer) [m]; +inf without any."""
    p = np.asarray(state, dtype=float)[:2]
    return min((float(np.hypot(*(p - c.centre(t)))) - c.radius - buffer for c in scene), default=math.inf)
