"""Points -> circle detections: height band, xy voxel grid, Euclidean clusters (KD-tree), circle fit.

1. Height band: keep the finite points with z_min <= z <= z_max in the base frame (removes the
   ground and anything overhead, e.g. a table top the robot passes under).
2. Voxel grid in xy (``voxel`` m): one point per occupied cell, the mean of its points.  This bounds
   the work by the obstacles' outline, not by the camera resolution.
3. Clusters: cells closer than ``cluster_tolerance`` are connected (scipy cKDTree.query_pairs and
   the connected components of that graph); clusters with fewer than ``min_points`` cells are noise.
4. A circle per cluster, fitted to the band points of its cells: the algebraic (Kasa) fit,
   refined by Gauss-Newton on the geometric error sum (|p_i - c| - r)^2.  A cluster whose fit fails or gives a
   radius outside [min_radius, max_radius] (a wall, a flat face) gets its enclosing circle about the centroid,
   which is conservative.  The reported radius is never smaller than the largest distance of a cluster point
   from the centre, so the circle covers every point seen.
5. A cluster whose circle would be larger than ``max_radius`` (a wall) is no disc: its points, ordered by bearing
   from the base origin as a laser would see them (cloud_cuts.bearing_scan), are split into line segments
   (:func:`detect_parts`, mbcbf.perception.scan.segments_of).  No disc is ever larger than max_radius.
6. Truncated clusters (:func:`detect_cloud`): a cluster with a point on a camera's field-of-view edge (the
   outermost ``edge_columns`` image columns on each side, and ``edge_rows`` rows at the top and bottom, of the
   organized cloud after the subsampling: :func:`subsample_edges`) is cut by the view: as the camera moves, its
   visible piece slides with it (a wall seen by a side camera), so its motion is no evidence that the object
   moves.  Its circle is flagged ``truncated``; mbcbf.perception.pipeline passes the flag to the tracker as
   ``occluded`` (mbcbf.perception.motion: an occluded detection cannot make a track moving).  The rows are off by
   default: the top and bottom rows cut an object's height, not its outline in xy (a person near the camera
   reaches above the top row and still moves).
7. Hidden ends: a circle with a nearer point just beyond a bearing end is ``truncated`` too (cloud_cuts.hidden_end).
8. ``round_discs``: a disc only if the circle's centre lies beyond its points (cloud_cuts.round_body); else step 5.
9. ``join_overlap``: one body, one cluster.  Before steps 5-8, clusters whose step-4 circles are fits (arcs: not the
   enclosing-circle fallback of a flat face) and overlap so that one's centre lies inside the other's circle are
   one body seen in pieces, and are joined (cloud_cuts.overlapping_groups; the union then goes through steps 5-8):
   the front camera's and a side camera's views leave a blind strip about 0.28 m wide along +-43.5 deg, which cuts
   a person in it into two arcs -- two detections, each on its camera's view edge, whose circles are nearly the
   same.  The tracker then had two tracks of one person, the moving one starved and lost, the new one never made
   moving (its detections are cut by the view): the filter saw a person walking at the robot as standing for 2.8 s
   (sensed corridor 10, seed 1).  A joined cluster is not ``truncated`` by its points on the view's edges (they lie
   between its pieces: the outline is seen on both sides of the cut, which pins the circle), only by a hidden end
   (step 7).
10. ``flat_chords``: a cluster that is no disc (step 8) but too thin in bearing for step 5's segments (a far wall's
   piece at a grazing angle falls in one ``bearing_step`` bin: one point) was a disc all the same, its enclosing
   circle (r up to 0.22 m) centred on the wall: in the sensed corridor 5 such discs a frame on each wall narrowed it
   by 0.2-0.3 m.  With the flag it is the segment along its points' total-least-squares line when every point lies
   within the laser's ``max_split_distance`` of that line (mbcbf.perception.lines.flat_chord); else still a disc.
11. ``min_sagitta`` > 0: step 4's fit counts only where its arc's curvature was seen: the sagitta of the
   cluster's chord on the fitted circle, r - sqrt(r^2 - (c / 2)^2) (c: the points' extent across the line from
   their mean to the centre), must be at least this; else the cluster gets the enclosing circle as a flat face
   does (and steps 8 and 10 make it a segment).  A 5 cm strip of a door post's end on a view's edge (509 points
   along x = const) was fitted a circle of r 0.22 m centred 0.21 m behind the wall; its track, held and grown
   while out of view, was published at r 0.63 m and reached 0.37 m into the doorway (the building demo with sensed
   obstacles: the filter's h -0.23 m in the door).  A person's arc seen from the cameras keeps its fit: its
   sagitta is centimetres (a 0.25 m body's 10 cm sliver: 5 mm).
"""
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..config import FromDict
from .cloud_cuts import bearing_scan, hidden_end, overlapping_groups, round_body, sagitta
from .lines import flat_chord


@dataclass(frozen=True)
class SegmenterConfig(FromDict):
    """Parameters of the segmentation (config/perception.yaml, section segmenter)."""

    z_min: float = 0.05  # height band in the base frame [m]: lower edge (ground removed below)
    z_max: float = 1.8  # upper edge (overhead points removed above) [m]
    range_max: float = 8.0  # points farther than this from the sensor are dropped [m]
    stride: int = 8  # organized clouds: every stride-th row and column (640 x 480 -> 80 x 60)
    voxel: float = 0.05  # xy grid cell [m]
    cluster_tolerance: float = 0.15  # cells closer than this belong to one cluster [m]
    min_points: int = 4  # clusters with fewer cells are dropped as noise
    min_radius: float = 0.05  # fitted radii outside [min_radius, max_radius] -> enclosing circle [m]
    max_radius: float = 1.0
    edge_columns: int = 1  # organized clouds: the outermost columns on each side (after stride) are the view's edge
    edge_rows: int = 0  # ... and the outermost rows at the top and bottom (0: none; module docstring, step 6)
    hidden_end_angle: float = 0.1  # a circle's bearing end with a nearer point within this angle beyond it [rad]
    hidden_end_gap: float = 0.3  # ... nearer by more than this [m] is hidden: step 7 (angle 0: off)
    round_discs: bool = False  # step 8: a disc only for a cluster whose circle's centre lies beyond its points
    bearing_step: float = 0.0  # step 5: > 0, a segment cluster keeps its nearest point per bearing bin [rad]
    join_overlap: bool = False  # step 9: clusters whose circles contain each other's centres are one body
    flat_chords: bool = False  # step 10: a cluster that is no round body and too thin for segments is its chord
    min_sagitta: float = 0.0  # step 11: a fitted circle whose arc over the cluster bulges less than this is no fit
                              # (the cluster is flat: the enclosing circle, as a wall's) [m]; 0: off

    def __post_init__(self):
        for name in ("z_max", "range_max", "voxel", "cluster_tolerance", "min_radius", "max_radius"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"SegmenterConfig.{name} must be a finite number > 0; got {value!r}")
        if not math.isfinite(self.z_min) or self.z_min >= self.z_max:
            raise ValueError(f"SegmenterConfig: need z_min < z_max; got {self.z_min!r}, {self.z_max!r}")
        for name, low in (("stride", 1), ("min_points", 1), ("edge_columns", 0), ("edge_rows", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"SegmenterConfig.{name} must be an integer >= {low}; got {value!r}")
        for name in ("round_discs", "join_overlap", "flat_chords"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"SegmenterConfig.{name} must be true or false; got {getattr(self, name)!r}")
        for name in ("hidden_end_angle", "hidden_end_gap", "bearing_step", "min_sagitta"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
                raise ValueError(f"SegmenterConfig.{name} must be a finite number >= 0; got {value!r}")
        if self.min_radius >= self.max_radius:
            raise ValueError("SegmenterConfig: need min_radius < max_radius")


def band(points: np.ndarray, z_min: float, z_max: float) -> np.ndarray:
    """The finite points (N, 3) with z_min <= z <= z_max, as xy, shape (K, 2)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return p[band_mask(p, z_min, z_max), :2]


def band_mask(points: np.ndarray, z_min: float, z_max: float) -> np.ndarray:
    """Which points (N, 3) :func:`band` keeps, shape (N,) bool."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    keep = np.isfinite(p).all(axis=1)
    keep[keep] = (p[keep, 2] >= z_min) & (p[keep, 2] <= z_max)
    return keep


def voxel_xy(xy: np.ndarray, size: float, return_inverse: bool = False):
    """One point per occupied size x size cell: the mean of the cell's points, shape (K, 2).

    With ``return_inverse`` also the cell index of every input point, shape (N,).
    """
    if len(xy) == 0:
        empty = xy.reshape(0, 2)
        return (empty, np.zeros(0, dtype=np.int64)) if return_inverse else empty
    cells = np.floor(xy / size).astype(np.int64)
    key = (cells[:, 0] << 32) + (cells[:, 1] & 0xFFFFFFFF)
    _, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    out = np.empty((len(counts), 2))
    out[:, 0] = np.bincount(inverse, xy[:, 0]) / counts
    out[:, 1] = np.bincount(inverse, xy[:, 1]) / counts
    return (out, inverse) if return_inverse else out


def clusters(xy: np.ndarray, tolerance: float, min_points: int):
    """Lists of point indices, one per cluster of at least min_points points."""
    n = len(xy)
    if n == 0:
        return []
    pairs = cKDTree(xy).query_pairs(tolerance, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    n_comp, labels = connected_components(graph, directed=False)
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(n_comp + 1))
    return [order[bounds[k]:bounds[k + 1]] for k in range(n_comp) if bounds[k + 1] - bounds[k] >= min_points]


def fit_circle(xy: np.ndarray, iterations: int = 10):
    """(cx, cy, r) minimising sum (|p_i - c| - r)^2: Kasa's algebraic fit, then Gauss-Newton.

    Returns None when the points are (nearly) collinear or the fit diverges.
    """
    p = np.asarray(xy, dtype=float)
    m = p.mean(axis=0)
    q = p - m  # centred for conditioning
    A = np.column_stack([q, np.ones(len(q))])
    rhs = (q ** 2).sum(axis=1)
    sol, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    c = 0.5 * sol[:2]
    r2 = sol[2] + c @ c
    if not np.isfinite(r2) or r2 <= 0:
        return None
    r = math.sqrt(r2)
    n = float(len(q))
    for _ in range(iterations):  # Gauss-Newton on e_i = |q_i - c| - r, normal equations written out
        dx, dy = q[:, 0] - c[0], q[:, 1] - c[1]
        dist = np.sqrt(dx * dx + dy * dy)
        if dist.min() < 1e-9:
            return None
        ux, uy, e = dx / dist, dy / dist, dist - r
        # J = [-ux, -uy, -1]; solve (J^T J) step = -J^T e
        JtJ = np.array([[ux @ ux, ux @ uy, ux.sum()], [ux @ uy, uy @ uy, uy.sum()], [ux.sum(), uy.sum(), n]])
        rhs = np.array([ux @ e, uy @ e, e.sum()])
        try:
            step = np.linalg.solve(JtJ, rhs)
        except np.linalg.LinAlgError:
            return None
        c, r = c + step[:2], r + step[2]
        if not (np.all(np.isfinite(c)) and np.isfinite(r)):
            return None
        if np.abs(step).max() < 1e-7:
            break
    return c[0] + m[0], c[1] + m[1], abs(r)


def circle_of(xy: np.ndarray, config: SegmenterConfig):
    """The detection circle (cx, cy, r) of one cluster (see the module docstring, step 4)."""
    return fitted_circle(xy, config)[0]


def fitted_circle(xy: np.ndarray, config: SegmenterConfig):
    """(:func:`circle_of`'s circle, whether it is the fitted circle: False for the enclosing-circle fallback)."""
    fit = fit_circle(xy) if len(xy) >= 3 else None
    if fit is None or not config.min_radius <= fit[2] <= config.max_radius:
        return enclosing_circle(xy, config), False
    cx, cy, r = fit
    if config.min_sagitta > 0.0 and sagitta(xy, cx, cy, r) < config.min_sagitta:  # step 11: no curvature seen
        return enclosing_circle(xy, config), False
    cover = float(np.hypot(xy[:, 0] - cx, xy[:, 1] - cy).max())
    return (cx, cy, max(r, cover)), True


def enclosing_circle(xy: np.ndarray, config: SegmenterConfig):
    """The circle about the points' centroid that covers them (by half a voxel), at least min_radius: a cluster's
    circle when no fit holds (step 4)."""
    c = xy.mean(axis=0)
    return c[0], c[1], max(float(np.hypot(*(xy - c).T).max()) + 0.5 * config.voxel, config.min_radius)


def detect(points_base: np.ndarray, config: SegmenterConfig) -> np.ndarray:
    """Circle detections (K, 3) = (x, y, r) in the base frame from points (N, 3) in the base frame.

    Clusters are found on the voxel cells; each circle is fitted to the band points of its cells
    (all of them, so the fit does not jitter with the grid as an obstacle moves).  Circles of any size.
    """
    return np.array([c for c, _, _ in _cluster_points(points_base, config)], dtype=float).reshape(-1, 3)


def detect_parts(points_base: np.ndarray, config: SegmenterConfig, scan_config=None):
    """(circles (K, 3), segments (M, 4)) in the base frame: step 5 of the module docstring."""
    found = detect_cloud(points_base, config, scan_config)
    return found.circles, found.segments


@dataclass(frozen=True)
class CloudDetections:
    """What :func:`detect_cloud` finds in one cloud, in the base frame."""

    circles: np.ndarray  # (K, 3) = (x, y, r)
    segments: np.ndarray  # (M, 4) = (x1, y1, x2, y2): the clusters too large for a disc
    truncated: np.ndarray  # (K,) bool: the circle's cluster has a point on a camera's field-of-view edge
    returns: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (n, 2): every cluster's band points
    member_index: tuple = ()  # (K,): per circle, the indices of its cluster's points in ``returns``

    @property
    def members(self) -> list:
        """Per circle, its cluster's band points (n_k, 2) (a laser detection's ``members``)."""
        return [self.returns[i] for i in self.member_index]


def detect_cloud(points_base: np.ndarray, config: SegmenterConfig, scan_config=None, edge=None) -> CloudDetections:
    """Steps 1-10 of the module docstring on points (N, 3) in the base frame.

    ``edge`` (N,) bool: the point lies on its camera's field-of-view edge (:func:`subsample_edges`; None: no
    point does).  The circles and segments do not depend on it: they are those of :func:`detect_parts`.
    """
    from .scan import ScanConfig, segments_of

    sc = scan_config if scan_config is not None else ScanConfig()
    circles, segments, truncated, returns, index, n = [], [], [], [], [], 0
    xy, parts, flags = _clustered(points_base, config, edge)
    polar, hide = (np.arctan2(xy[:, 1], xy[:, 0]), np.hypot(xy[:, 0], xy[:, 1])), config.hidden_end_angle
    fits = [fitted_circle(xy[i], config) for i in parts]
    fitted, joined = [c for c, _ in fits], [False] * len(parts)
    if config.join_overlap and len(parts) > 1:  # step 9: only clusters whose circle is a fit (an arc of a body);
        # a box's flat face has the enclosing circle (joined to its corner: a circle round the box, 0.41 m for 0.45 m)
        arcs = np.array([c if ok else (c[0], c[1], math.inf) for c, ok in fits], dtype=float)
        groups = overlapping_groups(arcs, config.max_radius)
        fitted = [fitted[g[0]] if len(g) == 1 else circle_of(xy[np.concatenate([parts[k] for k in g])], config)
                  for g in groups]
        parts, joined = [np.concatenate([parts[k] for k in g]) for g in groups], [len(g) > 1 for g in groups]
    for i, circle, both_sides in zip(parts, fitted, joined):
        pts, n = xy[i], n + len(i)
        returns.append(pts)
        small = circle[2] <= config.max_radius
        disc = small and (not config.round_discs or round_body(pts, circle))
        pieces = [] if disc else segments_of(bearing_scan(pts, config.bearing_step), sc)  # steps 5 and 8
        if not disc and not pieces and config.flat_chords:  # step 10: too thin in bearing for a segment
            chord = flat_chord(pts, sc.max_split_distance)
            pieces = [] if chord is None else [chord]
        if small and not pieces:  # a round body, or too few points for a segment: a disc
            circles.append(circle)
            # a joined body's view edges lie between its pieces: its outline is seen on both sides (step 9)
            truncated.append((bool(flags[i].any()) and not both_sides) or hidden_end(polar, i, hide,
                                                                                     config.hidden_end_gap))
            index.append(np.arange(n - len(pts), n))
        segments += pieces
    return CloudDetections(np.array(circles, dtype=float).reshape(-1, 3),
                           np.array(segments, dtype=float).reshape(-1, 4), np.array(truncated, dtype=bool),
                           np.concatenate(returns) if returns else np.zeros((0, 2)), tuple(index))


def _clustered(points_base: np.ndarray, config: SegmenterConfig, edge=None):
    """(band points xy (n, 2), the point indices of each cluster, per band point: on a field-of-view edge)."""
    p = np.asarray(points_base, dtype=float).reshape(-1, 3)
    keep = band_mask(p, config.z_min, config.z_max)
    if edge is None:
        flags = np.zeros(int(keep.sum()), dtype=bool)
    else:
        e = np.asarray(edge, dtype=bool).reshape(-1)
        if len(e) != len(p):
            raise ValueError(f"edge must have one flag per point ({len(p)}); got {len(e)}")
        flags = e[keep]
    xy = p[keep, :2]
    cells, inverse = voxel_xy(xy, config.voxel, return_inverse=True)
    groups = clusters(cells, config.cluster_tolerance, config.min_points)
    label = np.full(len(cells), -1)
    for k, idx in enumerate(groups):
        label[idx] = k
    point_label = label[inverse]
    order = np.argsort(point_label, kind="stable")
    bounds = np.searchsorted(point_label[order], np.arange(len(groups) + 1))
    return xy, [order[bounds[k]:bounds[k + 1]] for k in range(len(groups))], flags


def _cluster_points(points_base: np.ndarray, config: SegmenterConfig, edge=None):
    """(circle (x, y, r), band points (n, 2), truncated: one of them is on a field-of-view edge) per cluster."""
    xy, parts, flags = _clustered(points_base, config, edge)
    return [(circle_of(xy[i], config), xy[i], bool(flags[i].any())) for i in parts]


def organized_subsample(cloud: np.ndarray, stride: int) -> np.ndarray:
    """Every stride-th row and column of an organized cloud (H, W, 3) as (N, 3); an (N, 3) cloud is
    taken every stride**2-th point."""
    c = np.asarray(cloud)
    if c.ndim == 3:
        return c[::stride, ::stride].reshape(-1, 3)
    return c.reshape(-1, 3)[:: stride * stride]


def subsample_edges(cloud: np.ndarray, stride: int, columns: int = 1, rows: int = 0):
    """(points (N, 3), edge (N,) bool): :func:`organized_subsample` of the cloud, and which of its points lie on
    the outermost ``columns`` columns on each side or ``rows`` rows at the top and bottom of the subsampled image
    (the field-of-view edge, module docstring step 6).  An (N, 3) cloud has no image: no point is on its edge."""
    c = np.asarray(cloud)
    if c.ndim != 3:
        pts = organized_subsample(c, stride)
        return pts, np.zeros(len(pts), dtype=bool)
    sub = c[::stride, ::stride]
    h, w = sub.shape[:2]
    edge = np.zeros((h, w), dtype=bool)
    if columns > 0:
        edge[:, :columns] = edge[:, max(w - columns, 0):] = True
    if rows > 0:
        edge[:rows] = edge[max(h - rows, 0):] = True
    return sub.reshape(-1, 3), edge.reshape(-1)


def in_range(points: np.ndarray, range_max: float) -> np.ndarray:
    """Points (N, 3) in the sensor frame within range_max of its origin (NaN rows dropped)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return p[in_range_mask(p, range_max)]


def in_range_mask(points: np.ndarray, range_max: float) -> np.ndarray:
    """Which points (N, 3) :func:`in_range` keeps, shape (N,) bool."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    with np.errstate(invalid="ignore"):
        return np.einsum("ij,ij->i", p, p) <= range_max ** 2
