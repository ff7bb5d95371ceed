"""Obstacles: discs moving at constant velocity and static line segments (walls, box edges).

Both are packed into one float array of shape (n_obs, 7) with the columns OX, OY, OVX, OVY, OR, OX2, OY2:
a disc is the zero-length segment from (x, y) to itself; a segment runs from (OX, OY) to (OX2, OY2) and
does not move.  R (OR) is the clearance kept from the disc's centre or the segment's line.  Both are one
primitive, a capsule: the distance from a point to the segment [a + v s, b + v s] minus R, with the closest
point c on it (``closest_point``); n = (p - c)/|p - c|, dh/dp = n, dh/ds = -n . v.  With the robot's
footprint (mbcbf.footprint: circles k at p_k = p + d_k q(theta), radii r_k)

    h(x) = min_{k, j} dist(p_k, obstacle_j(t)) - R_j - r_k,   dh/dtheta = n . d_k r(theta).

``nearest_point`` / ``barrier`` are the one Python-side h and nearest obstacle point; ``nearest`` and
``obstacle_h`` are the kernels', both minima of ``circle_h``, the one formula of h for a (circle, obstacle)
pair.  Kernels needing every h_j (h_each, mbcbf.flow.constraint_rows, mbcbf.backups.stop.h3_pair) loop over
the pairs and call circle_h: an inlined obstacle_h (a callee with a loop) per obstacle costs more (nearest).
"""
import math
from dataclasses import dataclass
from functools import cached_property
from typing import Optional, Sequence

import numpy as np
from numba import njit

from .config import check_finite
from .footprint import N_BASE_PARAMS, Footprint, kernel_params

# Column layout of the packed obstacle array, shape (n_obs, N_COLS).  A disc has OX2, OY2 = OX, OY.
OX, OY, OVX, OVY, OR, OX2, OY2 = range(7)
N_COLS = 7
MIN_SEGMENT_LENGTH = 1e-3  # [m]: a shorter segment is refused (a zero-length "wall" is a typo, not a disc)


@dataclass(frozen=True)
class Obstacle:
    """Cylinder with centre (x, y) [m], velocity (vx, vy) [m/s] and radius [m] (buffer included)."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    radius: float = 0.6

    def __post_init__(self):
        check_finite("Obstacle", self, ("x", "y", "vx", "vy", "radius"))
        if self.radius <= 0:
            raise ValueError(f"Obstacle.radius must be > 0; got {self.radius!r}")

    @cached_property
    def packed_row(self) -> tuple:
        """Its row of the packed array (pack), made on first use and kept: a disc is the zero-length segment at
        its centre.  Not set in __post_init__: the ROS decoders fill checked obstacles without running it."""
        return (self.x, self.y, self.vx, self.vy, self.radius, self.x, self.y)

    def at(self, t: float) -> "Obstacle":
        """The obstacle after t seconds of constant-velocity motion."""
        return Obstacle(self.x + self.vx * t, self.y + self.vy * t, self.vx, self.vy, self.radius)

    def to_dict(self) -> dict:
        return {"x": self.x, "y": self.y, "vx": self.vx, "vy": self.vy, "radius": self.radius}


@dataclass(frozen=True)
class Segment:
    """A static line segment from (x1, y1) to (x2, y2) [m], e.g. a wall or a box edge; ``margin`` [m] is the
    clearance kept from it (as a disc's radius)."""

    x1: float
    y1: float
    x2: float
    y2: float
    margin: float = 0.0

    def __post_init__(self):
        check_finite("Segment", self, ("x1", "y1", "x2", "y2", "margin"))
        if self.margin < 0:
            raise ValueError(f"Segment.margin must be >= 0; got {self.margin!r}")
        if self.length < MIN_SEGMENT_LENGTH:
            raise ValueError(f"Segment from ({self.x1}, {self.y1}) to ({self.x2}, {self.y2}) has length "
                             f"{self.length:.3g} m < {MIN_SEGMENT_LENGTH} m")

    @cached_property
    def packed_row(self) -> tuple:
        """Its row of the packed array (pack), made on first use and kept (as Obstacle.packed_row)."""
        return (self.x1, self.y1, 0.0, 0.0, self.margin, self.x2, self.y2)

    @property
    def length(self) -> float:
        return math.hypot(self.x2 - self.x1, self.y2 - self.y1)

    def at(self, t: float) -> "Segment":
        """The segment after t seconds: it does not move."""
        return self

    def to_dict(self) -> dict:
        return {"x1": self.x1, "y1": self.y1, "x2": self.x2, "y2": self.y2, "margin": self.margin}


def pack(obstacles: Sequence) -> np.ndarray:
    """Discs (Obstacle) and segments (Segment) as a float array, shape (n_obs, N_COLS), in the given order."""
    flat = []
    for i, o in enumerate(obstacles):
        if not isinstance(o, (Obstacle, Segment)):
            raise TypeError(f"obstacles[{i}] must be an Obstacle or a Segment; got {type(o).__name__}")
        flat.extend(o.packed_row)
    return np.array(flat, dtype=float).reshape(len(flat) // N_COLS, N_COLS)  # one conversion of a flat list


# ---------------------------------------------------------------- h and the nearest obstacle point (kernels)
@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def closest_point(px, py, s, obs, j):
    """The point of obstacle j's core nearest to (px, py) at time s, as (cx, cy, interior).

    The core is the segment [a + v s, b + v s] with a = (OX, OY), b = (OX2, OY2), v = (OVX, OVY): a
    disc's centre (a = b) or a wall.  ``interior``: c lies strictly inside a segment, where
    n = (p - c)/|p - c| is the segment's constant normal (dn/dp = 0); elsewhere c is an end point or a
    disc's centre and dn/dp = (I - n n^T)/|p - c|.  The one closest-point routine of the stack.
    """
    ax = obs[j, OX] + obs[j, OVX] * s
    ay = obs[j, OY] + obs[j, OVY] * s
    ex, ey = obs[j, OX2] - obs[j, OX], obs[j, OY2] - obs[j, OY]
    ee = ex * ex + ey * ey
    if ee > 0.0:
        t = ((px - ax) * ex + (py - ay) * ey) / ee
        if t >= 1.0:
            return ax + ex, ay + ey, False
        if t > 0.0:
            return ax + t * ex, ay + t * ey, True
    return ax, ay, False


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def n_circles(params):
    """K, the footprint's circle count in the kernels' parameter vector (mbcbf.footprint.kernel_params)."""
    return int(params[N_BASE_PARAMS]) if params.shape[0] > N_BASE_PARAMS else 1


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def circle(params, k):
    """(offset d_k [m], radius r_k [m]) of footprint circle k; (0, 0) for a 3-vector (the point robot)."""
    if params.shape[0] > N_BASE_PARAMS:
        return params[N_BASE_PARAMS + 1 + 2 * k], params[N_BASE_PARAMS + 2 + 2 * k]
    return 0.0, 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def circle_h(X, c, s, obs, params, j, k):
    """h_kj = |p_k - c_kj| - R_j - r_k of footprint circle k and obstacle j at time X[3], with (c, s) =
    (cos, sin) of X[2]: (h, dx, dy, dist, interior), (dx, dy) = p_k - c_kj and dist its length.  The one
    formula of h; obstacle_h and nearest are its minima (no loop here: see nearest)."""
    d, r = circle(params, k)
    px, py = X[0] + d * c, X[1] + d * s
    cx, cy, inner = closest_point(px, py, X[3], obs, j)
    dx, dy = px - cx, py - cy
    dist = math.sqrt(dx * dx + dy * dy)
    return dist - obs[j, OR] - r, dx, dy, dist, inner


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def min_circle_h(X, c, s, obs, params, j, n_k):
    """min over the n_k footprint circles of circle_h's h for obstacle j (the value only: h_each, and the
    nearest-pair budget and group minima of mbcbf.reach)."""
    best = np.inf
    for k in range(n_k):
        h = circle_h(X, c, s, obs, params, j, k)[0]
        if h < best:
            best = h
    return best


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def obstacle_h(X, c, s, obs, params, j):
    """h_j(X) = min_k |p_k - c_kj| - R_j - r_k at time X[3], with (c, s) = (cos, sin) of X[2].

    Returns (h, dx, dy, dist, k, interior) of the nearest circle k: (dx, dy) = p_k - c_kj, its length
    dist, and whether c_kj is interior to a segment (see closest_point).
    """
    best_h, bdx, bdy, bdist, bk, binner = np.inf, 0.0, 0.0, 0.0, 0, False
    for k in range(n_circles(params)):
        h, dx, dy, dist, inner = circle_h(X, c, s, obs, params, j, k)
        if h < best_h:
            best_h, bdx, bdy, bdist, bk, binner = h, dx, dy, dist, k, inner
    return best_h, bdx, bdy, bdist, bk, binner


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def nearest(X, obs, params):
    """The obstacle j with the smallest h_j at X (time X[3]): (j, h, dx, dy, dist, k, interior) as obstacle_h.

    One loop over the (obstacle, circle) pairs, j-major with strict <, so the pair is obstacle_h's minimum of
    the first minimal obstacle.  It does not call obstacle_h per obstacle: an inlined callee holding a loop
    cost about 130 ns per obstacle on each call (the flows call nearest at every RK4 stage), against about
    10 ns for this loop (issue 20).
    """
    c, s = math.cos(X[2]), math.sin(X[2])
    bj, bh, bdx, bdy, bdist, bk, binner = 0, np.inf, 0.0, 0.0, 0.0, 0, False
    for j in range(obs.shape[0]):
        for k in range(n_circles(params)):
            h, dx, dy, dist, inner = circle_h(X, c, s, obs, params, j, k)
            if h < bh:
                bj, bh, bdx, bdy, bdist, bk, binner = j, h, dx, dy, dist, k, inner
    return bj, bh, bdx, bdy, bdist, bk, binner


@njit(cache=True)
def h_each(states, times, obs, params):
    """h_j at each (states[i, :3], times[i]), shape (N, n_obs): obstacle_h's minimum over the circles, through the
    inlined min_circle_h (value only; not a call of obstacle_h per obstacle: see nearest)."""
    out = np.empty((states.shape[0], obs.shape[0]))
    X = np.zeros(4)
    n_k = n_circles(params)
    for i in range(states.shape[0]):
        X[0], X[1], X[2], X[3] = states[i, 0], states[i, 1], states[i, 2], times[i]
        c, s = math.cos(X[2]), math.sin(X[2])
        for j in range(obs.shape[0]):
            out[i, j] = min_circle_h(X, c, s, obs, params, j, n_k)
    return out


@njit(cache=True)
def _nearest_at(X, obs, params):
    return nearest(X, obs, params)


@dataclass(frozen=True)
class NearestPoint:
    """The nearest (footprint circle, obstacle) pair at one state and time."""

    index: int  # j: the obstacle, in the given order
    circle: int  # k: the footprint circle (0 for the point robot)
    h: float  # h(x) = |centre - point| - clearance [m]
    point: np.ndarray  # c: the nearest point of obstacle j's core (a disc's centre, a point of a segment), (2,)
    centre: np.ndarray  # p_k: the circle's centre (the robot's position for the point robot), (2,)
    clearance: float  # R_j + r_k: the obstacle's radius or margin plus the circle's radius [m]
    velocity: np.ndarray  # v_j, the obstacle's velocity (0 for a segment), (2,)
    interior: bool  # c lies inside a segment (not an end point, not a disc's centre)

    @property
    def normal(self) -> np.ndarray:
        """n = (p_k - c)/|p_k - c|, shape (2,); zero when they coincide."""
        d = self.centre - self.point
        dist = float(np.hypot(d[0], d[1]))
        return d / dist if dist > 0.0 else np.zeros(2)


def as_packed(obstacles) -> np.ndarray:
    """``obstacles`` as the packed array: a packed array (shape (n, N_COLS), finite) as it is (C-contiguous
    float, not copied when it already is), Obstacle/Segment objects through ``pack``.  A caller that keeps
    the packed array (mbcbf.ros.sources.ObstacleSources) packs once per change instead of once per call."""
    if isinstance(obstacles, np.ndarray):
        if obstacles.ndim != 2 or obstacles.shape[1] != N_COLS:
            raise ValueError(f"a packed obstacle array has shape (n, {N_COLS}); got {obstacles.shape}")
        arr = np.ascontiguousarray(obstacles, dtype=float)
        if not np.isfinite(arr).all():
            raise ValueError("a packed obstacle array must be finite")
        return arr
    return pack(obstacles)


def _footprint_params(footprint) -> np.ndarray:
    return np.zeros(N_BASE_PARAMS) if footprint is None else kernel_params(0.0, 0.0, 0.0, footprint)


def nearest_point(state, obstacles, t: float = 0.0, footprint: Optional[Footprint] = None) -> Optional[NearestPoint]:
    """The nearest obstacle point at state [x, y(, theta)] and time t [s]; None without obstacles.

    The one Python-side function for h and the nearest obstacle (mbcbf.obstacles.closest_point inside):
    ``obstacles`` are Obstacle/Segment objects or a packed array (``pack``); ``footprint`` None is the
    point robot (then theta may be left out).
    """
    obs = as_packed(obstacles)
    if obs.shape[0] == 0:
        return None
    s = np.asarray(state, dtype=float).reshape(-1)
    theta = float(s[2]) if s.size >= 3 else 0.0
    if footprint is not None and s.size < 3:
        raise ValueError(f"a footprint needs the heading: state must be [x, y, theta]; got {state!r}")
    params = _footprint_params(footprint)
    X = np.array([s[0], s[1], theta, float(t)])
    j, h, dx, dy, _, k, inner = _nearest_at(X, obs, params)
    d, r = circle(params, k)
    centre = np.array([X[0] + d * math.cos(theta), X[1] + d * math.sin(theta)])
    return NearestPoint(int(j), int(k), float(h), centre - (dx, dy), centre, float(obs[j, OR] + r),
                        obs[j, OVX:OVY + 1].copy(), bool(inner))


def barrier(state, obstacles, t: float = 0.0, footprint: Optional[Footprint] = None) -> float:
    """h(x) = min_{k, j} dist(p_k, obstacle_j(t)) - R_j - r_k; +inf without obstacles (footprint None: the point)."""
    near = nearest_point(state, obstacles, t, footprint)
    return math.inf if near is None else near.h
