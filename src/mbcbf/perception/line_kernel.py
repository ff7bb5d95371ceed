"""Compiled (numba) step 4 of the scan segmentation for every structure group of a scan at once: split
(iterative end-point fit), segments on total-least-squares lines and the merge of consecutive segments,
with the same decisions and arithmetic as mbcbf.perception.lines (the readable reference;
test_perception_scan checks the kernel against it)."""
import math

import numpy as np
from numba import njit


@njit(cache=True)
def _tls(p, starts, ends, r0, r1):
    """TLS line through the pieces r0..r1 (p[starts[r]:ends[r]], shared points counted twice, as
    lines.merge stacks them): (mx, my, ux, uy)."""
    n, mx, my = 0, 0.0, 0.0
    for r in range(r0, r1 + 1):
        for i in range(starts[r], ends[r]):
            mx += p[i, 0]
            my += p[i, 1]
            n += 1
    mx, my = mx / n, my / n
    cxx = cxy = cyy = 0.0
    for r in range(r0, r1 + 1):
        for i in range(starts[r], ends[r]):
            qx, qy = p[i, 0] - mx, p[i, 1] - my
            cxx += qx * qx
            cxy += qx * qy
            cyy += qy * qy
    theta = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)
    return mx, my, math.cos(theta), math.sin(theta)


@njit(cache=True)
def _segment(p, starts, ends, r0, r1, out):
    """lines.segment_of of the pieces r0..r1 into out (4,)."""
    mx, my, ux, uy = _tls(p, starts, ends, r0, r1)
    a, b = starts[r0], ends[r1] - 1
    s0 = (p[a, 0] - mx) * ux + (p[a, 1] - my) * uy
    s1 = (p[b, 0] - mx) * ux + (p[b, 1] - my) * uy
    out[0], out[1], out[2], out[3] = mx + s0 * ux, my + s0 * uy, mx + s1 * ux, my + s1 * uy


@njit(cache=True)
def _spread(p, starts, ends, r0, r1):
    """Largest distance of the pieces r0..r1's points from their TLS line (lines._mergeable)."""
    mx, my, ux, uy = _tls(p, starts, ends, r0, r1)
    worst = 0.0
    for r in range(r0, r1 + 1):
        for i in range(starts[r], ends[r]):
            worst = max(worst, abs((p[i, 0] - mx) * -uy + (p[i, 1] - my) * ux))
    return worst


@njit(cache=True)
def _split(p, a, b, max_split, starts, ends, count):
    """lines.split of p[a:b]: appends its pieces of >= 2 returns, in order, to starts/ends from count."""
    todo = np.empty((b - a + 1, 2), dtype=np.int64)
    found = np.empty((b - a + 1, 2), dtype=np.int64)
    todo[0, 0], todo[0, 1] = a, b
    nt, nf = 1, 0
    while nt:
        nt -= 1
        i, j = todo[nt, 0], todo[nt, 1]
        if j - i > 2:
            dx, dy = p[j - 1, 0] - p[i, 0], p[j - 1, 1] - p[i, 1]
            L = math.hypot(dx, dy)
            k, dk = 0, -1.0
            for m in range(i, j):
                d = (math.hypot(p[m, 0] - p[i, 0], p[m, 1] - p[i, 1]) if L < 1e-12
                     else abs(dx * (p[m, 1] - p[i, 1]) - dy * (p[m, 0] - p[i, 0])) / L)
                if d > dk:
                    k, dk = m - i, d
            if dk > max_split and 0 < k < j - i - 1:
                todo[nt, 0], todo[nt, 1] = i + k, j
                todo[nt + 1, 0], todo[nt + 1, 1] = i, i + k + 1
                nt += 2
                continue
        found[nf, 0], found[nf, 1] = i, j
        nf += 1
    order = np.argsort(found[:nf, 0])
    for q in order:
        if found[q, 1] - found[q, 0] >= 2:
            starts[count], ends[count] = found[q, 0], found[q, 1]
            count += 1
    return count


@njit(cache=True)
def structure_segments(p, offsets, max_split, max_merge_separation, max_merge_spread):
    """Segments (M, 4) of the groups p[offsets[g]:offsets[g + 1]] (as scan.detect_scan with lines.split,
    segment_of and merge)."""
    N = len(p)
    starts = np.empty(N + 1, dtype=np.int64)
    ends = np.empty(N + 1, dtype=np.int64)
    count = 0
    for g in range(len(offsets) - 1):
        count = _split(p, offsets[g], offsets[g + 1], max_split, starts, ends, count)
    out = np.empty((count, 4))
    first = np.empty(count, dtype=np.int64)  # each merged run's first piece
    m = 0
    for r in range(count):
        if m:
            last = ends[r - 1] - 1
            a = starts[r]
            gap = math.hypot(p[last, 0] - p[a, 0], p[last, 1] - p[a, 1])
            if gap <= max_merge_separation and _spread(p, starts, ends, first[m - 1], r) <= max_merge_spread:
                _segment(p, starts, ends, first[m - 1], r, out[m - 1])
                continue
        first[m] = r
        _segment(p, starts, ends, r, r, out[m])
        m += 1
    return out[:m]


def segments_of_groups(points: np.ndarray, groups, config) -> np.ndarray:
    """Segments (M, 4) of the structure groups (index arrays into points (N, 2)), merged across them in order."""
    if not groups:
        return np.zeros((0, 4))
    offsets = np.concatenate([[0], np.cumsum([len(g) for g in groups])]).astype(np.int64)
    return segments_of_ordered(points[np.concatenate(groups)], offsets, config)


def segments_of_ordered(points: np.ndarray, offsets: np.ndarray, config) -> np.ndarray:
    """:func:`segments_of_groups` of the groups points[offsets[g]:offsets[g + 1]] (points (N, 2), one group
    after the other)."""
    if len(offsets) < 2:
        return np.zeros((0, 4))
    return structure_segments(np.ascontiguousarray(points, dtype=float), np.asarray(offsets, dtype=np.int64),
                              float(config.max_split_distance), float(config.max_merge_separation),
                              float(config.max_merge_spread))
