"""Ordered returns of structure -> line segments: split and merge (mbcbf.perception.scan, step 4).

The chord from the first to the last return is split at the return farthest from it while that
distance exceeds ``max_split_distance`` (iterative end-point fit); each piece's end points are projected
onto its total-least-squares line.  Consecutive segments whose gap is below ``max_merge_separation`` and
whose joint line leaves every return within ``max_merge_spread`` are merged (a wall broken by a missing
beam is one wall).
"""
import math
from typing import List

import numpy as np

from .scan_config import ScanConfig


def tls_line(p: np.ndarray):
    """Total-least-squares line through points (n, 2): (centroid, unit direction)."""
    m = p.sum(axis=0) / len(p)
    q = p - m
    (cxx, cxy), (_, cyy) = q.T @ q
    theta = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)
    return m, np.array([math.cos(theta), math.sin(theta)])


def _chord_distance(p: np.ndarray) -> np.ndarray:
    a, b = p[0], p[-1]
    d = b - a
    L = math.hypot(d[0], d[1])
    if L < 1e-12:
        return np.hypot(*(p - a).T)
    return np.abs(d[0] * (p[:, 1] - a[1]) - d[1] * (p[:, 0] - a[0])) / L


def split(p: np.ndarray, config: ScanConfig) -> List[slice]:
    """Iterative end-point fit (step 4): slices of p, each within max_split_distance of its chord."""
    out, todo = [], [(0, len(p))]
    while todo:
        i, j = todo.pop()
        if j - i <= 2:
            out.append((i, j))
            continue
        d = _chord_distance(p[i:j])
        k = int(np.argmax(d))
        if d[k] > config.max_split_distance and 0 < k < j - i - 1:
            todo += [(i + k, j), (i, i + k + 1)]  # the split return ends one piece and starts the next
        else:
            out.append((i, j))
    return [slice(i, j) for i, j in sorted(out)]


def segment_of(p: np.ndarray) -> np.ndarray:
    """End points (x1, y1, x2, y2) of the first and last return projected onto the pieces' TLS line."""
    m, u = tls_line(p)
    s0, s1 = (p[0] - m) @ u, (p[-1] - m) @ u
    return np.concatenate([m + s0 * u, m + s1 * u])


def segments_of(p: np.ndarray, config: ScanConfig) -> List[np.ndarray]:
    """Split of one group's points (n, 2) into segments (pieces of < 2 returns are dropped)."""
    return [segment_of(p[s]) for s in split(p, config) if s.stop - s.start >= 2]


def flat_chord(p: np.ndarray, spread: float):
    """The segment (x1, y1, x2, y2) spanning points (n, 2) along their total-least-squares line, if every point lies
    within ``spread`` of that line and the span is at least 1 mm; else None (a camera cluster too thin in bearing for
    :func:`segments_of`: mbcbf.perception.segment step 10)."""
    if len(p) < 2:
        return None
    m, u = tls_line(p)
    q = p - m
    along, across = q @ u, q @ np.array([-u[1], u[0]])
    if float(np.abs(across).max()) > spread or float(along.max() - along.min()) < 1e-3:
        return None
    return np.concatenate([m + along.min() * u, m + along.max() * u])


def merge(segments: List[np.ndarray], pieces: List[np.ndarray], config: ScanConfig) -> List[np.ndarray]:
    """Consecutive segments (with their returns) merged where :func:`_mergeable` (step 4)."""
    out_s: List[np.ndarray] = []
    out_p: List[np.ndarray] = []
    for seg, piece in zip(segments, pieces):
        if out_p and _mergeable(out_p[-1], piece, config):
            out_p[-1] = np.vstack([out_p[-1], piece])
            out_s[-1] = segment_of(out_p[-1])
        else:
            out_s.append(seg)
            out_p.append(piece)
    return out_s


def _mergeable(a: np.ndarray, b: np.ndarray, config: ScanConfig) -> bool:
    if float(np.hypot(*(a[-1] - b[0]))) > config.max_merge_separation:
        return False
    both = np.vstack([a, b])
    m, u = tls_line(both)
    return bool(np.abs((both - m) @ np.array([-u[1], u[0]])).max() <= config.max_merge_spread)
