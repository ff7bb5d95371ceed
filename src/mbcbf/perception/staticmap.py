"""A local map of static structure in the fixed frame: which cells have been occupied for long.

Every laser return (in the filter's fixed frame) marks its ``cell`` x ``cell`` cell as hit at time t.  A
cell keeps the time of the first hit of its current occupancy; one not hit for ``forget`` seconds is
dropped (free again, its occupancy restarts).  A cell occupied for at least ``static_age`` seconds is
*static*.  Walls, furniture and a parked car become static; a car or a person that moves keeps
entering cells that were free a moment ago, so its returns are mostly off static cells.  A robot that
drives past a wall keeps hitting the same cells of the wall (the fixed frame does not move with it),
which is what tells a wall that slides with the sensor's view from motion in the world.

:meth:`StaticMap.static_fraction` gives, per group of points, the fraction that lie on a static cell
or next to one (3 x 3 neighbourhood: scan skew and pose error are a cell or so).  Sorted int64 keys,
numpy only.
"""
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..config import FromDict


@dataclass(frozen=True)
class StaticMapConfig(FromDict):
    """Parameters of the local static map (config/perception.yaml, section static_map)."""

    cell: float = 0.1  # cell size [m]
    static_age: float = 0.8  # a cell occupied for this long is static structure [s]
    forget: float = 2.5  # a cell not hit for this long is free again [s]

    def __post_init__(self):
        for name in ("cell", "static_age", "forget"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"StaticMapConfig.{name} must be a finite number > 0; got {value!r}")


def _keys(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    return (ix.astype(np.int64) << 32) + (iy.astype(np.int64) & 0xFFFFFFFF)


class StaticMap:
    """Cells hit by the returns, with the first and last hit of each (module docstring)."""

    def __init__(self, config: StaticMapConfig = StaticMapConfig()):
        self.config = config
        self.keys = np.zeros(0, dtype=np.int64)
        self.first = np.zeros(0)
        self.last = np.zeros(0)

    def _cells(self, xy: np.ndarray):
        c = np.floor(np.asarray(xy, dtype=float).reshape(-1, 2) / self.config.cell).astype(np.int64)
        return c[:, 0], c[:, 1]

    def add(self, xy: np.ndarray, t: float) -> None:
        """Mark the cells of points (n, 2) hit at t [s]; drop cells not hit for ``forget``."""
        alive = t - self.last <= self.config.forget
        self.keys, self.first, self.last = self.keys[alive], self.first[alive], self.last[alive]
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) == 0:
            return
        k = np.unique(_keys(*self._cells(xy)))
        pos = np.searchsorted(self.keys, k)
        found = pos < len(self.keys)
        found[found] = self.keys[pos[found]] == k[found]
        self.last[pos[found]] = t
        new = k[~found]
        at = pos[~found]
        self.keys = np.insert(self.keys, at, new)
        self.first = np.insert(self.first, at, t)
        self.last = np.insert(self.last, at, t)

    def static_cells(self, xy: np.ndarray, t: float) -> np.ndarray:
        """Per point (n, 2): on a static cell or next to one."""
        ix, iy = self._cells(xy)
        out = np.zeros(len(ix), dtype=bool)
        if len(self.keys) == 0 or len(ix) == 0:
            return out
        static = t - self.first >= self.config.static_age
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                k = _keys(ix + dx, iy + dy)
                pos = np.minimum(np.searchsorted(self.keys, k), len(self.keys) - 1)
                out |= (self.keys[pos] == k) & static[pos]
        return out

    def static_fraction(self, groups: Sequence[np.ndarray], t: float) -> np.ndarray:
        """Fraction (K,) of each group's points (n_k, 2) on static structure (1 for an empty group)."""
        if not groups:
            return np.zeros(0)
        sizes = np.array([len(g) for g in groups])
        on = self.static_cells(np.concatenate([np.asarray(g).reshape(-1, 2) for g in groups]), t)
        sums = np.add.reduceat(on.astype(float), np.concatenate([[0], np.cumsum(sizes)[:-1]])) if on.size else 0.0
        return np.where(sizes > 0, sums / np.maximum(sizes, 1), 1.0)
