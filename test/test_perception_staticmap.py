"""The local static map (mbcbf.perception.staticmap, compiled lookups and merge) against a plain dictionary of
cells that follows the module's rules one point at a time."""
import math
from collections import Counter

import numpy as np
import pytest

from mbcbf.perception.staticmap import StaticMap, StaticMapConfig


class DictMap:
    """The rules of the static map, one cell at a time: {(ix, iy): [first, last, owner]}."""

    def __init__(self, config: StaticMapConfig):
        self.c, self.cells = config, {}

    def cell(self, p):
        return math.floor(p[0] / self.c.cell), math.floor(p[1] / self.c.cell)

    def add(self, xy, t, owner):
        self.cells = {k: v for k, v in self.cells.items() if t - v[1] <= self.c.forget}
        for p, o in zip(xy, owner):
            if not np.isfinite(p).all():
                continue
            k = self.cell(p)
            if k in self.cells:
                self.cells[k][1] = t
            else:
                self.cells[k] = [t, t, int(o)]  # the first point of a new cell gives its owner

    def around(self, p, t):
        """The owners of the static cells around p (one entry per static cell)."""
        ix, iy = self.cell(p)
        out = []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                v = self.cells.get((ix + dx, iy + dy))
                if v is not None and t - v[0] >= self.c.static_age:
                    out.append(v[2])
        return out

    def static_owned(self, groups, t):
        frac, owner, own = [], [], []
        for g in groups:
            if len(g) == 0:
                frac.append(1.0), owner.append(-1), own.append(0.0)
                continue
            near = [self.around(p, t) for p in g]
            counts = Counter(o for n in near for o in n if o >= 0)
            best = min(counts, key=lambda o: (-counts[o], o)) if counts else -1
            frac.append(sum(1 for n in near if n) / len(g))
            owner.append(best)
            own.append(sum(1 for n in near if n and all(o == best for o in n)) / len(g) if best >= 0 else 0.0)
        return np.array(frac), np.array(owner), np.array(own)


@pytest.mark.parametrize("seed", range(4))
def test_the_map_matches_a_dictionary_of_cells(seed):
    """Random returns (negative cells, repeats, NaN rows, a few track ids) added over 60 frames; after each,
    the cells, their hits and owners, static_owned and static_cells equal the dictionary's exactly."""
    rng = np.random.default_rng(seed)
    config = StaticMapConfig(cell=0.1, static_age=0.3, forget=0.5)
    m, ref = StaticMap(config), DictMap(config)
    centres = rng.uniform(-1.0, 1.0, (6, 2))
    for k in range(60):
        t = 0.05 * k
        n = int(rng.integers(0, 40))
        xy = centres[rng.integers(0, len(centres), n)] + rng.normal(0.0, 0.12, (n, 2))
        if n > 3:
            xy[rng.integers(0, n)] = np.nan
        owner = rng.integers(-1, 3, n)
        m.add(xy, t, owner)
        ref.add(xy, t, owner)
        assert np.all(np.diff(m.keys) > 0)
        cells = {(int(kk >> 32), int(np.int32(kk & 0xFFFFFFFF))): [f, la, o]
                 for kk, f, la, o in zip(m.keys, m.first, m.last, m.owner)}
        assert cells == ref.cells
        q = centres[rng.integers(0, len(centres), 30)] + rng.normal(0.0, 0.15, (30, 2))
        groups = np.split(q, np.sort(rng.integers(0, 30, 4)))  # empty groups too
        got, want = m.static_owned(groups, t), ref.static_owned(groups, t)
        for a, b in zip(got, want):
            assert a.tolist() == b.tolist()
        assert m.static_cells(q, t).tolist() == [bool(ref.around(p, t)) for p in q]
        assert m.static_fraction(groups, t).tolist() == want[0].tolist()


def test_an_empty_map_and_empty_groups():
    m = StaticMap(StaticMapConfig())
    frac, owner, own = m.static_owned([np.zeros((0, 2)), np.ones((2, 2))], 1.0)
    assert frac.tolist() == [1.0, 0.0] and owner.tolist() == [-1, -1] and own.tolist() == [0.0, 0.0]
    assert [len(a) for a in m.static_owned([], 1.0)] == [0, 0, 0]
    m.add(np.zeros((0, 2)), 0.0)
    assert len(m.keys) == 0
    with pytest.raises(ValueError, match="one id per point"):
        m.add(np.zeros((3, 2)), 0.0, [1, 2])
