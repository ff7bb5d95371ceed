"""The robot's footprint: circles along its axis (no rospy, no numba).

Circle k sits at the offset d_k along the heading q(theta) = [cos, sin] from the robot's reference point p
and has the radius r_k, so its centre is p_k = p + d_k q(theta).  Against obstacles j (discs and segments,
mbcbf.obstacles) the barrier is

    h(x) = min_{k, j} dist(p_k, obstacle_j) - R_j - r_k,

with R_j the obstacle's own size plus its safety margin and r_k the robot's.  h depends on theta through
p_k: dh/dtheta = n . d_k r(theta), r = [-sin, cos], n the unit vector from the obstacle's nearest point to
p_k.

``Footprint()`` is the point robot (one circle of radius 0 at offset 0): the obstacles' radii then carry
the robot's size, as the paper's and this stack's scenarios do.  ``GVR_BOT`` covers the PackBot 510 hull
(about 0.89 m x 0.52 m, flippers stowed) with three circles (``Footprint.covering``): radius 0.30 at
offsets 0 and +-0.297 m, so 0.60 m wide side-on and 1.19 m long end-on.  (Circles of half the width,
0.26 at +-0.19, leave the hull's corners 0.10 m uncovered.)

The kernels (mbcbf.obstacles, mbcbf.flow, mbcbf.backups) read the footprint from the controller parameter
vector, ``kernel_params``: [v_max, w_max, eps, K, d_0, r_0, ..., d_{K-1}, r_{K-1}]; a vector of length 3
is the point robot.
"""
import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

N_BASE_PARAMS = 3  # v_max, w_max, eps come first in the kernels' parameter vector


@dataclass(frozen=True)
class Footprint:
    """Circles (offset along the heading [m], radius [m]), shape (K, 2) as a tuple of pairs."""

    circles: Tuple[Tuple[float, float], ...] = ((0.0, 0.0),)

    def __post_init__(self):
        try:
            circles = tuple((float(d), float(r)) for d, r in self.circles)
        except (TypeError, ValueError):
            raise ValueError(f"footprint must be a list of [offset, radius] pairs; got {self.circles!r}") from None
        if not circles:
            raise ValueError("footprint needs at least one circle")
        for d, r in circles:
            if not (math.isfinite(d) and math.isfinite(r)) or r < 0:
                raise ValueError(f"footprint circle [offset, radius] must be finite with radius >= 0; got {[d, r]}")
        object.__setattr__(self, "circles", circles)

    @classmethod
    def covering(cls, length: float, width: float, n: int) -> "Footprint":
        """n equal circles along the axis that cover a length x width rectangle centred on p [m]: circle i
        covers the i-th of n equal slices, centre at its middle, radius the slice's half-diagonal."""
        if not (length > 0 and width > 0) or n < 1:
            raise ValueError(f"covering needs length, width > 0 and n >= 1; got {length!r}, {width!r}, {n!r}")
        piece = length / n
        r = math.hypot(0.5 * piece, 0.5 * width)
        return cls(tuple((-0.5 * length + (i + 0.5) * piece, r) for i in range(n)))

    @property
    def offsets(self) -> np.ndarray:
        return np.array([d for d, _ in self.circles])

    @property
    def radii(self) -> np.ndarray:
        return np.array([r for _, r in self.circles])

    def centres(self, state) -> np.ndarray:
        """p_k = p + d_k q(theta) of state [x, y, theta], shape (K, 2)."""
        x, y, th = (float(s) for s in state[:3])
        return np.array([[x + d * math.cos(th), y + d * math.sin(th)] for d, _ in self.circles])

    def params(self) -> np.ndarray:
        """[K, d_0, r_0, ...]: the footprint's part of the kernels' parameter vector."""
        return np.array([float(len(self.circles))] + [v for c in self.circles for v in c])

    @property
    def reach(self) -> float:
        """max_k |d_k| + r_k [m]: how far the footprint extends from p."""
        return max(abs(d) + r for d, r in self.circles)


POINT = Footprint()
GVR_LENGTH, GVR_WIDTH = 0.89, 0.52  # PackBot 510 hull, flippers stowed [m]
GVR_BOT = Footprint.covering(GVR_LENGTH, GVR_WIDTH, 3)


def kernel_params(v_max: float, w_max: float, eps: float, footprint: Footprint = POINT,
                  extra: Sequence[float] = ()) -> np.ndarray:
    """The kernels' parameter vector [v_max, w_max, eps, K, d_0, r_0, ..., extra...], shape (4 + 2K + len(extra),):
    ``extra`` are a backup's own tunables (mbcbf.backups.sidestep reads its eight there)."""
    return np.concatenate([[v_max, w_max, eps], footprint.params(), np.asarray(extra, dtype=float)])
