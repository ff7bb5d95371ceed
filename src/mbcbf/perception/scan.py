"""Ordered laser scans -> line segments (walls) and small objects (discs, boxes), as tysik/obstacle_detector.

A scan's returns are ordered by beam, which clustering of an unordered cloud throws away.  Per scan:

1. Valid returns: finite, range_min <= r <= range_max (NaN and inf are dropped; they are not free space).
2. Groups: consecutive returns i-1, i belong to one group while |p_i - p_{i-1}| <= max_group_distance +
   distance_proportion * r_i * dtheta (dtheta: the scan's angular increment; r dtheta is the spacing of
   the beams on a surface facing the laser, and a surface seen at incidence a spreads them by 1/cos a,
   so 2.5 keeps a wall whole up to about 66 degrees).  A full
   360-degree scan joins its last group to its first when they touch.  Groups of fewer than
   ``min_group_points`` returns are noise.
3. A group whose diameter is at most ``max_object_size`` is an object (step 5); a larger one is structure.
4. Structure -> segments by split and merge (iterative end-point fit): the chord from the first to the
   last return is split at the return farthest from it while that distance exceeds ``max_split_distance``;
   each piece's end points are projected onto its total-least-squares line.  Consecutive segments
   whose gap is below ``max_merge_separation`` and whose joint line leaves every return within
   ``max_merge_spread`` are merged (a wall broken by a missing beam is one wall).
5. An object's centre is a shape estimate, not the centroid of the returns:
   - fewer than 5 returns: the centroid (no shape can be told);
   - round: the algebraic circle fit (Kasa, :func:`kasa`) when its radius is
     at most ``max_circle_radius`` and at most 0.75 x the chord (the returns cover more than ~85 degrees
     of arc: a leg or a pole, never a flat face), with its centre beyond the returns, and its RMS
     residual below half the L-shape fit's (a box corner is no arc);
   - otherwise a box: the L-shape fit (rectangle orientation maximising Zhang et al.'s closeness
     criterion, 2017), centre of the visible rectangle.  The tracker completes the box from the largest
     extents a track has shown (the far faces are hidden), see mbcbf.perception.tracker.
   The reported radius covers every return of the group.

The output (:class:`ScanDetections`) is in the base frame; :func:`free_space` answers "does the laser see
through this point" for the tracker's coasting test.
"""
import math
from dataclasses import dataclass
from typing import List

import numpy as np

from ..config import FromDict

ROUND, BOX = 0, 1
_ANGLES = np.deg2rad(np.arange(0.0, 90.0, 2.0))  # L-shape fit orientations
_COS, _SIN = np.cos(_ANGLES), np.sin(_ANGLES)


@dataclass(frozen=True)
class ScanConfig(FromDict):
    """Parameters of the scan segmentation (config/perception.yaml, section scan); names as obstacle_detector."""

    range_max: float = 8.0  # returns farther than this are dropped [m]
    min_group_points: int = 3  # groups with fewer returns are noise
    max_group_distance: float = 0.1  # neighbouring returns closer than this (+ the proportional term) are one group [m]
    distance_proportion: float = 2.5  # ... + this x the beam spacing at the return's range (r x increment)
    max_split_distance: float = 0.05  # a return farther than this from its segment's chord splits it [m]
    max_merge_separation: float = 0.2  # consecutive segments closer than this may be merged [m]
    max_merge_spread: float = 0.05  # ... when their joint line leaves every return within this [m]
    max_object_size: float = 0.8  # a group of at most this diameter is an object (disc); larger: segments [m]
    max_circle_radius: float = 0.4  # largest radius accepted from a circle fit [m]
    min_radius: float = 0.05  # smallest object radius reported [m]
    segment_margin: float = 0.45  # clearance kept from a published segment (the robot's half length) [m]
    free_margin: float = 0.3  # a coasting track is dropped when a beam returns this far beyond it [m]

    def __post_init__(self):
        for name in ("range_max", "max_group_distance", "max_split_distance", "max_merge_separation",
                     "max_merge_spread", "max_object_size", "max_circle_radius", "min_radius"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"ScanConfig.{name} must be a finite number > 0; got {value!r}")
        for name in ("segment_margin", "free_margin"):
            if not 0 <= getattr(self, name) < math.inf:
                raise ValueError(f"ScanConfig.{name} must be a finite number >= 0; got {getattr(self, name)!r}")
        if not 0 <= self.distance_proportion < math.inf:
            raise ValueError(f"ScanConfig.distance_proportion must be a finite number >= 0; got "
                             f"{self.distance_proportion!r}")
        if isinstance(self.min_group_points, bool) or not isinstance(self.min_group_points, int) \
                or self.min_group_points < 2:
            raise ValueError(f"ScanConfig.min_group_points must be an integer >= 2; got {self.min_group_points!r}")
        if self.min_radius >= self.max_circle_radius:
            raise ValueError("ScanConfig: need min_radius < max_circle_radius")


@dataclass
class Scan:
    """One scan in the base frame: every beam's direction and range, and the sensor's origin.

    angles: (N,) beam angles in the base frame [rad] (a laser mounted upside down runs backwards);
    ranges: (N,) as measured (NaN / inf / out of range allowed); origin: (2,) sensor position [m].
    """

    angles: np.ndarray
    ranges: np.ndarray
    origin: np.ndarray
    full_circle: bool = False
    range_min: float = 0.0
    increment: float = 0.0  # |angular increment| [rad]

    def valid(self, range_max: float) -> np.ndarray:
        r = self.ranges
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r >= self.range_min) & (r <= range_max)

    def points(self, keep: np.ndarray) -> np.ndarray:
        r, a = self.ranges[keep], self.angles[keep]
        return np.column_stack([self.origin[0] + r * np.cos(a), self.origin[1] + r * np.sin(a)])


def scan_from_laser(ranges, angle_min: float, angle_increment: float, rotation, translation,
                    range_min: float = 0.0) -> Scan:
    """A LaserScan's beams moved into the base frame by the sensor's rotation (3, 3) and translation (3,).

    Beam directions are rotated and projected onto the base plane (a laser tilted a little still works;
    its mount height does not matter: a planar laser sees its own plane).
    """
    r = np.asarray(ranges, dtype=float).ravel()
    a = angle_min + angle_increment * np.arange(len(r))
    R = np.asarray(rotation, dtype=float)
    d = R[:2, 0][:, None] * np.cos(a) + R[:2, 1][:, None] * np.sin(a)  # (2, N) beam directions in the plane
    norm = np.hypot(d[0], d[1])
    norm[norm < 1e-9] = np.nan  # a beam along the base's z axis: unusable
    r = r * norm
    span = abs(angle_increment) * len(r)
    return Scan(np.arctan2(d[1], d[0]), r, np.asarray(translation, dtype=float)[:2].copy(),
                span >= 2 * math.pi - 1.5 * abs(angle_increment), float(range_min), abs(float(angle_increment)))


@dataclass
class ScanDetections:
    """Objects (K, 3) = (x, y, r) with their shape (K,) ROUND / BOX and box data (K, 4) = (yaw, l1, l2, side),
    and segments (M, 4) = (x1, y1, x2, y2); all in the frame of the input points."""

    objects: np.ndarray
    shape: np.ndarray
    boxes: np.ndarray
    segments: np.ndarray
    origin: np.ndarray
    members: list  # per object, its returns (n, 2)
    returns: np.ndarray  # every valid return (N, 2)
    member_index: list = None  # per object, the indices of its returns in ``returns``

    @classmethod
    def empty(cls, origin=(0.0, 0.0)):
        return cls(np.zeros((0, 3)), np.zeros(0, dtype=int), np.zeros((0, 4)), np.zeros((0, 4)),
                   np.asarray(origin, dtype=float), [], np.zeros((0, 2)), [])


def groups(points: np.ndarray, ranges: np.ndarray, config: ScanConfig, full_circle: bool = False,
           increment: float = 0.0, beams=None) -> List[np.ndarray]:
    """Index arrays of consecutive returns (step 2); ``beams``: each return's beam index (a gap of m
    beams without a return between two returns allows m times the spacing, up to 3)."""
    n = len(points)
    if n == 0:
        return []
    k = config.distance_proportion * increment
    span = np.ones(n - 1) if beams is None else np.minimum(np.diff(beams), 3)
    gap = np.hypot(*(points[1:] - points[:-1]).T)
    breaks = np.flatnonzero(gap > config.max_group_distance + ranges[1:] * k * span) + 1
    bounds = np.concatenate([[0], breaks, [n]])
    out = [np.arange(bounds[k], bounds[k + 1]) for k in range(len(bounds) - 1)]
    if full_circle and len(out) > 1:
        d = float(np.hypot(*(points[0] - points[-1])))
        if d <= config.max_group_distance + ranges[0] * k:
            out[0] = np.concatenate([out.pop(), out[0]])
    return [g for g in out if len(g) >= config.min_group_points]


def tls_line(p: np.ndarray):
    """Total-least-squares line through points (n, 2): (centroid, unit direction)."""
    m = p.sum(axis=0) / len(p)
    q = p - m
    (cxx, cxy), (_, cyy) = q.T @ q
    theta = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)
    return m, np.array([math.cos(theta), math.sin(theta)])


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


def detect_scan(scan: Scan, config: ScanConfig) -> ScanDetections:
    """Objects and segments of one scan, in the scan's (base) frame."""
    keep = scan.valid(config.range_max)
    if not keep.any():
        return ScanDetections.empty(scan.origin)
    pts, rng = scan.points(keep), scan.ranges[keep]
    objs, segs, pieces, members, index = [], [], [], [], []
    for g in groups(pts, rng, config, scan.full_circle, scan.increment, np.flatnonzero(keep)):
        p = pts[g]
        c = p.sum(axis=0) / len(p)
        if 2.0 * float(np.sqrt(((p - c) ** 2).sum(axis=1).max())) <= config.max_object_size:
            objs.append(object_of(p, scan.origin, config))
            members.append(p)
            index.append(g)
        else:
            for sl in split(p, config):
                if sl.stop - sl.start >= 2:
                    segs.append(segment_of(p[sl]))
                    pieces.append(p[sl])
    segs = merge(segs, pieces, config)
    o = np.array(objs, dtype=float).reshape(-1, 8)
    return ScanDetections(o[:, :3].copy(), o[:, 3].astype(int), o[:, 4:].copy(),
                          np.array(segs, dtype=float).reshape(-1, 4), scan.origin.copy(), members, pts, index)


def free_space(scans: List[Scan], xy: np.ndarray, margin: float, range_max: float) -> np.ndarray:
    """For points (K, 2) in the scans' frame: True where some scan's beam at that bearing (and both
    neighbours) returned beyond the point by more than ``margin``: the laser sees through it."""
    q = np.asarray(xy, dtype=float).reshape(-1, 2)
    out = np.zeros(len(q), dtype=bool)
    for s in scans:
        n = len(s.angles)
        if n < 3 or len(q) == 0:
            continue
        good = s.valid(range_max)
        d = q - s.origin
        dist = np.hypot(d[:, 0], d[:, 1])
        bearing = np.arctan2(d[:, 1], d[:, 0])
        step = float(np.unwrap(s.angles[:2])[1] - s.angles[0])  # signed increment
        if abs(step) < 1e-9:
            continue
        rel = ((bearing - s.angles[0]) * math.copysign(1.0, step)) % (2 * math.pi)
        k = np.rint(rel / abs(step)).astype(int)
        res = np.abs(rel - k * abs(step)) <= 0.75 * abs(step)
        if s.full_circle:
            k %= n
        else:
            res &= (k >= 1) & (k <= n - 2)
        for dk in (-1, 0, 1):
            kk = (k + dk) % n
            res &= good[kk] & (np.nan_to_num(s.ranges[kk]) > dist + margin)
        out |= res
    return out
