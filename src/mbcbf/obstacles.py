"""Obstacles: discs moving at constant velocity and static line segments (walls, box edges).

Both are packed into one float array of shape (n_obs, 7) with the columns OX, OY, OVX, OVY, OR, OX2, OY2:
a disc is the zero-length segment from (x, y) to itself; a segment runs from (OX, OY) to (OX2, OY2) and
does not move.  R (OR) is the clearance kept from the disc's centre or the segment's line.
h(x) = min_j dist(p, obstacle_j(t)) - R_j.
"""
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numba import njit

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
        for name in ("x", "y", "vx", "vy", "radius"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"Obstacle.{name} must be finite; got {value!r}")
        if self.radius <= 0:
            raise ValueError(f"Obstacle.radius must be > 0; got {self.radius!r}")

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
        for name in ("x1", "y1", "x2", "y2", "margin"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ValueError(f"Segment.{name} must be finite; got {value!r}")
        if self.margin < 0:
            raise ValueError(f"Segment.margin must be >= 0; got {self.margin!r}")
        if self.length < MIN_SEGMENT_LENGTH:
            raise ValueError(f"Segment from ({self.x1}, {self.y1}) to ({self.x2}, {self.y2}) has length "
                             f"{self.length:.3g} m < {MIN_SEGMENT_LENGTH} m")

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
    arr = np.empty((len(obstacles), N_COLS))
    for i, o in enumerate(obstacles):
        if isinstance(o, Obstacle):
            arr[i] = (o.x, o.y, o.vx, o.vy, o.radius, o.x, o.y)
        elif isinstance(o, Segment):
            arr[i] = (o.x1, o.y1, 0.0, 0.0, o.margin, o.x2, o.y2)
        else:
            raise TypeError(f"obstacles[{i}] must be an Obstacle or a Segment; got {type(o).__name__}")
    return arr


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def nearest(X, obs):
    """Index of the obstacle with the smallest h at X (time X[3])."""
    best, best_h = 0, np.inf
    for j in range(obs.shape[0]):
        dx = X[0] - (obs[j, OX] + obs[j, OVX] * X[3])
        dy = X[1] - (obs[j, OY] + obs[j, OVY] * X[3])
        h = math.sqrt(dx * dx + dy * dy) - obs[j, OR]
        if h < best_h:
            best, best_h = j, h
    return best


def barrier(state, obstacles: Sequence[Obstacle], t: float = 0.0) -> float:
    """h(x) = min_j |p - p_oj(t)| - R_j; +inf without obstacles."""
    p = np.asarray(state, dtype=float)[:2]
    return min(
        (float(np.hypot(*(p - (o.x + o.vx * t, o.y + o.vy * t)))) - o.radius for o in obstacles),
        default=math.inf,
    )


# ---------------------------------------------------------------- obstacles no flow can reach (issue 12)
SKIP_SLACK = 1e-6  # [m]: round-off allowance of the distance tests in reachable_flow


def reachable_flow(flow, x0, obs, params, horizon: float, n_samples: int, alpha: float):
    """A backup's flow on the obstacles that can matter within T: ``(obs_used, phi, S)``.

    Obstacles far from x0 are skipped exactly: the flow, its sensitivity, min h, h(x) and the QP
    (hence u) are the same as with every obstacle.  Any flow point (RK4 stages included) at time
    tau lies within v_max tau of p(x0), since |v| <= v_max, and obstacle j within |v_j| tau of its
    start, so with c_j = v_max + |v_j| and h_j = |p - p_j| - R_j at x0:

        h_j(tau) >= h_j - c_j tau   and   min_k h_k(tau) <= min_k (h_k + c_k T).

    1. Obstacle j with h_j - c_j T > min_k (h_k + c_k T) is never the nearest along any flow, so
       the controllers and the backup set (which use the nearest obstacle only) never see it:
       the flow computed without it is identical, and so are min h and h(x).
    2. Its QP rows are never live (see mbcbf.qp: a row some admissible u violates): for the
       unicycle (f = 0, S's time row [0, 0, 0, 1]) row i of obstacle j satisfies
       b <= -(|G_v| v_max + |G_w| w_max) whenever
       alpha (h_j - c_j tau_i) >= |S_i[:2, 3]| + |v_j| + sum_c |S_i[:2, :3] g_c(x0)| u_max_c,
       which is checked at its worst over i (the largest right side, tau_i = T).
       An obstacle of step 1 that fails this bound is put back (its rows might
       be live), so the skip stays exact even where the sensitivities are large.
    ``params = [v_max, w_max, eps]``; ``obs`` shape (n_obs, 5).  Rows keep their relative order,
    so QP row indices (``FilterResult.active``) refer to ``obs_used``.
    """
    # The usual case, no far obstacle, costs one kernel call returning a bool (no mask, no numpy
    # reduction on it: this runs for every backup of every step).
    if obs.shape[0] < 2 or not _any_far(x0, obs, params[0], horizon):
        return (obs,) + tuple(flow(x0, obs, params, horizon, n_samples))
    far = _far_mask(x0, obs, params[0], horizon)
    near = obs[~far]
    phi, sens = flow(x0, near, params, horizon, n_samples)
    back = _rows_may_live(x0, obs, far, sens, params, alpha, horizon)
    if back.any():
        near = obs[~(far & ~back)]
    return near, phi, sens



@njit(cache=True)
def _far_mask(x0, obs, v_max, horizon):
    """Obstacles that are never the nearest along any flow of length ``horizon`` from x0."""
    n = obs.shape[0]
    h0, c = np.empty(n), np.empty(n)
    upper = np.inf
    for j in range(n):
        h0[j] = math.hypot(x0[0] - obs[j, OX], x0[1] - obs[j, OY]) - obs[j, OR]
        c[j] = v_max + math.hypot(obs[j, OVX], obs[j, OVY])
        upper = min(upper, h0[j] + c[j] * horizon)
    far = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        far[j] = h0[j] - c[j] * horizon > upper + SKIP_SLACK
    return far


@njit(cache=True)
def _any_far(x0, obs, v_max, horizon):
    """Whether _far_mask marks any obstacle (the same test)."""
    return _far_mask(x0, obs, v_max, horizon).any()


@njit(cache=True)
def _rows_may_live(x0, obs, far, sens, params, alpha, horizon):
    """The far obstacles whose QP rows the bound of reachable_flow (step 2) cannot rule out.

    The bound is taken at its worst over the samples: with B = max_i (|S_i[:2, 3]| + sum_c
    |S_i[:2, :3] g_c| u_max_c), alpha (h_j - c_j T) >= B + |v_j| implies it at every tau_i <= T.
    """
    cth, sth = math.cos(x0[2]), math.sin(x0[2])
    worst = 0.0
    for i in range(sens.shape[0]):
        S = sens[i]
        gv0, gv1 = S[0, 0] * cth + S[0, 1] * sth, S[1, 0] * cth + S[1, 1] * sth  # S g_v, g_v = [c, s, 0]
        b = (math.hypot(S[0, 3], S[1, 3]) + math.hypot(gv0, gv1) * params[0]
             + math.hypot(S[0, 2], S[1, 2]) * params[1])  # S g_w, g_w = [0, 0, 1]
        if not b <= worst:  # NaN/inf sensitivities make every obstacle come back
            worst = b if b == b else np.inf
    back = np.zeros(obs.shape[0], dtype=np.bool_)
    for j in range(obs.shape[0]):
        if far[j]:
            speed = math.hypot(obs[j, OVX], obs[j, OVY])
            h0 = math.hypot(x0[0] - obs[j, OX], x0[1] - obs[j, OY]) - obs[j, OR]
            lhs = alpha * (h0 - (params[0] + speed) * horizon - SKIP_SLACK)
            back[j] = not lhs >= (worst + speed) * (1.0 + 1e-9) + SKIP_SLACK
    return back
