"""Perception (no rospy): sensor points and laser scans -> tracked discs and wall segments for the filter.

- ``segment``: depth clouds: height band, xy voxel grid, KD-tree clusters, a circle per cluster, walls
  as segments;
- ``scan`` (with ``scan_config``, ``lines``, ``shapes`` and their compiled ``line_kernel``, ``shape_kernel``):
  ordered laser scans: groups, split-and-merge segments, round objects and L-shape boxes, the free-space test;
- ``staticmap``: a local map of static structure in the fixed frame, with each cell's owner track;
- ``tracker`` (with ``tracker_config``, ``track``, ``boxes``, ``motion``): constant-velocity Kalman tracks
  with gating, assignment, birth and death, boxes completed to their remembered extents, static versus
  moving, and the published radius;
- ``pipeline``: one frame of clouds or scans in the base frame plus the base pose -> tracker update;
- ``real_bags`` (with ``bag_data``, ``bag_truth``): replay and figures on the real laser bags
  (``python -m mbcbf.perception.real_bags``);
- ``closed_loop``: the filter driven on sensed obstacles in simulation (true h from the scene).
Parameters: config/perception.yaml.  Real data: docs/perception-real.md.
"""
from .pipeline import Perception, PerceptionConfig, load_config
from .segment import SegmenterConfig, detect
from .tracker import Tracker, TrackerConfig

__all__ = ["Perception", "PerceptionConfig", "SegmenterConfig", "Tracker", "TrackerConfig", "detect", "load_config"]
