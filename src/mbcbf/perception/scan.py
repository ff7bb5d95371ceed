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
     extents a track has shown (the far faces are hidden), see mbcbf.perception.boxes.
   The reported radius covers every return of the group.

Steps 4 and 5 are in mbcbf.perception.lines and mbcbf.perception.shapes; parameters in
mbcbf.perception.scan_config.  The output (:class:`ScanDetections`) is in the base frame;
:func:`free_space` answers "does the laser see through this point" for the tracker's coasting test.
"""
import math
from dataclasses import dataclass
from typing import List

import numpy as np

from .line_kernel import segments_of_ordered
from .lines import merge, segment_of, segments_of, split, tls_line
from .scan_config import ScanConfig
from .shape_kernel import occluded, shapes_of_ordered
from .shapes import BOX, ROUND, kasa, lshape, object_of

__all__ = ["BOX", "ROUND", "Scan", "ScanConfig", "ScanDetections", "compile_kernels", "detect_scan", "free_space",
           "groups", "kasa", "lshape", "merge", "object_of", "scan_from_laser", "segment_of", "segments_of", "split",
           "tls_line"]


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
    layout: "Layout" = None  # the beams' cos, sin and signed step (None: worked out from angles when needed)

    def __post_init__(self):
        if self.layout is None or len(self.layout.cos) != len(self.angles):
            self.layout = None

    def geometry(self) -> "Layout":
        """The beams' :class:`Layout` (worked out once per scan when it came without one)."""
        if self.layout is None:
            self.layout = Layout.of(self.angles)
        return self.layout

    def valid(self, range_max: float) -> np.ndarray:
        r = self.ranges
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r >= self.range_min) & (r <= range_max)

    def points(self, keep: np.ndarray) -> np.ndarray:
        g = self.geometry()
        r = self.ranges[keep]
        out = np.empty((len(r), 2))
        np.multiply(r, g.cos[keep], out=out[:, 0])
        np.multiply(r, g.sin[keep], out=out[:, 1])
        out += self.origin[:2]
        return out


@dataclass(frozen=True)
class Layout:
    """What a scan's beam directions give every scan of that layout: cos and sin of each beam's angle in the
    base frame, and the signed angular increment [rad] (:func:`free_space`).  :func:`scan_from_laser` keeps
    one per laser layout (the angles, mount and beam count of a laser do not change between its scans)."""

    cos: np.ndarray
    sin: np.ndarray
    step: float

    @classmethod
    def of(cls, angles: np.ndarray) -> "Layout":
        a = np.asarray(angles, dtype=float)
        step = float(np.unwrap(a[:2])[1] - a[0]) if len(a) >= 2 else 0.0
        return cls(_frozen(np.cos(a)), _frozen(np.sin(a)), step)


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


_LAYOUTS = {}  # (beams, angle_min, angle_increment, rotation) -> (angles, norm, Layout), see scan_from_laser


def scan_from_laser(ranges, angle_min: float, angle_increment: float, rotation, translation,
                    range_min: float = 0.0) -> Scan:
    """A LaserScan's beams moved into the base frame by the sensor's rotation (3, 3) and translation (3,).

    Beam directions are rotated and projected onto the base plane (a laser tilted a little still works;
    its mount height does not matter: a planar laser sees its own plane).
    """
    r = np.asarray(ranges, dtype=float).ravel()
    R = np.asarray(rotation, dtype=float)
    key = (len(r), float(angle_min), float(angle_increment), R[:2, :2].tobytes())
    known = _LAYOUTS.get(key)
    if known is None:  # the beams' directions, once per laser layout (the same arithmetic every scan would do)
        a = angle_min + angle_increment * np.arange(len(r))
        d = R[:2, 0][:, None] * np.cos(a) + R[:2, 1][:, None] * np.sin(a)  # (2, N) beam directions in the plane
        norm = np.hypot(d[0], d[1])
        norm[norm < 1e-9] = np.nan  # a beam along the base's z axis: unusable
        angles = _frozen(np.arctan2(d[1], d[0]))
        known = (angles, _frozen(norm), Layout.of(angles))
        if len(_LAYOUTS) >= 64:  # a bound, should a caller vary the layout every scan
            _LAYOUTS.clear()
        _LAYOUTS[key] = known
    angles, norm, layout = known
    r = r * norm
    span = abs(angle_increment) * len(r)
    return Scan(angles, r, np.asarray(translation, dtype=float)[:2].copy(),
                span >= 2 * math.pi - 1.5 * abs(angle_increment), float(range_min), abs(float(angle_increment)),
                layout)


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
    occluded: np.ndarray = None  # per object: something nearer beside an end (:func:`occluded_ends`)

    @classmethod
    def empty(cls, origin=(0.0, 0.0)):
        return cls(np.zeros((0, 3)), np.zeros(0, dtype=int), np.zeros((0, 4)), np.zeros((0, 4)),
                   np.asarray(origin, dtype=float), [], np.zeros((0, 2)), [])


def groups(points: np.ndarray, ranges: np.ndarray, config: ScanConfig, full_circle: bool = False,
           increment: float = 0.0, beams=None) -> List[np.ndarray]:
    """Index arrays of consecutive returns (step 2); ``beams``: each return's beam index (a gap of m
    beams without a return between two returns allows m times the spacing, up to 3)."""
    order, offsets = ordered_groups(points, ranges, config, full_circle, increment, beams)
    return [order[a:b] for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist())]


def ordered_groups(points: np.ndarray, ranges: np.ndarray, config: ScanConfig, full_circle: bool = False,
                   increment: float = 0.0, beams=None):
    """:func:`groups` as one index array, the groups one after the other, and their offsets (G + 1,): group g
    is order[offsets[g]:offsets[g + 1]]."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(1, dtype=np.int64)
    k = config.distance_proportion * increment
    span = np.ones(n - 1) if beams is None else np.minimum(np.diff(beams), 3)
    gap = np.hypot(*(points[1:] - points[:-1]).T)
    breaks = np.flatnonzero(gap > config.max_group_distance + ranges[1:] * k * span) + 1
    bounds = np.concatenate([[0], breaks, [n]])
    order = np.arange(n)
    if full_circle and len(bounds) > 2:
        d = float(np.hypot(*(points[0] - points[-1])))
        if d <= config.max_group_distance + ranges[0] * k:  # the last group goes on in the first
            last = int(bounds[-2])
            order = np.concatenate([order[last:], order[:last]])
            bounds = np.concatenate([[0], bounds[1:-1] + (n - last)])
    sizes = np.diff(bounds)
    big = sizes >= config.min_group_points
    if not big.all():
        order = order[np.repeat(big, sizes)]
        bounds = np.concatenate([[0], np.cumsum(sizes[big])])
    return order, bounds


def detect_scan(scan: Scan, config: ScanConfig) -> ScanDetections:
    """Objects and segments of one scan, in the scan's (base) frame."""
    keep = scan.valid(config.range_max)
    if not keep.any():
        return ScanDetections.empty(scan.origin)
    pts, rng = scan.points(keep), scan.ranges[keep]
    order, offsets = ordered_groups(pts, rng, config, scan.full_circle, scan.increment, np.flatnonzero(keep))
    p = pts[order]  # the groups' returns, one group after the other
    is_object, rows = shapes_of_ordered(p, offsets, scan.origin, config)  # step 5, compiled (shapes.object_of)
    sizes = np.diff(offsets)
    structure = ~is_object
    segs = segments_of_ordered(p[np.repeat(structure, sizes)], np.concatenate([[0], np.cumsum(sizes[structure])]),
                               config)  # step 4
    bounds = [(a, b) for a, b, obj in zip(offsets[:-1].tolist(), offsets[1:].tolist(), is_object.tolist()) if obj]
    index = [order[a:b] for a, b in bounds]
    o = rows[is_object]
    return ScanDetections(o[:, :3].copy(), o[:, 3].astype(int), o[:, 4:].copy(), segs, scan.origin.copy(),
                          [p[a:b] for a, b in bounds], pts, index, occluded_ends(scan, keep, index, config))


def occluded_ends(scan: Scan, keep: np.ndarray, index, config: ScanConfig, reach: int = 3) -> np.ndarray:
    """Per object (index arrays into the valid returns): True when, beside its first or last return, the
    nearest valid beam within ``reach`` beams (beams without a return skipped, as in :func:`groups`)
    returned nearer by more than ``max_group_distance``: something in front hides that end, so the
    visible extent (and its centre) moves with the view, not with the object."""
    if not index:
        return np.zeros(0, dtype=bool)
    beams = np.flatnonzero(keep)
    first = beams[[g[0] for g in index]]
    last = beams[[g[-1] for g in index]]
    return occluded(scan.ranges, keep, first, last, scan.full_circle, float(config.max_group_distance), reach)


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the scan path's kernels now (segmentation, static map, box completion,
    gating): the first scan otherwise waits for them (tens of seconds when nothing is cached).
    nodes/obstacle_tracker calls it before it subscribes."""
    from .boxes import completion
    from .pipeline import Perception  # the pipeline uses this module

    completion(0.4, 0.2, False, 0.0, (1.0, 0.0, 0.3, 0.1, 1.0))

    a = np.linspace(-1.0, 1.0, 60)
    detect_scan(Scan(a, np.r_[np.full(30, 1.0), np.full(30, 3.0)], np.zeros(2), increment=float(a[1] - a[0])),
                ScanConfig())
    perception = Perception()
    b = np.linspace(-0.6, 0.6, 120)
    for k in range(4):  # a wall, and a box corner in front of it whose far face shows from the third frame
        r = np.full(len(b), 3.0)
        r[40:60] = 1.5 + 0.002 * k
        r[60:65 + 5 * (k >= 2)] = np.linspace(1.5, 1.7, 5 + 5 * (k >= 2))
        perception.scan_frame(0.1 * k, [Scan(b, r, np.zeros(2), increment=float(b[1] - b[0]))], np.zeros(3))
    perception.obstacles(0.4)


def free_space(scans: List[Scan], xy: np.ndarray, margin: float, range_max: float) -> np.ndarray:
    """For points (K, 2) in the scans' frame: True where some scan's beam at that bearing (and both
    neighbours) returned beyond the point by more than ``margin``: the laser sees through it."""
    q = np.asarray(xy, dtype=float).reshape(-1, 2)
    out = np.zeros(len(q), dtype=bool)
    for s in scans:
        n = len(s.angles)
        if n < 3 or len(q) == 0:
            continue
        step = s.geometry().step  # signed increment
        if abs(step) < 1e-9:
            continue
        with np.errstate(invalid="ignore"):  # a valid beam's range, -inf where the beam has no return
            beyond = np.where(s.valid(range_max), s.ranges, -np.inf)
        d = q - s.origin
        dist = np.hypot(d[:, 0], d[:, 1])
        bearing = np.arctan2(d[:, 1], d[:, 0])
        rel = ((bearing - s.angles[0]) * math.copysign(1.0, step)) % (2 * math.pi)
        k = np.rint(rel / abs(step)).astype(int)
        res = np.abs(rel - k * abs(step)) <= 0.75 * abs(step)
        if s.full_circle:
            k %= n
        else:
            res &= (k >= 1) & (k <= n - 2)
        far = dist + margin
        for dk in (-1, 0, 1):
            res &= beyond[(k + dk) % n] > far
        out |= res
    return out
