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

from .bag_data import BAGS, DATA, BagSpec, available, frames, interp_pose, read
from .bag_truth import on_structure, structure_cells, target_box, target_truth
from .pipeline import Perception, PerceptionConfig, load_config
from .scan import scan_from_laser

__all__ = ["BAGS", "DATA", "BagFigures", "available", "main", "measure"]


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


def replay(spec: BagSpec, config: PerceptionConfig, scans, base, rate: float = 30.0):
    """The bag's frames (scans and base poses as :func:`read` gives them) through the pipeline as the node
    runs them: yields (t, t0, perception, published, wall time, CPU time) per frame; the times cover the
    scans' conversion, scan_frame and obstacles."""
    batches, t0 = frames(scans, rate)
    lasers = {las.topic: las for las in spec.lasers}
    perception = Perception(config)
    for batch in batches:
        t = max(s[0] for s in batch)
        pose = interp_pose(*base, t) if base is not None else np.zeros(3)
        w0, c0 = time.perf_counter(), time.process_time()
        ss = [scan_from_laser(m.ranges, m.angle_min, m.angle_increment, lasers[topic].rotation(),
                              (lasers[topic].x, lasers[topic].y, lasers[topic].z), m.range_min)
              for _, topic, m in batch]
        perception.scan_frame(t, ss, pose)
        published = perception.obstacles(t)
        yield t, t0, perception, published, time.perf_counter() - w0, time.process_time() - c0


@dataclass
class CarScore:
    """The datmo figures (module docstring) accumulated frame by frame."""

    box: Tuple[float, float, float, float]
    target: tuple
    walls: set
    pos: List[float] = field(default_factory=list)
    vel: List[float] = field(default_factory=list)
    ids: set = field(default_factory=set)
    frames: int = 0
    fast_since: Dict[int, float] = field(default_factory=dict)
    wall_since: Dict[int, float] = field(default_factory=dict)
    fast_longest: float = 0.0
    wall_longest: float = 0.0

    def add(self, t: float, confirmed) -> None:
        centre, vel = target_truth(self.target, t, self.box)
        car = None
        if confirmed:
            d = [math.hypot(tr.s[0] - centre[0], tr.s[1] - centre[1]) for tr in confirmed]
            k = int(np.argmin(d))
            if d[k] <= 0.3:
                car = confirmed[k]
        if car is not None:
            self.frames += 1
            self.ids.add(car.id)
            v = car.velocity if car.moving else np.zeros(2)
            self.pos.append(float(np.hypot(*(car.s[:2] - centre))))
            self.vel.append(float(np.hypot(*(v - vel))))
        for tr in confirmed:
            if tr is car or math.hypot(tr.s[0] - centre[0], tr.s[1] - centre[1]) <= 0.5:
                self.fast_since.pop(tr.id, None)
                continue
            self._streak(t, tr)

    def _streak(self, t: float, tr) -> None:
        """How long a track not on the car has been published faster than 0.3 m/s (on structure or not)."""
        if tr.moving and math.hypot(*tr.velocity) > 0.3:
            self.fast_longest = max(self.fast_longest, t - self.fast_since.setdefault(tr.id, t))
            if on_structure(self.walls, tr.s[:2]):
                self.wall_longest = max(self.wall_longest, t - self.wall_since.setdefault(tr.id, t))
            else:
                self.wall_since.pop(tr.id, None)
        else:
            self.fast_since.pop(tr.id, None)
            self.wall_since.pop(tr.id, None)

    def fill(self, fig: "BagFigures") -> None:
        fig.car_box = self.box
        fig.car_tracked = self.frames / fig.frames
        fig.car_pos_rms = float(np.sqrt(np.mean(np.square(self.pos)))) if self.pos else math.nan
        fig.car_vel_rms = float(np.sqrt(np.mean(np.square(self.vel)))) if self.vel else math.nan
        fig.car_ids, fig.other_fast_longest, fig.wall_fast_longest = len(self.ids), self.fast_longest, \
            self.wall_longest


def measure(spec: BagSpec, config: Optional[PerceptionConfig] = None, rate: float = 30.0,
            data: str = DATA) -> BagFigures:
    """Replay one bag through the perception pipeline and compute its figures (module docstring)."""
    config = config if config is not None else PerceptionConfig()
    tc = config.tracker
    fig = BagFigures(spec.name, disc_limit=tc.max_object_radius + tc.robot_buffer + tc.max_margin)
    scans, base, target = read(spec, data)
    fig.scans = len(scans)
    car = CarScore(target_box(data), target, structure_cells(scans, spec, base, target)) \
        if target is not None else None
    times, cpu, n_tracks, n_moving, n_segs, still_moving, still_frames = [], [], [], [], [], 0, 0
    for t, t0, perception, published, wall, proc in replay(spec, config, scans, base, rate):
        times.append(wall)
        cpu.append(proc)
        discs = [o for o in published if hasattr(o, "radius")]
        moving = [o for o in discs if o.vx != 0.0 or o.vy != 0.0]
        n_tracks.append(len(discs))
        n_moving.append(len(moving))
        n_segs.append(len(published) - len(discs))
        fig.largest_disc = max([fig.largest_disc] + [o.radius for o in discs])
        if any(a <= t - t0 <= b for a, b in spec.still):
            still_moving += len(moving)
            still_frames += 1
        if car is not None:
            car.add(t, perception.tracker.confirmed())
    fig.frames = len(times)
    fig.tracks_per_frame, fig.moving_per_frame = float(np.mean(n_tracks)), float(np.mean(n_moving))
    fig.segments_per_frame = float(np.mean(n_segs))
    if still_frames:
        fig.moving_per_frame_still = still_moving / still_frames
    fig.time_median_ms = 1000 * float(np.median(times))
    fig.time_p99_ms = 1000 * float(np.percentile(times, 99))
    fig.cpu_median_ms = 1000 * float(np.median(cpu))
    if car is not None:
        car.fill(fig)
    return fig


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
