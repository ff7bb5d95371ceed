"""The truth the real bags are scored against (mbcbf.perception.real_bags): the target's visible box and
velocity from motion capture, and the cells of static structure.

- The car's *visible box* is calibrated from the returns themselves: the returns within 0.45 m of the
  mocap pose, in the car's mocap frame, pooled over both datmo bags, binned at 2.5 cm; the bounding box
  of the bins holding at least 10 % of the fullest one (the car's faces, not the odd return beside it).
  Its centre is the truth for position.  Velocity truth: the mocap position differenced over +-0.1 s.
- Static structure: cells that returns farther than 0.5 m from the car hit in at least 10 scans (walls,
  furniture, people standing).
"""
import math
import os
from typing import Dict, Tuple

import numpy as np

from .bag_data import BAGS, DATA, BagSpec, bag_path, interp_pose, read
from .scan import scan_from_laser


def calibrate_box(bags) -> Tuple[float, float, float, float]:
    """The target's visible box from its returns (module docstring): (length, width, offset x, y) in its
    frame.  bags: [(scans, spec, base, target)], pooled (the datmo bags share their red car)."""
    local = [_target_local(*b) for b in bags]
    p = np.concatenate([q for q in local if len(q)])
    H, xe, ye = np.histogram2d(p[:, 0], p[:, 1], bins=36, range=[[-0.45, 0.45], [-0.45, 0.45]])
    ix, iy = np.nonzero(H >= 0.1 * H.max())  # the car's faces, not the odd return of something beside it
    lo = np.array([xe[ix.min()], ye[iy.min()]])
    hi = np.array([xe[ix.max() + 1], ye[iy.max() + 1]])
    return float(hi[0] - lo[0]), float(hi[1] - lo[1]), float(0.5 * (lo[0] + hi[0])), float(0.5 * (lo[1] + hi[1]))


def _target_local(scans, spec: BagSpec, base, target) -> np.ndarray:
    """Returns within 0.45 m of the target's mocap pose, in its mocap frame, pooled over the bag (n, 2)."""
    lasers = {las.topic: las for las in spec.lasers}
    local = []
    for t, topic, m in scans:
        las = lasers[topic]
        s = scan_from_laser(m.ranges, m.angle_min, m.angle_increment, las.rotation(), (las.x, las.y, las.z),
                            m.range_min)
        keep = s.valid(m.range_max)
        if not keep.any():
            continue
        bp, tp = interp_pose(*base, t), interp_pose(*target, t)
        w = _to_world(s.points(keep), bp)
        d = w - tp[:2]
        near = np.hypot(d[:, 0], d[:, 1]) <= 0.45
        c, sn = math.cos(tp[2]), math.sin(tp[2])
        local.append(np.column_stack([c * d[near, 0] + sn * d[near, 1], -sn * d[near, 0] + c * d[near, 1]]))
    return np.concatenate(local) if local else np.zeros((0, 2))


_BOX_CACHE: Dict[str, Tuple[float, float, float, float]] = {}


def target_box(data: str = DATA) -> Tuple[float, float, float, float]:
    """The red car's visible box, pooled over the datmo bags found under data (cached)."""
    if data not in _BOX_CACHE:
        bags = []
        for name in ("datmo_overtakes", "datmo_parallel"):
            spec = BAGS[name]
            if os.path.exists(bag_path(spec, data)):
                scans, base, target = read(spec, data)
                bags.append((scans, spec, base, target))
        _BOX_CACHE[data] = calibrate_box(bags)
    return _BOX_CACHE[data]


def _to_world(xy, pose):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.column_stack([pose[0] + c * xy[:, 0] - s * xy[:, 1], pose[1] + s * xy[:, 0] + c * xy[:, 1]])


def target_truth(target, t: float, box) -> Tuple[np.ndarray, np.ndarray]:
    tp = interp_pose(*target, t)
    c, s = math.cos(tp[2]), math.sin(tp[2])
    centre = tp[:2] + np.array([c * box[2] - s * box[3], s * box[2] + c * box[3]])
    a, b = interp_pose(*target, t - 0.1), interp_pose(*target, t + 0.1)
    return centre, (b[:2] - a[:2]) / 0.2


def structure_cells(scans, spec: BagSpec, base, target, cell: float = 0.1, min_frames: int = 10) -> set:
    """Cells (cell x cell, fixed frame) of static structure: hit by returns farther than 0.5 m from the
    target's mocap pose in at least ``min_frames`` scans (what stays put: walls, furniture, people who stand)."""
    lasers = {las.topic: las for las in spec.lasers}
    counts: Dict[Tuple[int, int], int] = {}
    for t, topic, m in scans:
        las = lasers[topic]
        sc = scan_from_laser(m.ranges, m.angle_min, m.angle_increment, las.rotation(), (las.x, las.y, las.z),
                             m.range_min)
        keep = sc.valid(m.range_max)
        w = _to_world(sc.points(keep), interp_pose(*base, t) if base is not None else np.zeros(3))
        if target is not None:
            tp = interp_pose(*target, t)
            w = w[np.hypot(w[:, 0] - tp[0], w[:, 1] - tp[1]) > 0.5]
        for key in set(map(tuple, np.floor(w / cell).astype(int).tolist())):
            counts[key] = counts.get(key, 0) + 1
    return {k for k, n in counts.items() if n >= min_frames}


def on_structure(cells: set, xy, cell: float = 0.1) -> bool:
    ix, iy = int(math.floor(xy[0] / cell)), int(math.floor(xy[1] / cell))
    return any((ix + dx, iy + dy) in cells for dx in (-1, 0, 1) for dy in (-1, 0, 1))
