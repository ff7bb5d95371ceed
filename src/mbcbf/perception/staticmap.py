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
or next to one (3 x 3 neighbourhood: scan skew and pose error are a cell or so).  The cells are sorted int64
keys (x index in the high 32 bits, y in the low); the per-point lookups and the merge of a frame's cells run
compiled (numba), one pass each (test_perception_staticmap holds them to a plain dictionary of cells).
"""
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numba import njit

from ..config import FromDict


@dataclass(frozen=True)
class StaticMapConfig(FromDict):
    """Parameters of the local static map (config/perception.yaml, section static_map)."""

    cell: float = 0.1  # cell size [m]
    static_age: float = 0.8  # a cell occupied for this long is static structure [s]
    forget: float = 2.5  # a cell not hit for this long is free again [s]
    clouds: bool = False  # true: the depth cameras' clusters use (and teach) the map too (config/perception.yaml)
    segment_hold: float = 0.0  # camera segments out of view are held this long [s] (mbcbf.perception.segment_hold)
    hold_tolerance: float = 0.1  # ... while no segment of the frame lies within this of a held piece's middle (and
    # no detected circle within its radius + this) [m]

    def __post_init__(self):
        if not isinstance(self.clouds, bool):
            raise ValueError(f"StaticMapConfig.clouds must be true or false; got {self.clouds!r}")
        for name in ("cell", "static_age", "forget", "segment_hold", "hold_tolerance"):
            value, zero_ok = getattr(self, name), name == "segment_hold"  # segment_hold 0: off
            if (isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf
                    or (value == 0 and not zero_ok)):
                raise ValueError(f"StaticMapConfig.{name} must be a finite number {'>= 0' if zero_ok else '> 0'}; "
                                 f"got {value!r}")


def _keys(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    return (ix.astype(np.int64) << 32) + (iy.astype(np.int64) & 0xFFFFFFFF)


@njit(cache=True)
def _merge(keys, first, last, owner, new, new_owner, t, forget):
    """The map's cells (sorted keys with first / last hit and owner) without those not hit for ``forget``,
    merged with the cells new (n,) hit at t (unsorted, repeats allowed; a new cell takes the owner of its
    first point in new_owner (n,)): (keys, first, last, owner)."""
    order = np.argsort(new, kind="mergesort")  # stable: the first point of each cell comes first
    n_old, n_new = len(keys), len(new)
    k_out = np.empty(n_old + n_new, dtype=np.int64)
    f_out = np.empty(n_old + n_new)
    l_out = np.empty(n_old + n_new)
    o_out = np.empty(n_old + n_new, dtype=np.int64)
    i = j = m = 0
    while i < n_old or j < n_new:
        if i < n_old and not t - last[i] <= forget:  # not hit for too long: free again
            i += 1
            continue
        kn = new[order[j]] if j < n_new else 0
        if j >= n_new or (i < n_old and keys[i] < kn):
            k_out[m], f_out[m], l_out[m], o_out[m] = keys[i], first[i], last[i], owner[i]
            i += 1
        elif i < n_old and keys[i] == kn:  # hit again: its occupancy goes on
            k_out[m], f_out[m], l_out[m], o_out[m] = keys[i], first[i], t, owner[i]
            i += 1
        else:  # a new cell
            k_out[m], f_out[m], l_out[m], o_out[m] = kn, t, t, new_owner[order[j]]
        if j < n_new and k_out[m] == kn:
            while j < n_new and new[order[j]] == kn:  # the cell's other points
                j += 1
        m += 1
    return k_out[:m].copy(), f_out[:m].copy(), l_out[:m].copy(), o_out[:m].copy()


@njit(cache=True)
def _neighbour_owners(ix, iy, keys, first, owner, t, static_age):
    """Per point (cell indices ix, iy (n,)) and each of the 9 cells around it: the owner of that cell when it
    is static (-1: a static cell of no track), -2 when it is not static (absent or too young), shape (n, 9)."""
    out = np.full((len(ix), 9), -2, dtype=np.int64)
    if len(keys) == 0:
        return out
    for i in range(len(ix)):
        j = 0
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                k = ((ix[i] + dx) << 32) + ((iy[i] + dy) & 0xFFFFFFFF)
                pos = np.searchsorted(keys, k)
                if pos < len(keys) and keys[pos] == k and t - first[pos] >= static_age:
                    out[i, j] = owner[pos]
                j += 1
    return out


@njit(cache=True)
def _owned(hits, offsets):
    """:meth:`StaticMap.static_owned` of the groups of points hits[offsets[g]:offsets[g + 1]]
    (:func:`_neighbour_owners`): (static fraction, owner, own fraction) per group."""
    K = len(offsets) - 1
    frac, only, best = np.ones(K), np.zeros(K), np.full(K, -1, dtype=np.int64)
    for g in range(K):
        a, b = offsets[g], offsets[g + 1]
        if b == a:
            continue
        owners = hits[a:b].ravel()
        owners = np.sort(owners[owners >= 0])
        count = run = 0
        for q in range(len(owners)):  # the most frequent owner (sorted: the smallest id of a tie comes first)
            count = count + 1 if q > 0 and owners[q] == owners[q - 1] else 1
            if count > run:
                best[g], run = owners[q], count
        on = clean = 0
        for i in range(a, b):
            hit = other = False
            for j in range(9):
                h = hits[i, j]
                if h != -2:
                    hit = True
                    other = other or h != best[g]
            if hit:
                on += 1
                if not other:
                    clean += 1
        frac[g] = on / (b - a)
        only[g] = clean / (b - a) if best[g] >= 0 else 0.0
    return frac, best, only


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
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        own = np.full(len(xy), -1, dtype=np.int64) if owner is None else np.asarray(owner, dtype=np.int64).ravel()
        if len(own) != len(xy):
            raise ValueError(f"owner must have one id per point ({len(xy)}); got {len(own)}")
        good = np.isfinite(xy).all(axis=1)
        if not good.all():
            xy, own = xy[good], own[good]
        self.keys, self.first, self.last, self.owner = _merge(self.keys, self.first, self.last, self.owner,
                                                              _keys(*self._cells(xy)), own, float(t),
                                                              float(self.config.forget))

    def _neighbours(self, xy: np.ndarray, t: float) -> np.ndarray:
        """:func:`_neighbour_owners` of points (n, 2): (n, 9), -2 where that cell is not static."""
        ix, iy = self._cells(xy)
        return _neighbour_owners(ix, iy, self.keys, self.first, self.owner, float(t), float(self.config.static_age))

    def static_cells(self, xy: np.ndarray, t: float) -> np.ndarray:
        """Per point (n, 2): on a static cell or next to one."""
        return (self._neighbours(xy, t) != -2).any(axis=1)

    def static_fraction(self, groups: Sequence[np.ndarray], t: float) -> np.ndarray:
        """Fraction (K,) of each group's points (n_k, 2) on static structure (1 for an empty group)."""
        return self.static_owned(groups, t)[0]

    def static_owned(self, groups: Sequence[np.ndarray], t: float):
        """Per group of points (n_k, 2): (static fraction (K,), owner (K,), own fraction (K,)).  owner: the
        track that owns most of the static cells around the group's points (-1: none); own fraction: the
        share of the group's points whose static neighbours all belong to that owner (static only by the
        owner's own earlier returns)."""
        if len(groups) == 0:
            return np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0)
        sizes = [len(g) for g in groups]
        offsets = np.zeros(len(groups) + 1, dtype=np.int64)
        np.cumsum(sizes, out=offsets[1:])
        xy = np.concatenate([np.asarray(g, dtype=float).reshape(-1, 2) for g in groups])
        return _owned(self._neighbours(xy, t), offsets)
