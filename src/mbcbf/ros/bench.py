"""Latency benchmark: odometry in -> safe command out through the running safety_filter node.

Starts a master on a free port and nodes/safety_filter (config/robot.yaml + config/default.yaml),
publishes Odometry at 50 Hz on a path toward the cone with a desired command, and times each
/mbcbf/cmd_vel_safe against the odometry message that triggered it.  Prints p50/p99/max; asserts
nothing (target p99 <= 5 ms).  ``bash scripts/with_env.sh python -m mbcbf.ros.bench [--seconds 20]``

``--obstacles N --obstacles-rate R`` adds the fault probe's load (issue 20): an obstacle source (its own
process and node, /mbcbf_obstacle_source, listed in obstacle_sources, as the map and the tracker are)
publishing N still discs scattered over 40 m x 40 m at R Hz, and prints the safe-command rate and the
largest gap between two safe commands (target with N = 500, R = 50: >= 49 Hz, gaps <= 60 ms), beside
the same figures for the odometry this process sent (a gap there is the bench's, not the filter's) and
the node's own step time (SafetyStatus.solve_time).  ``--profile`` prints the CPU time of each part of that load in
this process instead (decode, dataclasses, per-step propagation, h, pack, the filter step; SafetyLoop
packs each array once, ObstacleSources.packed_at).

Before the latency run (no master needed) it times the obstacle tracker node's message decode: three
640 x 480 organized PointCloud2 messages to the arrays mbcbf.perception reads, at config/perception.yaml's
stride; mbcbf.perception.bench times the tracker's step on those arrays.
"""
import argparse
import os
import socket
import subprocess
import sys
import time
from typing import List, Optional

import numpy as np

from ..config import REPO_ROOT

ROOT = REPO_ROOT


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


SOURCE = "/mbcbf_obstacle_source"  # the load's node name (--source), in obstacle_sources unless --rogue


def _start(port: int, sources: Optional[str] = None, load: Optional[List[str]] = None) -> List[subprocess.Popen]:
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    logs = open(os.devnull, "w")
    procs = [subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=logs, stderr=logs)]
    import rosgraph

    master, deadline = rosgraph.Master("/mbcbf_bench", master_uri=env["ROS_MASTER_URI"]), time.time() + 60.0
    while not master.is_online():  # a loaded machine takes longer than a fixed wait
        if time.time() > deadline:
            raise RuntimeError("roscore did not come up within 60 s")
        time.sleep(0.2)
    subprocess.run(["rosparam", "load", os.path.join(ROOT, "config", "robot.yaml")], env=env, check=True)
    subprocess.run(["rosparam", "load", os.path.join(ROOT, "config", "default.yaml"), "/safety_filter"], env=env,
                   check=True)
    if sources:
        subprocess.run(["rosparam", "set", "/safety_filter/obstacle_sources", sources], env=env, check=True)
    procs.append(subprocess.Popen([os.path.join(ROOT, "nodes", "safety_filter")], env=env, stdout=logs, stderr=logs))
    if load:  # the obstacle source: its own process, so its serialising never delays this process's odometry
        procs.append(subprocess.Popen([sys.executable, "-m", "mbcbf.ros.bench", *load], env=env))
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    return procs


def obstacle_array(n: int, seed: int = 0):
    """N still discs (radius 0.3 m) scattered over [-20, 20] m x [-20, 20] m, off the bench's path (|y| > 1.5 m)."""
    from mbcbf.msg import Obstacle as ObstacleMsg
    from mbcbf.msg import ObstacleArray

    rng = np.random.default_rng(seed)
    xy = rng.uniform(-20.0, 20.0, size=(4 * n, 2))
    xy = xy[np.abs(xy[:, 1]) > 1.5][:n]
    msg = ObstacleArray(obstacles=[ObstacleMsg(float(x), float(y), 0.0, 0.0, 0.3) for x, y in xy])
    msg.header.frame_id = "global"
    return msg


def obstacle_source(n: int, rate: float) -> None:
    """The node SOURCE: publish obstacle_array(n) at ``rate`` Hz (the cone too) until shut down (``--source``)."""
    import rospy

    from mbcbf.msg import Obstacle as ObstacleMsg
    from mbcbf.msg import ObstacleArray

    rospy.init_node(SOURCE.lstrip("/"), disable_signals=False)
    pub = rospy.Publisher("/mbcbf/obstacles", ObstacleArray, queue_size=1)
    msg = obstacle_array(n)
    msg.obstacles.append(ObstacleMsg(3.0, 0.0, 0.0, 0.0, 0.6))
    period = 1.0 / rate
    while not rospy.is_shutdown():
        t0 = time.perf_counter()
        msg.header.stamp = rospy.Time.now()
        pub.publish(msg)
        time.sleep(max(0.0, period - (time.perf_counter() - t0)))


def measure(seconds: float, rate: float = 50.0, settle: float = 0.0):
    """(latencies [s] of odometry publish -> safe command receive, one per filter step; receive times [s] of
    every safe command in the measured window; send times [s] of the odometry; the node's step times [s]),
    after ``settle`` s of running once the node answered (the load's first arrays reach it)."""
    import rospy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    from mbcbf.msg import SafetyStatus

    rospy.init_node("mbcbf_latency_bench")
    got, steps = [], []  # receive times of the safe commands; the node's step times

    rospy.Subscriber("/mbcbf/cmd_vel_safe", Twist, lambda _m: got.append(time.perf_counter()), queue_size=100,
                     tcp_nodelay=True)
    rospy.Subscriber("/mbcbf/safety_status", SafetyStatus, lambda m: steps.append(m.solve_time), queue_size=100)
    pub = rospy.Publisher("/mbcbf/odom", Odometry, queue_size=1, tcp_nodelay=True)
    cmd = rospy.Publisher("/mbcbf/cmd_vel_desired", Twist, queue_size=1)
    deadline = time.time() + 120.0
    while not got:  # the node loads its numba kernels first
        if time.time() > deadline:
            raise RuntimeError("the safety filter never answered")
        _publish(pub, cmd, 0.0, rospy)
        time.sleep(0.1)
    t_settle = time.perf_counter() + settle
    while time.perf_counter() < t_settle:
        _publish(pub, cmd, 0.0, rospy)
        time.sleep(1.0 / rate)
    del steps[:]
    lat, sent, x, period = [], [], 0.0, 1.0 / rate
    t_start = time.perf_counter()
    t_end = t_start + seconds
    while time.perf_counter() < t_end:
        n_before = len(got)
        t_pub = time.perf_counter()
        _publish(pub, cmd, x, rospy)
        sent.append(t_pub)
        while len(got) == n_before and time.perf_counter() - t_pub < period * 0.9:
            time.sleep(0.0002)
        if len(got) > n_before:
            lat.append(got[n_before] - t_pub)
        x = (x + 0.02) % 2.0
        time.sleep(max(0.0, period - (time.perf_counter() - t_pub)))
    return (np.array(lat), np.array([t for t in got if t_start <= t <= t_end]), np.array(sent),
            np.array(steps, dtype=float))


def _rate_line(what: str, times: np.ndarray) -> str:
    gaps = np.diff(times) * 1e3
    return (f"{what}: {(len(times) - 1) / (times[-1] - times[0]):.1f} Hz, largest gap {gaps.max():.1f} ms, "
            f"p99 gap {np.percentile(gaps, 99):.1f} ms")


def _publish(pub, cmd, x, rospy):
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    t = Twist()
    t.linear.x = 0.6
    cmd.publish(t)
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "global"
    msg.pose.pose.position.x, msg.pose.pose.orientation.w = x, 1.0
    pub.publish(msg)


def profile(n: int = 500, repeats: int = 100) -> None:
    """CPU time [ms] of each part of an n-obstacle array's cost, in this process (no master needed)."""
    import io

    import rospy

    from mbcbf import BackupFilter, FilterConfig, Supervisor
    from mbcbf.msg import ObstacleArray
    from mbcbf.obstacles import barrier, pack
    from mbcbf.ros import conversions as conv
    from mbcbf.ros.safety import LoopConfig, SafetyLoop

    msg = obstacle_array(n)
    msg.header.stamp = rospy.Time(10, 0)
    buf = io.BytesIO()
    msg.serialize(buf)
    raw = buf.getvalue()
    loop = SafetyLoop(Supervisor(BackupFilter(FilterConfig())), LoopConfig(obstacle_sources=("/bench",)))
    decoded, _ = conv.obstacles_from_msg(msg)
    loop.on_obstacles(decoded, 10.0, 10.0, "/bench")
    loop.on_odom([0.0, 0.0, 0.0], 10.0, 10.0)
    loop.on_desired([0.6, 0.0], 10.0)
    now = loop.obstacles.at(10.0)
    packed = loop.obstacles.packed_at(10.0)
    parts = [("genpy deserialize (per message; the filter skips it)", lambda: ObstacleArray().deserialize(raw)),
             ("obstacles_from_msg: checks + dataclasses (per message)", lambda: conv.obstacles_from_msg(msg)),
             ("obstacles_from_bytes: the filter's whole decode (per message)", lambda: conv.obstacles_from_bytes(raw)),
             ("SafetyLoop.on_obstacles (per message)", lambda: loop.on_obstacles(decoded, 10.0, 10.0, "/bench")),
             ("ObstacleSources.at (per step)", lambda: loop.obstacles.at(10.0)),
             ("ObstacleSources.packed_at (per step; packs once per array)", lambda: loop.obstacles.packed_at(10.0)),
             ("core barrier h(x) on the objects (packs them)", lambda: barrier([0.0, 0.0, 0.0], now)),
             ("core barrier h(x) on the packed array (per step)", lambda: barrier([0.0, 0.0, 0.0], packed)),
             ("core pack (per array, in packed_at)", lambda: pack(now)),
             ("core Supervisor.step on the objects", lambda: loop.supervisor.step([0.0, 0.0, 0.0], [0.6, 0.0], now,
                                                                                None, t=10.0)),
             ("core Supervisor.step on the packed array (per step)",
              lambda: loop.supervisor.step([0.0, 0.0, 0.0], [0.6, 0.0], packed, None, t=10.0)),
             ("SafetyLoop.step, all of it (per step)", lambda: loop.step(10.0))]
    print(f"CPU time per call with {n} obstacles (process_time, {repeats} repeats):")
    for name, f in parts:
        f()
        t0 = time.process_time()
        for _ in range(repeats):
            f()
        print(f"  {name:58s} {(time.process_time() - t0) / repeats * 1e3:8.3f} ms")


def cloud_decode(frames: int = 12) -> None:
    """Time mbcbf.ros.perception.cloud_to_array on three 640 x 480 organized clouds per frame (10 % no return),
    stride as config/perception.yaml sets it: the part of the tracker node's frame before mbcbf.perception."""
    try:
        from std_msgs.msg import Header

        from . import perception as rp
    except ImportError as exc:
        print(f"PointCloud2 decode: skipped ({exc})")
        return
    from ..perception.pipeline import PerceptionConfig, load_config

    path = os.path.join(ROOT, "config", "perception.yaml")
    stride = (load_config(path) if os.path.exists(path) else PerceptionConfig()).segmenter.stride
    rng = np.random.default_rng(0)
    clouds = []
    for _ in range(3):
        pts = rng.uniform(-3.0, 3.0, (480, 640, 3))
        pts[rng.random((480, 640)) < 0.1] = np.nan
        clouds.append(rp.array_to_cloud(pts, Header()))
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        for msg in clouds:
            rp.cloud_to_array(msg, stride)
        times.append(time.perf_counter() - t0)
    p50, p99 = np.percentile(np.array(times[2:]) * 1e3, [50, 99])
    print(f"PointCloud2 decode, 3 x 640 x 480 organized clouds, stride {stride}: median {p50:.2f} ms   "
          f"p99 {p99:.2f} ms per frame ({frames} frames; the tracker's step on top: mbcbf.perception.bench)")


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description="odometry -> safe command latency of nodes/safety_filter")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--obstacles", type=int, default=0, help="an obstacle source's array size (0: none)")
    ap.add_argument("--obstacles-rate", type=float, default=50.0, help="its rate [Hz]")
    ap.add_argument("--profile", action="store_true", help="CPU time of each part of the obstacles' cost")
    ap.add_argument("--rogue", action="store_true",
                    help="the obstacle source is not in obstacle_sources: the cost of a refused flood")
    ap.add_argument("--settle", type=float, default=3.0, help="seconds of running before the measured window")
    ap.add_argument("--source", type=int, default=0, help=argparse.SUPPRESS)  # run as the load's node (internal)
    args = ap.parse_args(argv)
    if args.source:
        obstacle_source(args.source, args.obstacles_rate)
        return 0
    if args.profile:
        profile(args.obstacles or 500)
        return 0
    cloud_decode()
    listed = "[/static_obstacles]" if args.rogue else f"[{SOURCE}]"
    load = ["--source", str(args.obstacles), "--obstacles-rate", str(args.obstacles_rate)] if args.obstacles else None
    procs = _start(_free_port(), listed if args.obstacles else None, load)
    try:
        lat, got, sent, steps = measure(args.seconds, settle=args.settle)
        lat = lat * 1e3
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=10)
    p50, p99 = np.percentile(lat, [50, 99])
    load = f" with {args.obstacles} obstacles at {args.obstacles_rate:g} Hz" if args.obstacles else ""
    load += " (refused: a rogue)" if args.obstacles and args.rogue else ""
    print(f"ros latency odom->cmd_vel_safe at 50 Hz{load}: n={len(lat)} p50={p50:.2f} ms p99={p99:.2f} ms "
          f"max={lat.max():.2f} ms (target p99 <= 5 ms)")
    if len(got) > 1:
        print(_rate_line(f"safe commands{load}", got) + " (target >= 49 Hz, gaps <= 60 ms)")
        print(_rate_line("odometry this bench sent (its own gaps)", sent))
    if len(steps):
        q = np.percentile(steps * 1e3, [50, 99])
        print(f"the node's step (SafetyStatus.solve_time): p50 {q[0]:.2f} ms, p99 {q[1]:.2f} ms, "
              f"max {steps.max() * 1e3:.2f} ms (n={len(steps)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
