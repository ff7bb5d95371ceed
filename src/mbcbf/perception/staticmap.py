"""A local map of static structure in the fixed frame: which cells have been occupied for long.

Every laser return (in the filter's fixed frame) marks its ``cell`` x ``cell`` cell as hit at time t.  A
cell keeps the time of the first hit of its current occupancy; one not hit for ``forget`` seconds is
dropped (free again, its occupancy restarts).  A cell occupied for at least ``static_age`` seconds is
*static*.  Walls, furniture and a parked car become static; a car or a person that moves keeps
entering cells that were free a moment ago, so its returns are mostly off static cells.  A robot that
drives past a wall keeps hitting the same cells of the wall (the fixed frame does not move with it),
which is what tells a wall that slides with the sensor's view from motion in the world.

Each cell also keeps its *owner*: the track whose detection's returns started its current occupancy
(-1: returns of no track, e.g. a wall's segments).  A car that stood still made its own cells static;
:meth:`StaticMap.static_owned` tells, per group, how much of its static support is only its own
(mbcbf.perception.tracker releases a track that drove off from the cells it made, see there).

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
    clouds: bool = True  # the depth cameras' clusters use (and teach) the map too, as the laser's (pipeline.Perception)

    def __post_init__(self):
        if not isinstance(self.clouds, bool):
            raise ValueError(f"StaticMapConfig.clouds must be true or false; got {self.clouds!r}")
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
        self.owner = np.zeros(0, dtype=np.int64)

    def _cells(self, xy: np.ndarray):
        c = np.floor(np.asarray(xy, dtype=float).reshape(-1, 2) / self.config.cell).astype(np.int64)
        return c[:, 0], c[:, 1]

    def add(self, xy: np.ndarray, t: float, owner=None) -> None:
        """Mark the cells of points (n, 2) hit at t [s]; drop cells not hit for ``forget``.  owner (n,):
        each point's track id (-1 or None: none); a new cell takes the owner of one of its points."""
        alive = t - self.last <= self.config.forget
        self.keys, self.first, self.last = self.keys[alive], self.first[alive], self.last[alive]
        self.owner = self.owner[alive]
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        own = np.full(len(xy), -1, dtype=np.int64) if owner is None else np.asarray(owner, dtype=np.int64).ravel()
        if len(own) != len(xy):
            raise ValueError(f"owner must have one id per point ({len(xy)}); got {len(own)}")
        good = np.isfinite(xy).all(axis=1)
        xy, own = xy[good], own[good]
        if len(xy) == 0:
            return
        k, first = np.unique(_keys(*self._cells(xy)), return_index=True)
        pos = np.searchsorted(self.keys, k)
        found = pos < len(self.keys)
        found[found] = self.keys[pos[found]] == k[found]
        self.last[pos[found]] = t
        new = k[~found]
        at = pos[~found]
        self.keys = np.insert(self.keys, at, new)
        self.first = np.insert(self.first, at, t)
        self.last = np.insert(self.last, at, t)
        self.owner = np.insert(self.owner, at, own[first][~found])

    def _neighbours(self, xy: np.ndarray, t: float):
        """Per point (n, 2) and each of the 9 cells around it: (9, n) static hit, (9, n) its owner (-1: none)."""
        ix, iy = self._cells(xy)
        if len(self.keys) == 0 or len(ix) == 0:
            return np.zeros((9, len(ix)), dtype=bool), np.full((9, len(ix)), -1, dtype=np.int64)
        d = np.array([-1, 0, 1])
        k = _keys((ix[None, :] + np.repeat(d, 3)[:, None]), (iy[None, :] + np.tile(d, 3)[:, None]))
        pos = np.minimum(np.searchsorted(self.keys, k), len(self.keys) - 1)
        hit = (self.keys[pos] == k) & (t - self.first[pos] >= self.config.static_age)
        return hit, np.where(hit, self.owner[pos], -1)

    def static_cells(self, xy: np.ndarray, t: float) -> np.ndarray:
        """Per point (n, 2): on a static cell or next to one."""
        return self._neighbours(xy, t)[0].any(axis=0)

    def static_fraction(self, groups: Sequence[np.ndarray], t: float) -> np.ndarray:
        """Fraction (K,) of each group's points (n_k, 2) on static structure (1 for an empty group)."""
        if not groups:
            return np.zeros(0)
        sizes = np.array([len(g) for g in groups])
        on = self.static_cells(np.concatenate([np.asarray(g).reshape(-1, 2) for g in groups]), t)
        sums = np.add.reduceat(on.astype(float), np.concatenate([[0], np.cumsum(sizes)[:-1]])) if on.size else 0.0
        return np.where(sizes > 0, sums / np.maximum(sizes, 1), 1.0)

    def static_owned(self, groups: Sequence[np.ndarray], t: float):
        """Per group of points (n_k, 2): (static fraction (K,), owner (K,), own fraction (K,)).  owner: the
        track that owns most of the static cells around the group's points (-1: none); own fraction: the
        share of the group's points whose static neighbours all belong to that owner (static only by the
        owner's own earlier returns)."""
        K = len(groups)
        if K == 0:
            return np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0)
        sizes = np.array([len(g) for g in groups])
        if sizes.sum() == 0:
            return np.ones(K), np.full(K, -1, dtype=np.int64), np.zeros(K)
        hit, own = self._neighbours(np.concatenate([np.asarray(g).reshape(-1, 2) for g in groups]), t)
        gid = np.repeat(np.arange(K), sizes)
        on = hit.any(axis=0)
        owner = np.full(K, -1, dtype=np.int64)
        sel = own >= 0
        if sel.any():  # per group, the most frequent owner (the smallest id of a tie)
            keys, counts = np.unique((np.broadcast_to(gid, own.shape)[sel] << 32) + own[sel], return_counts=True)
            g, o = keys >> 32, keys & 0xFFFFFFFF
            order = np.lexsort((-counts, g))
            head = np.concatenate([[True], g[order][1:] != g[order][:-1]])
            owner[g[order][head]] = o[order][head]
        other = (hit & (own != owner[gid][None, :])).any(axis=0)
        n = np.maximum(sizes, 1)
        frac = np.where(sizes > 0, np.bincount(gid, on, minlength=K) / n, 1.0)  # as static_fraction
        only = np.bincount(gid, on & ~other, minlength=K) / n
        return frac, owner, np.where(owner >= 0, only, 0.0)
