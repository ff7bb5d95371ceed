"""Perception (no rospy): sensor points -> tracked, moving circular obstacles for the filter.

- ``segment``: height band, xy voxel grid, KD-tree clusters, a circle per cluster;
- ``tracker``: constant-velocity Kalman tracks with gating, assignment, birth and death, and the
  published radius (buffer + uncertainty margin);
- ``pipeline``: one frame of sensor points in the base frame plus the base pose -> tracker update;
- ``closed_loop``: the filter driven on sensed obstacles in simulation (true h from the scene).
Parameters: config/perception.yaml.
"""
from .pipeline import Perception, PerceptionConfig, load_config
from .segment import SegmenterConfig, detect
from .tracker import Tracker, TrackerConfig

__all__ = ["Perception", "PerceptionConfig", "SegmenterConfig", "Tracker", "TrackerConfig", "detect", "load_config"]
