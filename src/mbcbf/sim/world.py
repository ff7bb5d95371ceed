"""The simulated plant: an exact unicycle under a zero-order hold, with optional lag and odometry noise.

Over one control period dt the command u = [v, w] is held.  Each of the ``substeps`` fine steps
advances the unicycle x' = v cos(theta), y' = v sin(theta), theta' = w exactly with
``mbcbf.plant.unicycle_step`` (a circular arc for a constant input), so without lag the result is
exact whatever ``substeps`` is.  With an actuation lag tau the applied input follows
u_a' = (u - u_a)/tau; it is updated exactly per fine step and held over that step.
Odometry noise is white Gaussian noise on what the driver and the filter see; the true state is
never perturbed.

``true_h`` is the ground truth the episodes record: the smallest clearance of the robot's body (its
footprint at the true state) to the discs and to the walls (segments).
"""
import math
from typing import Optional

import numpy as np

from ..footprint import POINT, Footprint
from ..geometry import wrap_angle
from ..obstacles import barrier
from ..plant import unicycle_step
from .config import SimConfig


def true_h(state, obstacles, t: float = 0.0, footprint: Optional[Footprint] = None) -> float:
    """Ground-truth h of the robot's body: min over its footprint's circles and the obstacles (discs and walls)
    of the clearance [m] (mbcbf.obstacles.barrier); +inf without obstacles.

    ``footprint`` is the robot's own shape -- the filter's (FilterConfig.footprint), so that h < 0 means the
    body touched an obstacle's margin; None (or the point footprint) is the robot's centre, whose obstacles'
    radii carry the robot's size (the paper's scenarios).
    """
    fp = None if footprint is None or footprint == POINT else footprint
    return barrier(state, obstacles, t, fp)


class World:
    """The robot's true state, stepped one control period at a time.

    ``step(u)`` applies u (2,) for ``dt`` and returns the new true state (3,); ``measure()`` is the
    odometry the driver and the filter see (true state plus noise when enabled).
    """

    def __init__(self, start, dt: float, config: Optional[SimConfig] = None, rng: Optional[np.random.Generator] = None):
        self.config = config if config is not None else SimConfig()
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be finite and > 0; got {dt!r}")
        self.dt = float(dt)
        self.state = np.array(start, dtype=float)
        if self.state.shape != (3,) or not np.all(np.isfinite(self.state)):
            raise ValueError(f"start must be 3 finite numbers [x, y, theta]; got {start!r}")
        self.u_applied = np.zeros(2)  # input currently reaching the tracks, shape (2,)
        self.rng = rng if rng is not None else np.random.default_rng(0)

    def step(self, u) -> np.ndarray:
        """Hold u = [v, w] for one control period; returns the true state, shape (3,)."""
        u = np.asarray(u, dtype=float)
        if u.shape != (2,) or not np.all(np.isfinite(u)):
            raise ValueError(f"u must be 2 finite numbers [v, w]; got {u!r}")
        n, tau = self.config.substeps, self.config.actuation_lag
        h = self.dt / n
        decay = math.exp(-h / tau) if tau > 0 else 0.0
        for _ in range(n):
            u_old = self.u_applied
            self.u_applied = u + (u_old - u) * decay  # exact first-order lag at the end of the fine step
            u_mean = u + (u_old - u) * (tau / h * (1.0 - decay) if tau > 0 else 0.0)  # its mean over the step
            self.state = unicycle_step(self.state, u_mean, h)
        self.state[2] = wrap_angle(self.state[2])
        return self.state.copy()

    def measure(self) -> np.ndarray:
        """Odometry: the true state plus white noise (none by default), shape (3,)."""
        c = self.config
        if c.odom_noise_xy == 0.0 and c.odom_noise_theta == 0.0:
            return self.state.copy()
        noise = self.rng.normal(0.0, 1.0, 3) * (c.odom_noise_xy, c.odom_noise_xy, c.odom_noise_theta)
        z = self.state + noise
        z[2] = wrap_angle(z[2])
        return z
