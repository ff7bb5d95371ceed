"""Perception on the real laser bags in ../shared/data/real: replay, measure, print.

``python -m mbcbf.perception.real_bags [--data DIR] [--config config/perception.yaml] [bag ...]``

Each bag is replayed as nodes/obstacle_tracker runs it: a frame every 1/``rate`` s of the scans' stamps
holds the scans stamped since the last frame, each moved into the base frame by its laser's mount (the
transforms each bag's README.txt says to supply), with the base pose in the fixed frame (motion capture
for the datmo cars, fixed for the robots that stand still).  The same code as the node
(mbcbf.perception.scan.scan_from_laser, Perception.scan_frame, Perception.obstacles) is timed per frame.

Figures (:class:`BagFigures`):
- tracks, moving tracks (published with a velocity) and segments per frame; the largest published disc;
- in the bag's still windows (robot standing, nobody moving near it): moving tracks per frame;
- datmo (motion capture of the second car, "red"): the car's *visible box* is calibrated from the
  returns themselves: the returns within 0.45 m of the mocap pose, in the car's mocap frame, pooled
  over both datmo bags, binned at 2.5 cm; the bounding box of the bins holding at least 10 % of the
  fullest one (the car's faces, not the odd return beside it).  Its centre is the truth for position.
  Velocity truth: the mocap position differenced over +-0.1 s.  A frame has the car tracked when a published disc lies
  within 0.3 m of that centre (the nearest is the car's track); position and velocity RMS over those
  frames, against the published centre and velocity (zero for a track published still); ids on the car;
  the longest time a track on static structure (cells that returns farther than 0.5 m from the car hit
  in at least 10 scans: walls, furniture, people standing) was published faster than 0.3 m/s, and the
  same for any track not on the car;
- time per frame: median and 99th percentile [ms].
Nothing is asserted here (test/test_perception_real.py asserts loosely; ``make bench`` prints).
"""
import argparse
import math
import os
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..geometry import yaw_from_quaternion
from .pipeline import Perception, PerceptionConfig, load_config
from .scan import scan_from_laser

# ../shared/data/real beside the repository (the real file's location: catkin links src/ into its workspace);
# MBCBF_REAL_DATA overrides it
DATA = os.environ.get("MBCBF_REAL_DATA") or os.path.normpath(os.path.join(
    os.path.dirname(os.path.realpath(__file__)), "..", "..", "..", "..", "shared", "data", "real"))


@dataclass(frozen=True)
class Laser:
    """A laser topic and its mount in the base frame (x, y, z [m], yaw [rad]), as the README's static tf."""

    topic: str
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    yaw: float = 0.0

    def rotation(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class BagSpec:
    name: str  # folder under the data directory
    file: str
    lasers: Tuple[Laser, ...]
    base_pose_topic: str = ""  # PoseStamped of the base in the fixed frame; "" = the base stands at the origin
    target_topic: str = ""  # PoseStamped of a moving target (motion capture)
    still: Tuple[Tuple[float, float], ...] = ()  # windows [s from the bag's first scan]: robot and world still


BAGS: Dict[str, BagSpec] = {
    "datmo_overtakes": BagSpec("datmo_overtakes", "overtakes.bag", (Laser("/scan", x=-0.12),), "/ego_pose",
                               "/red_pose"),
    "datmo_parallel": BagSpec("datmo_parallel", "parallel.bag", (Laser("/scan", x=-0.12),), "/ego_pose",
                              "/red_pose"),
    "leg_tracker_demo_stationary_simple": BagSpec(
        "leg_tracker_demo_stationary_simple", "demo_stationary_simple_environment.bag", (Laser("/scan"),),
        still=((0.0, 7.0),)),  # people enter at about 7-8 s (beams start to change then)
    "obstacle_detector_scans_demo": BagSpec(
        "obstacle_detector_scans_demo", "scans_demo.bag",
        (Laser("/front_scan", 0.23565, -0.0005, 0.06795, 0.0),
         Laser("/rear_scan", -0.23832, 0.00542, 0.09888, 3.141592)),
        # the person passes the front laser at 10-16 s; a second one passes 0.5 m behind the rear laser at
        # 6.5-9 s, and one walks 1-2.5 m behind it at 16.5-23.5 s (the rear laser sees motion again after)
        still=((0.0, 6.0),)),
}


@dataclass
class BagFigures:
    name: str
    frames: int = 0
    scans: int = 0
    tracks_per_frame: float = math.nan
    moving_per_frame: float = math.nan
    moving_per_frame_still: float = math.nan  # in the still windows
    segments_per_frame: float = math.nan
    largest_disc: float = 0.0  # published radius [m]
    disc_limit: float = math.nan  # max_object_radius + robot_buffer + max_margin [m]
    time_median_ms: float = math.nan
    time_p99_ms: float = math.nan
    cpu_median_ms: float = math.nan  # process CPU time per frame (wall time counts other processes' turns)
    # with a target (datmo)
    car_tracked: float = math.nan  # fraction of frames
    car_pos_rms: float = math.nan  # [m]
    car_vel_rms: float = math.nan  # [m/s]
    car_ids: int = 0
    car_box: Tuple[float, float, float, float] = (math.nan,) * 4  # visible box: length, width, centre offset x, y
    other_fast_longest: float = math.nan  # longest time one other track was published faster than 0.3 m/s [s]
    wall_fast_longest: float = math.nan  # ... of those on static structure (:func:`structure_cells`) [s]
    notes: List[str] = field(default_factory=list)

    def lines(self) -> List[str]:
        out = [f"{self.name}: {self.frames} frames ({self.scans} scans)",
               f"  tracks/frame {self.tracks_per_frame:.2f}   moving/frame {self.moving_per_frame:.2f}   "
               f"segments/frame {self.segments_per_frame:.1f}   largest disc {self.largest_disc:.2f} m "
               f"(limit {self.disc_limit:.2f} m)",
               f"  time/frame median {self.time_median_ms:.2f} ms   p99 {self.time_p99_ms:.2f} ms   "
               f"(CPU time median {self.cpu_median_ms:.2f} ms)"]
        if not math.isnan(self.moving_per_frame_still):
            out.append(f"  still windows: moving tracks/frame {self.moving_per_frame_still:.3f} (target <= 0.2)")
        if not math.isnan(self.car_tracked):
            L, W, ox, oy = self.car_box
            out += [f"  car visible box {L:.2f} x {W:.2f} m, centre ({ox:+.2f}, {oy:+.2f}) m from the mocap pose",
                    f"  car tracked in {100 * self.car_tracked:.1f} % of frames (target >= 90 %)   ids {self.car_ids} "
                    f"(target <= 3)",
                    f"  car position RMS {self.car_pos_rms:.3f} m (target <= 0.10)   velocity RMS "
                    f"{self.car_vel_rms:.3f} m/s (target <= 0.15)",
                    f"  tracks on static structure faster than 0.3 m/s: longest {self.wall_fast_longest:.2f} s "
                    f"(target <= 0.5); any other track: {self.other_fast_longest:.2f} s"]
        return out + [f"  note: {n}" for n in self.notes]


def bag_path(spec: BagSpec, data: str = DATA) -> str:
    return os.path.join(data, spec.name, spec.file)


def _poses(bag, topic: str):
    t, xyyaw = [], []
    for _, m, _ in bag.read_messages(topics=[topic]):
        p, q = m.pose.position, m.pose.orientation
        t.append(m.header.stamp.to_sec())
        xyyaw.append((p.x, p.y, yaw_from_quaternion(q)))
    order = np.argsort(t)
    poses = np.asarray(xyyaw)[order]
    poses[:, 2] = np.unwrap(poses[:, 2])
    return np.asarray(t)[order], poses


def interp_pose(ts: np.ndarray, poses: np.ndarray, t: float) -> np.ndarray:
    """Pose at t from poses (n, 3) with an unwrapped yaw (as :func:`_poses` returns them)."""
    x = np.interp(t, ts, poses[:, 0])
    y = np.interp(t, ts, poses[:, 1])
    yaw = np.interp(t, ts, poses[:, 2])
    return np.array([x, y, (yaw + math.pi) % (2 * math.pi) - math.pi])


def read(spec: BagSpec, data: str = DATA):
    """Scans [(stamp, topic, msg)] in stamp order, base poses and target poses ((t, (n, 3)) or None)."""
    import rosbag

    with rosbag.Bag(bag_path(spec, data)) as bag:
        topics = [las.topic for las in spec.lasers]
        scans = sorted(((m.header.stamp.to_sec(), topic, m) for topic, m, _ in bag.read_messages(topics=topics)),
                       key=lambda s: s[0])
        base = _poses(bag, spec.base_pose_topic) if spec.base_pose_topic else None
        target = _poses(bag, spec.target_topic) if spec.target_topic else None
    return scans, base, target


def frames(scans, rate: float):
    """Batches of scans as the node's timer takes them: those stamped in each 1/rate interval."""
    if not scans:
        return [], 0.0
    t0, out, cur, edge = scans[0][0], [], [], scans[0][0] + 1.0 / rate
    for s in scans:
        while s[0] >= edge:
            if cur:
                out.append(cur)
                cur = []
            edge += 1.0 / rate
        cur.append(s)
    if cur:
        out.append(cur)
    return out, t0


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


def _target_truth(target, t: float, box) -> Tuple[np.ndarray, np.ndarray]:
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


def _on_structure(cells: set, xy, cell: float = 0.1) -> bool:
    ix, iy = int(math.floor(xy[0] / cell)), int(math.floor(xy[1] / cell))
    return any((ix + dx, iy + dy) in cells for dx in (-1, 0, 1) for dy in (-1, 0, 1))


def measure(spec: BagSpec, config: Optional[PerceptionConfig] = None, rate: float = 30.0,
            data: str = DATA) -> BagFigures:
    """Replay one bag through the perception pipeline and compute its figures (module docstring)."""
    config = config if config is not None else PerceptionConfig()
    scans, base, target = read(spec, data)
    batches, t0 = frames(scans, rate)
    lasers = {las.topic: las for las in spec.lasers}
    perception = Perception(config)
    tc = config.tracker
    fig = BagFigures(spec.name, len(batches), len(scans),
                     disc_limit=tc.max_object_radius + tc.robot_buffer + tc.max_margin)
    box = target_box(data) if target is not None else None
    walls = structure_cells(scans, spec, base, target) if target is not None else set()
    wall_since: Dict[int, float] = {}
    wall_longest = 0.0
    times, cpu, n_tracks, n_moving, n_segs, still_moving, still_frames = [], [], [], [], [], 0, 0
    car_pos, car_vel, car_ids, car_frames, fast_since, fast_longest = [], [], set(), 0, {}, 0.0
    for batch in batches:
        t = max(s[0] for s in batch)
        pose = interp_pose(*base, t) if base is not None else np.zeros(3)
        w0, c0 = time.perf_counter(), time.process_time()
        ss = []
        for _, topic, m in batch:
            las = lasers[topic]
            ss.append(scan_from_laser(m.ranges, m.angle_min, m.angle_increment, las.rotation(),
                                      (las.x, las.y, las.z), m.range_min))
        perception.scan_frame(t, ss, pose)
        published = perception.obstacles(t)
        times.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
        discs = [o for o in published if hasattr(o, "radius")]
        n_tracks.append(len(discs))
        moving = [o for o in discs if o.vx != 0.0 or o.vy != 0.0]
        n_moving.append(len(moving))
        n_segs.append(len(published) - len(discs))
        fig.largest_disc = max([fig.largest_disc] + [o.radius for o in discs])
        if any(a <= t - t0 <= b for a, b in spec.still):
            still_moving += len(moving)
            still_frames += 1
        if box is None:
            continue
        centre, vel = _target_truth(target, t, box)
        confirmed = perception.tracker.confirmed()
        car = None
        if confirmed:
            d = [math.hypot(tr.s[0] - centre[0], tr.s[1] - centre[1]) for tr in confirmed]
            k = int(np.argmin(d))
            if d[k] <= 0.3:
                car = confirmed[k]
        if car is not None:
            car_frames += 1
            car_ids.add(car.id)
            v = car.s[2:] if car.moving else np.zeros(2)
            car_pos.append(float(np.hypot(*(car.s[:2] - centre))))
            car_vel.append(float(np.hypot(*(v - vel))))
        for tr in confirmed:
            if tr is car or math.hypot(tr.s[0] - centre[0], tr.s[1] - centre[1]) <= 0.5:
                fast_since.pop(tr.id, None)
                continue
            if tr.moving and math.hypot(tr.s[2], tr.s[3]) > 0.3:
                start = fast_since.setdefault(tr.id, t)
                fast_longest = max(fast_longest, t - start)
                if _on_structure(walls, tr.s[:2]):
                    wall_longest = max(wall_longest, t - wall_since.setdefault(tr.id, t))
                else:
                    wall_since.pop(tr.id, None)
            else:
                fast_since.pop(tr.id, None)
                wall_since.pop(tr.id, None)
    fig.tracks_per_frame, fig.moving_per_frame = float(np.mean(n_tracks)), float(np.mean(n_moving))
    fig.segments_per_frame = float(np.mean(n_segs))
    if still_frames:
        fig.moving_per_frame_still = still_moving / still_frames
    fig.time_median_ms = 1000 * float(np.median(times))
    fig.time_p99_ms = 1000 * float(np.percentile(times, 99))
    fig.cpu_median_ms = 1000 * float(np.median(cpu))
    if box is not None:
        fig.car_box = box
        fig.car_tracked = car_frames / len(batches)
        fig.car_pos_rms = float(np.sqrt(np.mean(np.square(car_pos)))) if car_pos else math.nan
        fig.car_vel_rms = float(np.sqrt(np.mean(np.square(car_vel)))) if car_vel else math.nan
        fig.car_ids, fig.other_fast_longest, fig.wall_fast_longest = len(car_ids), fast_longest, wall_longest
    return fig


def available(data: str = DATA) -> List[str]:
    return [name for name, spec in BAGS.items() if os.path.exists(bag_path(spec, data))]


def main(argv: Optional[Sequence[str]] = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bags", nargs="*", help=f"bag names (default: all found); known: {sorted(BAGS)}")
    ap.add_argument("--data", default=DATA, help="folder of the real bags (default: %(default)s)")
    ap.add_argument("--config", default="config/perception.yaml", help="perception YAML (default: %(default)s)")
    args = ap.parse_args(argv)
    config = load_config(args.config) if os.path.exists(args.config) else PerceptionConfig()
    names = args.bags or available(args.data)
    if not names:
        print(f"real bags: none found under {args.data}")
    for name in names:
        for line in measure(BAGS[name], config, data=args.data).lines():
            print(line)


if __name__ == "__main__":
    main()
