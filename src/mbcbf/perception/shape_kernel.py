"""Compiled (numba) step 5 of the scan segmentation for every group of a scan at once: the same
decisions and arithmetic as mbcbf.perception.shapes (object or structure, centroid, circle fit, L-shape
box), without a Python call per group.  shapes.py stays the readable reference; test_perception_scan
checks the kernel against it."""
import math

import numpy as np
from numba import njit

from .shapes import _ANGLES, BOX, ROUND


@njit(cache=True, inline="always")
def _extents(p, a, b, c, s):
    """(lo1, hi1, lo2, hi2): the extents of p[a:b] along the axes (c, s) and (-s, c)."""
    lo1, hi1, lo2, hi2 = np.inf, -np.inf, np.inf, -np.inf
    for i in range(a, b):
        c1 = p[i, 0] * c + p[i, 1] * s
        c2 = -p[i, 0] * s + p[i, 1] * c
        lo1, hi1, lo2, hi2 = min(lo1, c1), max(hi1, c1), min(lo2, c2), max(hi2, c2)
    return lo1, hi1, lo2, hi2


@njit(cache=True, inline="always")
def _edge_distance(p, i, c, s, lo1, hi1, lo2, hi2):
    """The distance of p[i] to the nearest edge of the box of those extents."""
    c1 = p[i, 0] * c + p[i, 1] * s
    c2 = -p[i, 0] * s + p[i, 1] * c
    return min(min(hi1 - c1, c1 - lo1), min(hi2 - c2, c2 - lo2))


@njit(cache=True)
def _lshape(p, a, b, ox, oy, cs, sn, angles, row):
    """L-shape fit of p[a:b] (as shapes.lshape) into row[0:2] centre, row[4:8] (yaw, l1, l2, side);
    returns the RMS distance to the nearest edge."""
    n = b - a
    best, best_score = 0, -np.inf
    for k in range(len(angles)):
        lo1, hi1, lo2, hi2 = _extents(p, a, b, cs[k], sn[k])
        score = 0.0
        for i in range(a, b):
            score += 1.0 / max(_edge_distance(p, i, cs[k], sn[k], lo1, hi1, lo2, hi2), 0.01)
        if score > best_score:
            best, best_score = k, score
    k = best
    lo1, hi1, lo2, hi2 = _extents(p, a, b, cs[k], sn[k])
    ss = 0.0
    for i in range(a, b):
        d = _edge_distance(p, i, cs[k], sn[k], lo1, hi1, lo2, hi2)
        ss += d * d
    m1, m2 = 0.5 * (lo1 + hi1), 0.5 * (lo2 + hi2)
    row[0], row[1] = cs[k] * m1 - sn[k] * m2, sn[k] * m1 + cs[k] * m2
    o1, o2 = ox * cs[k] + oy * sn[k], -ox * sn[k] + oy * cs[k]
    row[4], row[5], row[6] = angles[k], hi1 - lo1, hi2 - lo2
    row[7] = (1.0 if o1 > m1 else 0.0) + (2.0 if o2 > m2 else 0.0)
    return math.sqrt(ss / n)


@njit(cache=True)
def _kasa(p, a, b, mx, my):
    """Kasa circle fit of p[a:b] (as shapes.kasa; centroid mx, my given): (ok, cx, cy, r)."""
    n = b - a
    sxx = sxy = syy = sxz = syz = sz = 0.0
    for i in range(a, b):
        qx, qy = p[i, 0] - mx, p[i, 1] - my
        z = qx * qx + qy * qy
        sxx += qx * qx
        sxy += qx * qy
        syy += qy * qy
        sxz += qx * z
        syz += qy * z
        sz += z
    det = sxx * syy - sxy * sxy
    if abs(det) < 1e-12 * max(sxx * syy, 1e-30):
        return False, 0.0, 0.0, 0.0
    cx, cy = 0.5 * (syy * sxz - sxy * syz) / det, 0.5 * (sxx * syz - sxy * sxz) / det
    r2 = cx * cx + cy * cy + sz / n
    if not r2 > 0:
        return False, 0.0, 0.0, 0.0
    return True, cx + mx, cy + my, math.sqrt(r2)


@njit(cache=True)
def _cover(p, a, b, cx, cy):
    m = 0.0
    for i in range(a, b):
        m = max(m, (p[i, 0] - cx) ** 2 + (p[i, 1] - cy) ** 2)
    return math.sqrt(m)


@njit(cache=True)
def group_shapes(p, offsets, ox, oy, max_object_size, min_radius, max_circle_radius, angles):
    """Groups p[offsets[g]:offsets[g + 1]] of points (N, 2): (is_object (G,), rows (G, 8) = (x, y, r, shape,
    yaw, l1, l2, side)), as scan.detect_scan's size test and shapes.object_of."""
    G = len(offsets) - 1
    rows = np.zeros((G, 8))
    is_object = np.zeros(G, dtype=np.bool_)
    cs, sn = np.cos(angles), np.sin(angles)
    for g in range(G):
        a, b = offsets[g], offsets[g + 1]
        n = b - a
        mx = my = 0.0
        for i in range(a, b):
            mx += p[i, 0]
            my += p[i, 1]
        mx, my = mx / n, my / n
        cover = _cover(p, a, b, mx, my)
        if 2.0 * cover > max_object_size:
            continue
        is_object[g] = True
        row = rows[g]
        if n < 5:  # too few returns for a shape: the centroid, covering them all
            row[0], row[1], row[2], row[3] = mx, my, max(cover, min_radius), ROUND
            row[5] = row[6] = 2 * cover
            continue
        box_res = _lshape(p, a, b, ox, oy, cs, sn, angles, row)
        chord = math.hypot(p[b - 1, 0] - p[a, 0], p[b - 1, 1] - p[a, 1])
        ok, cx, cy, r = _kasa(p, a, b, mx, my) if chord > 1e-6 else (False, 0.0, 0.0, 0.0)
        if ok:
            ss = 0.0
            for i in range(a, b):
                ss += (math.hypot(p[i, 0] - cx, p[i, 1] - cy) - r) ** 2
            beyond = math.hypot(cx - ox, cy - oy) > math.hypot(mx - ox, my - oy)
            if (min_radius * 0.5 <= r <= min(max_circle_radius, 0.75 * chord) and beyond
                    and math.sqrt(ss / n) < 0.5 * box_res):
                row[0], row[1], row[2], row[3] = cx, cy, max(r, _cover(p, a, b, cx, cy), min_radius), ROUND
                row[4], row[5], row[6], row[7] = 0.0, 2 * r, 2 * r, 0.0
                continue
        row[2], row[3] = max(_cover(p, a, b, row[0], row[1]), min_radius), BOX
    return is_object, rows


def shapes_of_groups(points: np.ndarray, groups, origin, config):
    """(is_object (G,), rows (G, 8)) for index arrays ``groups`` into points (N, 2)."""
    if not groups:
        return np.zeros(0, dtype=bool), np.zeros((0, 8))
    offsets = np.concatenate([[0], np.cumsum([len(g) for g in groups])]).astype(np.int64)
    return shapes_of_ordered(points[np.concatenate(groups)], offsets, origin, config)


def shapes_of_ordered(points: np.ndarray, offsets: np.ndarray, origin, config):
    """:func:`shapes_of_groups` of the groups points[offsets[g]:offsets[g + 1]] (points (N, 2), one group after
    the other)."""
    if len(offsets) < 2:
        return np.zeros(0, dtype=bool), np.zeros((0, 8))
    return group_shapes(np.ascontiguousarray(points, dtype=float), np.asarray(offsets, dtype=np.int64),
                        float(origin[0]), float(origin[1]), float(config.max_object_size), float(config.min_radius),
                        float(config.max_circle_radius), _ANGLES)


@njit(cache=True)
def occluded(ranges, keep, first, last, full_circle, gap, reach):
    """Per object, its first and last beams (K,) in a scan of ranges (N,) with valid returns keep (N,): True
    when the nearest valid beam within ``reach`` beams beyond either end returned nearer by more than
    ``gap`` (mbcbf.perception.scan.occluded_ends, which documents the rule)."""
    n = len(ranges)
    out = np.zeros(len(first), dtype=np.bool_)
    for j in range(len(first)):
        for end, step in ((first[j], -1), (last[j], 1)):
            for m in range(1, reach + 1):
                nb = end + step * m
                if not full_circle and (nb < 0 or nb >= n):
                    break
                nb %= n
                if keep[nb]:
                    if ranges[nb] < ranges[end] - gap:
                        out[j] = True
                    break
    return out
