"""Perception benchmarks (run by ``make bench`` through mbcbf.bench's area list).

1. Filter step with 100 obstacles in the scene: the states of mbcbf.bench's closed-loop run with
   its 2 obstacles plus 98 static ones scattered over 60 x 60 m (none within 1 m of the path),
   with the exact skip of unreachable obstacles (mbcbf.reach.reachable_flow) and, in the same
   run, without it.
2. Tracker step on three 640 x 480 organized clouds (the paper's three cameras), downsampled as
   config/perception.yaml configures it (stride 8): subsample + range limit + base frame for the
   three clouds, then band, voxel grid, clusters, circle fits and the Kalman update.
3. Tracking accuracy: a cylinder crossing at 0.3 m/s in front of the cameras (noise and dropouts
   on), RMS errors after 1 s of tracking, 3 seeds.
4. The real laser bags (../shared/data/real, mbcbf.perception.real_bags): per-frame time of the
   node's path (message -> base frame, segmentation, static map, tracker, published obstacles) and
   the figures against motion capture; skipped when the bags or rosbag are absent.
Figures are printed, never asserted.
"""
import time

import numpy as np

import mbcbf.filter as filter_mod

from ..bench import stats, trajectory
from ..config import FilterConfig
from ..filter import BackupFilter
from ..obstacles import Obstacle
from ..sim.sensors import Cylinder, SensorRig, mount_rotation, three_cameras
from .evaluate import moving_cylinder
from .pipeline import Perception, PerceptionConfig, load_config


def clutter(steps, n=98, seed=0):
    """n static obstacles in [-30, 30]^2, none within 1 m (+ radius) of the run's path."""
    rng = np.random.default_rng(seed)
    path = np.array([x[:2] for x, *_ in steps])
    out = []
    while len(out) < n:
        p, r = rng.uniform(-30.0, 30.0, 2), rng.uniform(0.3, 0.8)
        if np.min(np.hypot(*(path - p).T)) > 1.0 + r:
            out.append(Obstacle(float(p[0]), float(p[1]), radius=float(r)))
    return out


def _no_skip(flow, x0, obs, params, horizon, n_samples, alpha):
    return (obs,) + tuple(flow(x0, obs, params, horizon, n_samples))


def filter_100():
    filt = BackupFilter(FilterConfig())
    steps = trajectory(filt)
    extra = clutter(steps)
    skip, full = [], []
    for x, u_des, obs, bk in steps:
        scene = obs + extra
        t0 = time.perf_counter()
        filt.filter(x, u_des, scene, bk)
        skip.append(time.perf_counter() - t0)
    saved = filter_mod.reachable_flow
    filter_mod.reachable_flow = _no_skip
    try:
        for x, u_des, obs, bk in steps[::5]:
            t0 = time.perf_counter()
            filt.filter(x, u_des, obs + extra, bk)
            full.append(time.perf_counter() - t0)
    finally:
        filter_mod.reachable_flow = saved
    (sm, sp), (fm, fp) = stats(skip), stats(full)
    print("filter step, 100 obstacles in the scene (2 near the path, 98 scattered over 60 x 60 m)")
    print(f"  skip unreachable : median {sm:8.1f} us   p99 {sp:8.1f} us   ({len(skip)} steps; target <= 300 us)")
    print(f"  every obstacle   : median {fm:8.1f} us   p99 {fp:8.1f} us   ({len(full)} steps)")


def tracker_step(frames=12):
    config = load_config("config/perception.yaml") if _has_config() else None
    perception = Perception(config if config is not None else PerceptionConfig())
    rig = SensorRig(three_cameras(640, 480), rng=np.random.default_rng(0))
    scene = [Cylinder(3.0, 0.0, radius=0.15, height=0.7), Cylinder(2.5, -1.5, vy=0.3, radius=0.25, height=1.7),
             Cylinder(1.0, 2.0, radius=0.3)]
    t_cast = time.perf_counter()
    data = [rig.clouds(np.zeros(3), k / 30.0, scene) for k in range(frames)]
    t_cast = (time.perf_counter() - t_cast) / frames
    times, n_tracks = [], 0
    for rep in range(5):  # the same frames again; the moving cylinder jumps back, so count tracks after pass 1
        if rep == 1:
            n_tracks = len(perception.tracker.confirmed())
        for clouds in data:
            t0 = time.perf_counter()
            pts = np.concatenate([perception.prepare(c, mount_rotation(cfg), (cfg.x, cfg.y, cfg.z))
                                  for cfg, c in zip(rig.cameras, clouds)])
            perception.frame(len(times) / 30.0, pts, np.zeros(3))
            times.append(time.perf_counter() - t0)
    med, p99 = stats(times)
    stride = perception.config.segmenter.stride
    n_pts = 3 * (480 // stride) * (640 // stride)
    print(f"tracker step, 3 x 640 x 480 organized clouds, stride {stride} ({n_pts} points)")
    print(f"  median {med / 1000:6.2f} ms   p99 {p99 / 1000:6.2f} ms   ({len(times)} frames; target <= 5 ms)"
          f"   [ray casting one frame in the sim: {t_cast * 1000:.0f} ms]")
    print(f"  tracks after {frames} frames: {n_tracks} (scene: {len(scene)} cylinders)")


def _has_config():
    import os
    return os.path.exists("config/perception.yaml")


def accuracy():
    print("tracking a cylinder crossing at 0.3 m/s, 3 cameras (noise + dropouts), errors after 1 s of tracking")
    for seed in range(3):
        e = moving_cylinder(duration=5.0, seed=seed)
        print(f"  seed {seed}: position {e.pos_rms * 100:5.2f} cm RMS   velocity {e.vel_rms * 100:5.2f} cm/s RMS"
              f"   ({e.frames} frames; targets 5 cm, 5 cm/s)")


def real_bags():
    import os

    try:
        from .real_bags import BAGS, available, measure
        names = available()
    except ImportError as exc:
        print(f"real laser bags: skipped ({exc})")
        return
    if not names:
        print("real laser bags: skipped (none under ../shared/data/real)")
        return
    config = load_config("config/perception.yaml") if os.path.exists("config/perception.yaml") else None
    print("real laser bags (targets: per frame median <= 2 ms, both lasers <= 3 ms)")
    for name in names:
        for line in measure(BAGS[name], config).lines():
            print("  " + line)


def main():
    filter_100()
    tracker_step()
    accuracy()
    real_bags()


if __name__ == "__main__":
    main()
