"""Circular obstacles moving at constant velocity and the barrier h(x) = |p - p_o| - R_o."""
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numba import njit

# Column layout of the packed obstacle array, shape (n_obs, 5).
OX, OY, OVX, OVY, OR = range(5)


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


def pack(obstacles: Sequence[Obstacle]) -> np.ndarray:
    """Obstacles as a float array, shape (n_obs, 5): x, y, vx, vy, radius."""
    arr = np.empty((len(obstacles), 5))
    for i, o in enumerate(obstacles):
        if not isinstance(o, Obstacle):
            raise TypeError(f"obstacles[{i}] must be an Obstacle; got {type(o).__name__}")
        arr[i] = (o.x, o.y, o.vx, o.vy, o.radius)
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
