"""One perception frame: points in the base frame + the base pose in the filter frame -> tracks.

Detections are found in the base frame (the height band is relative to the robot's base) and
moved rigidly into the filter's frame with the base pose (x, y, yaw), where the tracker runs.
"""
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Optional, Sequence

import numpy as np
import yaml

from .segment import SegmenterConfig, detect, in_range, organized_subsample
from .tracker import Tracker, TrackerConfig


@dataclass(frozen=True)
class PerceptionConfig:
    """Sections ``segmenter`` and ``tracker`` of config/perception.yaml."""

    segmenter: SegmenterConfig = field(default_factory=SegmenterConfig)
    tracker: TrackerConfig = field(default_factory=TrackerConfig)

    @classmethod
    def from_dict(cls, data: Optional[Mapping[str, Any]], ignore: Sequence[str] = ()) -> "PerceptionConfig":
        data = dict(data or {})
        unknown = sorted(set(data) - {"segmenter", "tracker"} - set(ignore))
        if unknown:
            raise ValueError(f"unknown perception sections {unknown}; known: ['segmenter', 'tracker']")
        return cls(SegmenterConfig.from_dict(data.get("segmenter")), TrackerConfig.from_dict(data.get("tracker")))


def load_config(path: str, section: str = "obstacle_tracker") -> PerceptionConfig:
    """The segmenter and tracker of ``section`` in a YAML file (config/perception.yaml layout)."""
    with open(path) as fh:
        doc = yaml.safe_load(fh) or {}
    params = doc.get(section) or {}
    return PerceptionConfig.from_dict({k: params.get(k) for k in ("segmenter", "tracker")})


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

    def prepare(self, cloud: np.ndarray, rotation, translation, subsampled: bool = False) -> np.ndarray:
        """A sensor's cloud (organized (H, W, 3) or (N, 3)) subsampled by ``stride`` (unless already
        ``subsampled``), range-limited, in the base frame."""
        seg = self.config.segmenter
        pts = in_range(cloud if subsampled else organized_subsample(cloud, seg.stride), seg.range_max)
        return to_base(pts, rotation, translation)

    def frame(self, t: float, points_base: np.ndarray, pose) -> np.ndarray:
        """Detect in the base-frame points (N, 3), update the tracks at t; returns the detections (filter frame)."""
        det = to_frame(detect(points_base, self.config.segmenter), pose)
        self.tracker.update(t, det)
        return det
