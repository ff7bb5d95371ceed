"""A small group of returns -> its centre, radius and shape (mbcbf.perception.scan, step 5).

An object's centre is a shape estimate, not the centroid of the returns:
- fewer than 5 returns: the centroid (no shape can be told);
- round: the algebraic circle fit (Kasa, :func:`kasa`) when its radius is at most
  ``max_circle_radius`` and at most 0.75 x the chord (the returns cover more than ~85 degrees of arc: a
  leg or a pole, never a flat face), with its centre beyond the returns, and its RMS residual below half
  the L-shape fit's (a box corner is no arc);
- otherwise a box: the L-shape fit (rectangle orientation maximising Zhang et al.'s closeness
  criterion, 2017), centre of the visible rectangle.  The tracker completes the box from the largest
  extents a track has shown (the far faces are hidden), see mbcbf.perception.boxes.
The reported radius covers every return of the group.
"""
import math

import numpy as np

from .scan_config import ScanConfig

ROUND, BOX = 0, 1
_ANGLES = np.deg2rad(np.arange(0.0, 90.0, 2.0))  # L-shape fit orientations
_COS, _SIN = np.cos(_ANGLES), np.sin(_ANGLES)


def kasa(p: np.ndarray):
    """Algebraic circle fit (Kasa) through points (n, 2): (cx, cy, r), or None when degenerate.

    Minimises sum (|p - c|^2 - r^2)^2, linear in (c, r^2 - |c|^2); solved on centred points."""
    m = p.sum(axis=0) / len(p)
    q = p - m
    z = (q * q).sum(axis=1)
    (a, b), (_, d) = q.T @ q
    e, f = q.T @ z
    det = a * d - b * b
    if abs(det) < 1e-12 * max(a * d, 1e-30):
        return None
    cx, cy = 0.5 * (d * e - b * f) / det, 0.5 * (a * f - b * e) / det
    r2 = cx * cx + cy * cy + z.sum() / len(p)
    if not r2 > 0:
        return None
    return cx + m[0], cy + m[1], math.sqrt(r2)


def lshape(p: np.ndarray, origin: np.ndarray):
    """Rectangle of the L-shape fit: centre (2,), yaw of axis 1, extents (l1, l2), side and the RMS
    distance of the points to the rectangle's nearest edge [m].

    side: bit 0 set when the sensor is on the high side of axis 1 (the hidden face is at the low
    end), bit 1 likewise for axis 2; it says which way a box grows when a face is hidden.
    """
    c1 = p[:, 0:1] * _COS + p[:, 1:2] * _SIN  # (n, A)
    c2 = -p[:, 0:1] * _SIN + p[:, 1:2] * _COS
    lo1, hi1, lo2, hi2 = c1.min(0), c1.max(0), c2.min(0), c2.max(0)
    d = np.minimum(np.minimum(hi1 - c1, c1 - lo1), np.minimum(hi2 - c2, c2 - lo2))
    score = (1.0 / np.maximum(d, 0.01)).sum(axis=0)
    k = int(np.argmax(score))
    cs, sn = _COS[k], _SIN[k]
    m1, m2 = 0.5 * (lo1[k] + hi1[k]), 0.5 * (lo2[k] + hi2[k])
    centre = np.array([cs * m1 - sn * m2, sn * m1 + cs * m2])
    o1, o2 = origin[0] * cs + origin[1] * sn, -origin[0] * sn + origin[1] * cs
    side = int(o1 > m1) | (int(o2 > m2) << 1)
    res = math.sqrt(float(d[:, k] @ d[:, k]) / len(p))
    return centre, float(_ANGLES[k]), float(hi1[k] - lo1[k]), float(hi2[k] - lo2[k]), side, res


def object_of(p: np.ndarray, origin: np.ndarray, config: ScanConfig):
    """(x, y, r, shape, yaw, l1, l2, side) of a small group (step 5)."""
    n = len(p)
    if n < 5:  # too few returns for a shape: the centroid, covering them all
        c = p.sum(axis=0) / n
        cover = float(np.sqrt(((p - c) ** 2).sum(axis=1).max()))
        return c[0], c[1], max(cover, config.min_radius), ROUND, 0.0, 2 * cover, 2 * cover, 0
    centre, yaw, l1, l2, side, box_res = lshape(p, origin)
    chord = float(np.hypot(*(p[-1] - p[0])))
    fit = kasa(p) if chord > 1e-6 else None
    if fit is not None:
        cx, cy, r = fit
        c = np.array([cx, cy])
        res = math.sqrt(float(((np.hypot(p[:, 0] - cx, p[:, 1] - cy) - r) ** 2).sum()) / n)
        beyond = np.hypot(*(c - origin)) > np.hypot(*(p.sum(axis=0) / n - origin))
        if (config.min_radius * 0.5 <= r <= min(config.max_circle_radius, 0.75 * chord) and beyond
                and res < 0.5 * box_res):
            cover = float(np.hypot(*(p - c).T).max())
            return cx, cy, max(r, cover, config.min_radius), ROUND, 0.0, 2 * r, 2 * r, 0
    cover = float(np.hypot(*(p - centre).T).max())
    return centre[0], centre[1], max(cover, config.min_radius), BOX, yaw, l1, l2, side
