"""Tracking accuracy against the simulator's ground truth (used by ``make bench`` and the tests).

:func:`moving_cylinder` drives one cylinder past the simulated cameras of a robot standing (or
driving) and compares the published track with the truth at every frame after ``settle`` seconds
of tracking: RMS position error [m] and RMS velocity error [m/s].
"""
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..sim.sensors import Cylinder, SensorRig, mount_rotation, three_cameras
from .pipeline import Perception, PerceptionConfig
from .segment import SegmenterConfig


@dataclass
class TrackingErrors:
    pos_rms: float  # [m]
    vel_rms: float  # [m/s]
    frames: int  # frames compared (after settle)
    tracked_from: float  # time of the first confirmed track [s]; nan if never
    max_tracks: int  # most confirmed tracks at one time (1 = no ghosts)


def sensed_points(rig: SensorRig, perception: Perception, state, t: float, scene) -> np.ndarray:
    """All cameras' (and the laser's) points of one frame in the base frame, as the tracker node builds them."""
    return sensed_cloud(rig, perception, state, t, scene)[0]


def sensed_cloud(rig: SensorRig, perception: Perception, state, t: float, scene, panels=()):
    """(points (N, 3), edge (N,) bool) of one frame for ``Perception.frame``: every camera's points in the base
    frame with their field-of-view edge flags (``Perception.prepare_cloud``), then the laser's (no edge),
    concatenated as nodes/obstacle_tracker does.  ``panels``: the walls and box faces (mbcbf.sim.sensors)."""
    parts = [perception.prepare_cloud(cloud, mount_rotation(cfg), (cfg.x, cfg.y, cfg.z))
             for cfg, cloud in zip(rig.cameras, rig.clouds(state, t, scene, panels))]
    if rig.laser is not None:
        a, r = rig.laser.angles, rig.scan(state, t, scene, panels)
        ok = np.isfinite(r)
        pts = np.stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok]), np.zeros(ok.sum())], axis=1)
        cfg = rig.laser
        parts.append((pts @ mount_rotation(cfg).T + (cfg.x, cfg.y, cfg.z), np.zeros(len(pts), dtype=bool)))
    if not parts:
        return np.zeros((0, 3)), np.zeros(0, dtype=bool)
    return np.concatenate([p for p, _ in parts]), np.concatenate([e for _, e in parts])


def moving_cylinder(duration: float = 5.0, speed: float = 0.3, rate: float = 30.0, settle: float = 1.0,
                    config: Optional[PerceptionConfig] = None, seed: int = 0, resolution=(160, 120),
                    robot_speed: float = 0.0) -> TrackingErrors:
    """A cylinder (r 0.2 m) crossing 3 m in front of the robot at ``speed``; errors after ``settle`` s.

    The cameras are simulated at ``resolution`` (width, height) with noise and dropouts on.
    """
    if config is None:  # the default stride (8 at 640 x 480) scaled to the simulated resolution
        config = PerceptionConfig(SegmenterConfig(stride=max(1, round(8 * resolution[0] / 640))))
    rig = SensorRig(three_cameras(*resolution), rng=np.random.default_rng(seed))
    cyl = Cylinder(3.0, -0.5 * speed * duration, 0.0, speed, radius=0.2, height=1.2)
    perception = Perception(config)
    pos, vel, first, most = [], [], math.nan, 0
    for k in range(int(duration * rate)):
        t = k / rate
        state = np.array([robot_speed * t, 0.0, 0.0])
        pts, edge = sensed_cloud(rig, perception, state, t, [cyl])
        perception.frame(t, pts, state, edge)
        tracks = perception.tracker.confirmed()
        most = max(most, len(tracks))
        if not tracks:
            continue
        if math.isnan(first):
            first = t
        truth = cyl.centre(t)
        tr = min(tracks, key=lambda tr: float(np.hypot(*(tr.s[:2] - truth))))
        if t - first >= settle:
            pos.append(float(np.hypot(*(tr.s[:2] - truth))))
            vel.append(float(np.hypot(tr.velocity[0] - cyl.vx, tr.velocity[1] - cyl.vy)))  # as published moving
    return TrackingErrors(_rms(pos), _rms(vel), len(pos), first, most)


def _rms(errors) -> float:
    return float(np.sqrt(np.mean(np.square(errors)))) if errors else math.nan
