"""The filter on sensed obstacles in simulation: World + Supervisor + simulated cameras + tracker.

A small harness, separate from the scenario episodes: each control period (``rate``) the driver
asks to go to its goal straight through the scene; the cameras (noise and dropouts on) take a
frame at ``sensor_rate``; the tracker's obstacles are all the filter knows.  The truth is the
scene itself: ``true_h`` = min over cylinders of |p - c(t)| - (radius + robot_buffer), with the
same buffer the tracker adds, so true h >= 0 means the robot's buffer circle never touched a
cylinder.
"""
import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

from ..config import FilterConfig
from ..filter import BackupFilter
from ..sim.sensors import Cylinder, SensorRig, three_cameras, true_h
from ..sim.world import World
from ..supervisor import LEAST_INTERVENTION, Supervisor
from .evaluate import sensed_points
from .pipeline import Perception, PerceptionConfig
from .segment import SegmenterConfig

SCENES = {  # name -> (cylinders, goal); the robot starts at the origin facing +x
    "static": ([Cylinder(4.0, 0.1, radius=0.2)], (9.0, 0.0)),
    "moving": ([Cylinder(7.0, 0.2, vx=-0.3, radius=0.2)], (10.0, 0.0)),
    "crossing": ([Cylinder(4.5, -1.8, vy=0.3, radius=0.25)], (9.0, 0.0)),
    "two": ([Cylinder(3.5, 0.35, radius=0.2), Cylinder(5.5, -0.4, radius=0.2)], (9.0, 0.0)),
}


@dataclass
class LoopResult:
    min_true_h: float  # min over the run of the ground-truth h [m]
    min_h_seen: float  # min over the run of the filter's h on the tracks [m]
    progress: float  # distance covered toward the goal [m]
    steps: int
    fallbacks: int  # steps on which the filter used a fallback rule
    tracker_times: List[float] = field(default_factory=list)  # wall time of each perception frame [s]


def goal_driver(state, goal, speed: float = 1.0, k_heading: float = 2.5) -> np.ndarray:
    """Full speed at the goal: u_des = [speed, k_heading * heading error]."""
    err = math.atan2(goal[1] - state[1], goal[0] - state[0]) - state[2]
    err = (err + math.pi) % (2 * math.pi) - math.pi
    return np.array([speed, k_heading * err])


def run(scene: Sequence[Cylinder], goal, duration: float = 14.0, rate: float = 50.0, sensor_rate: float = 30.0,
        seed: int = 0, config: Optional[PerceptionConfig] = None, resolution=(160, 120),
        request=LEAST_INTERVENTION) -> LoopResult:
    """One closed-loop run; cameras simulated at ``resolution`` with the default stride scaled to it."""
    import time

    if config is None:
        config = PerceptionConfig(SegmenterConfig(stride=max(1, round(8 * resolution[0] / 640))))
    dt = 1.0 / rate
    world = World([0.0, 0.0, 0.0], dt)
    sup = Supervisor(BackupFilter(FilterConfig()))
    rig = SensorRig(three_cameras(*resolution), rng=np.random.default_rng(seed))
    perception = Perception(config)
    buffer = config.tracker.robot_buffer
    start_dist = float(np.hypot(*goal))
    next_frame, min_true, min_seen, fallbacks, times = 0.0, math.inf, math.inf, 0, []
    n = int(round(duration * rate))
    for k in range(n):
        t = k * dt
        state = world.measure()
        if t + 1e-9 >= next_frame:
            t0 = time.perf_counter()
            perception.frame(t, sensed_points(rig, perception, world.state, t, scene), state)
            times.append(time.perf_counter() - t0)
            next_frame += 1.0 / sensor_rate
        obstacles = perception.tracker.obstacles(t)
        res = sup.step(state, goal_driver(state, goal), obstacles, request)
        fallbacks += res.fallback.is_fallback
        min_seen = min(min_seen, res.h)
        world.step(res.u)
        min_true = min(min_true, true_h(world.state, scene, t + dt, buffer))
    progress = start_dist - float(np.hypot(goal[0] - world.state[0], goal[1] - world.state[1]))
    return LoopResult(min_true, min_seen, progress, n, fallbacks, times)
