"""One perception frame: points in the base frame + the base pose in the filter frame -> tracks.

Detections are found in the base frame (the height band is relative to the robot's base) and
moved rigidly into the filter's frame with the base pose (x, y, yaw), where the tracker runs.

- :meth:`Perception.frame`: clouds (depth cameras), unordered: band, clusters, circles; a cluster too
  large for a disc becomes segments (mbcbf.perception.segment.detect_cloud).  A circle whose cluster touches a
  camera's field-of-view edge (:meth:`Perception.prepare_cloud` flags those points) is cut by the view and
  slides as the camera moves: it goes to the tracker as ``occluded`` (no evidence of motion).  With
  ``static_map.clouds`` (off by default: a slow walker became structure) the clusters' band points use and teach
  the local static map as the laser's returns do: a wall piece that slides with the camera's view stays on the
  wall's fixed-frame cells, so it is structure, still.
- :meth:`Perception.scan_frame`: ordered laser scans (one or several, each already in the base
  frame): segments and objects (mbcbf.perception.scan), the local static map
  (mbcbf.perception.staticmap) that tells structure from motion, and the free-space test that ends
  a coasting track the laser sees through.
:meth:`Perception.obstacles` publishes the tracks as discs and the frame's segments as
mbcbf.obstacles.Segment with ``segment_margin``.
"""
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ..config import yaml_section
from ..obstacles import Segment
from .scan import Scan, ScanConfig, detect_scan, free_space
from .segment import SegmenterConfig, detect_cloud, in_range_mask, subsample_edges
from .segment_hold import SegmentHold
from .staticmap import StaticMap, StaticMapConfig
from .tracker import Tracker, TrackerConfig

SECTIONS = ("segmenter", "scan", "static_map", "tracker")


@dataclass(frozen=True)
class PerceptionConfig:
    """Sections ``segmenter``, ``scan``, ``static_map`` and ``tracker`` of config/perception.yaml."""

    segmenter: SegmenterConfig = field(default_factory=SegmenterConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)
    scan: ScanConfig = field(default_factory=ScanConfig)
    static_map: StaticMapConfig = field(default_factory=StaticMapConfig)

    @classmethod
    def from_dict(cls, data: Optional[Mapping[str, Any]], ignore: Sequence[str] = ()) -> "PerceptionConfig":
        data = dict(data or {})
        unknown = sorted(set(data) - set(SECTIONS) - set(ignore))
        if unknown:
            raise ValueError(f"unknown perception sections {unknown}; known: {list(SECTIONS)}")
        return cls(SegmenterConfig.from_dict(data.get("segmenter")), TrackerConfig.from_dict(data.get("tracker")),
                   ScanConfig.from_dict(data.get("scan")), StaticMapConfig.from_dict(data.get("static_map")))


def load_config(path: str, section: str = "obstacle_tracker") -> PerceptionConfig:
    """The perception sections of ``section`` in a YAML file (config/perception.yaml layout)."""
    params = yaml_section(path, section, required=False)
    return PerceptionConfig.from_dict({k: params.get(k) for k in SECTIONS})


def to_base(points: np.ndarray, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """Sensor-frame points (N, 3) -> base frame: R p + t."""
    return np.asarray(points, dtype=float).reshape(-1, 3) @ np.asarray(rotation).T + np.asarray(translation)


def to_frame(detections: np.ndarray, pose) -> np.ndarray:
    """Base-frame detections (K, 3) -> the filter frame for base pose [x, y, yaw]."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    out = np.array(detections, dtype=float).reshape(-1, 3)
    x, y = out[:, 0].copy(), out[:, 1].copy()
    out[:, 0], out[:, 1] = pose[0] + c * x - s * y, pose[1] + s * x + c * y
    return out


@dataclass
class Perception:
    """Segmenter + tracker; :meth:`frame` per sensor frame, ``tracker.obstacles(t)`` to publish."""

    config: PerceptionConfig = field(default_factory=PerceptionConfig)

    def __post_init__(self):
        self.tracker = Tracker(self.config.tracker)
        self.static_map = StaticMap(self.config.static_map)
        self.cloud_segments = np.zeros((0, 4))  # the last cloud frame's segments, filter frame (x1, y1, x2, y2),
        # then the earlier frames' pieces held out of view (static_map.segment_hold; 0: none)
        self.segment_hold = SegmentHold(self.config.static_map.segment_hold, self.config.static_map.hold_tolerance)
        self.scan_segments = np.zeros((0, 4))  # the last scan frame's segments
        self._last_pose = None  # (t, pose) of the last scan frame, for the sensor's velocity

    def prepare(self, cloud: np.ndarray, rotation, translation, subsampled: bool = False) -> np.ndarray:
        """A sensor's cloud (organized (H, W, 3) or (N, 3)) subsampled by ``stride`` (unless already
        ``subsampled``), range-limited, in the base frame."""
        return self.prepare_cloud(cloud, rotation, translation, subsampled)[0]

    def prepare_cloud(self, cloud: np.ndarray, rotation, translation, subsampled: bool = False):
        """(points (N, 3), edge (N,) bool): :meth:`prepare`'s points and which of them lie on the camera's
        field-of-view edge (the outermost columns / rows of the subsampled organized cloud,
        mbcbf.perception.segment.subsample_edges; none for an (N, 3) cloud), for :meth:`frame`."""
        seg = self.config.segmenter
        pts, edge = subsample_edges(cloud, 1 if subsampled else seg.stride, seg.edge_columns, seg.edge_rows)
        keep = in_range_mask(pts, seg.range_max)
        return to_base(pts[keep], rotation, translation), edge[keep]

    def frame(self, t: float, points_base: np.ndarray, pose, edge=None) -> np.ndarray:
        """Detect in the base-frame points (N, 3), update the tracks at t; returns the detections (filter frame).

        ``edge`` (N,) bool: the points on their camera's field-of-view edge (:meth:`prepare_cloud`; None: none);
        a circle with one of them goes to the tracker as occluded: it cannot make a track moving.  The tracker is
        given the robot's position: a track lost beside it (in the cameras' blind zone) is kept (tracker
        ``blind_radius``; scan frames do not: a laser sees round the robot, and through what left)."""
        found = detect_cloud(points_base, self.config.segmenter, self.config.scan, edge)
        det = to_frame(found.circles, pose)
        self.cloud_segments = self.segment_hold.update(t, segments_to_frame(found.segments, pose), det)
        if not self.config.static_map.clouds:
            self.tracker.update(t, det, occluded=found.truncated, robot=pose[:2])
            return det
        dynamic, owned = self._static_support(found.members, pose, t)
        self.tracker.update(t, det, None, dynamic, None, None, None, owned,
                            lambda xy: self.static_map.static_cells(xy, t), found.truncated, pose[:2])
        self._learn_map([(found.returns, found.member_index)], pose, t)
        return det

    def scan_frame(self, t: float, scans: Sequence[Scan], pose) -> np.ndarray:
        """Laser scans (each in the base frame) at t with the base pose [x, y, yaw] in the filter frame:
        segments, objects, static map, tracks.  Returns the objects (K, 3) in the filter frame."""
        cfg = self.config.scan
        dets = [detect_scan(s, cfg) for s in scans]
        objects = to_frame(np.concatenate([d.objects for d in dets]) if dets else np.zeros((0, 3)), pose)
        boxes = np.concatenate([np.column_stack([d.shape, d.boxes]) for d in dets]) if dets else np.zeros((0, 5))
        boxes[:, 1] += pose[2]
        dynamic, owned = self._static_support([m for d in dets for m in d.members], pose, t)
        self.scan_segments = segments_to_frame(np.concatenate([d.segments for d in dets]) if dets else [], pose)
        inverse = inverse_pose(pose)

        def seen_free(xy):
            return free_space(list(scans), to_frame_xy(xy, inverse), cfg.free_margin, cfg.range_max)

        ego = None
        if self._last_pose is not None and t - self._last_pose[0] > 1e-3:
            ego = (np.asarray(pose[:2], dtype=float) - self._last_pose[1][:2]) / (t - self._last_pose[0])
        self._last_pose = (t, np.asarray(pose, dtype=float))
        sensor = to_frame_xy(scans[0].origin, pose)[0] if scans else None
        occluded = np.concatenate([d.occluded for d in dets]) if dets else np.zeros(0, dtype=bool)
        self.tracker.update(t, objects, boxes, dynamic, seen_free, ego, sensor, owned,
                            lambda xy: self.static_map.static_cells(xy, t), occluded)
        self._learn_map([(d.returns, d.member_index) for d in dets], pose, t)
        return objects

    def _static_support(self, parts: Sequence[np.ndarray], pose, t: float):
        """Per detection, its returns (n_k, 2) in the base frame -> (dynamic (K,), owned = (owner (K,), own (K,))):
        the fraction off the static map's structure and its owner (StaticMap.static_owned), for Tracker.update."""
        members = np.split(to_frame_xy(np.concatenate(parts), pose), np.cumsum([len(m) for m in parts])[:-1]) \
            if parts else []
        static, owner, own = self.static_map.static_owned(members, t)
        return 1.0 - static, (owner, own)

    def _learn_map(self, sources, pose, t: float) -> None:
        """The map learns from the frame's returns, given per source as (returns (n, 2) in the base frame, the
        indices of each detection's returns), detections numbered across the sources as given to the tracker:
        from every return but those of moving tracks (a mover, even a slow one whose body overlaps its last
        footprint, never makes its own cells static); a track's returns own their new cells."""
        keep, owners, k0 = [], [], 0
        moving = set(self.tracker.moving_detections)
        ids = self.tracker.detection_ids
        for returns, member_index in sources:
            mask = np.ones(len(returns), dtype=bool)
            who = np.full(len(returns), -1, dtype=np.int64)
            for j, idx in enumerate(member_index):
                if k0 + j in moving:
                    mask[idx] = False
                who[idx] = ids[k0 + j]
            keep.append(returns[mask])
            owners.append(who[mask])
            k0 += len(member_index)
        self.static_map.add(to_frame_xy(np.concatenate(keep), pose) if keep else [], t,
                            np.concatenate(owners) if owners else None)

    @property
    def segments(self) -> np.ndarray:
        """The segments to publish (M, 4): the last cloud frame's and the last scan frame's."""
        return np.concatenate([self.cloud_segments, self.scan_segments])

    def obstacles(self, t: float) -> list:
        """The tracks (discs, mbcbf.obstacles.Obstacle) and the last frame's segments (Segment) to publish."""
        margin = self.config.scan.segment_margin
        segs = [Segment(*map(float, s), margin=margin) for s in self.segments
                if math.hypot(s[2] - s[0], s[3] - s[1]) >= 1e-3]
        return self.tracker.obstacles(t) + segs


def to_frame_xy(xy, pose) -> np.ndarray:
    """Base-frame points (n, 2) -> the filter frame for base pose [x, y, yaw]."""
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.column_stack([pose[0] + c * p[:, 0] - s * p[:, 1], pose[1] + s * p[:, 0] + c * p[:, 1]])


def inverse_pose(pose) -> np.ndarray:
    """The pose [x, y, yaw] of the filter frame in the base frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([-c * pose[0] - s * pose[1], s * pose[0] - c * pose[1], -pose[2]])


def segments_to_frame(segments, pose) -> np.ndarray:
    seg = np.asarray(segments, dtype=float).reshape(-1, 4)
    return np.column_stack([to_frame_xy(seg[:, :2], pose), to_frame_xy(seg[:, 2:], pose)]).reshape(-1, 4)
