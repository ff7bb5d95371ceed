"""Parameters of the scan segmentation (config/perception.yaml, section scan); names as obstacle_detector;
what they do: mbcbf.perception.scan, lines and shapes."""
import math
from dataclasses import dataclass

from ..config import FromDict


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
