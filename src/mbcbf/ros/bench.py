"""Latency benchmark: odometry in -> safe command out through the running safety_filter node.

Starts a master on a free port and nodes/safety_filter (config/robot.yaml + config/default.yaml),
publishes Odometry at 50 Hz on a path toward the cone with a desired command, and times each
/mbcbf/cmd_vel_safe against the odometry message that triggered it.  Prints p50/p99/max; asserts
nothing (target p99 <= 5 ms).  ``bash scripts/with_env.sh python -m mbcbf.ros.bench [--seconds 20]``
"""
import argparse
import os
import socket
import subprocess
import time
from typing import List, Optional

import numpy as np

from ..config import REPO_ROOT

ROOT = REPO_ROOT


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(port: int) -> List[subprocess.Popen]:
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    logs = open(os.devnull, "w")
    procs = [subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=logs, stderr=logs)]
    time.sleep(3.0)
    subprocess.run(["rosparam", "load", os.path.join(ROOT, "config", "robot.yaml")], env=env, check=True)
    subprocess.run(["rosparam", "load", os.path.join(ROOT, "config", "default.yaml"), "/safety_filter"], env=env,
                   check=True)
    procs.append(subprocess.Popen([os.path.join(ROOT, "nodes", "safety_filter")], env=env, stdout=logs, stderr=logs))
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    return procs


def measure(seconds: float, rate: float = 50.0) -> np.ndarray:
    """Latencies [s] of odometry publish -> safe command receive, one per filter step."""
    import rospy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    rospy.init_node("mbcbf_latency_bench")
    got = []  # receive times of the safe commands

    rospy.Subscriber("/mbcbf/cmd_vel_safe", Twist, lambda _m: got.append(time.perf_counter()), queue_size=100,
                     tcp_nodelay=True)
    pub = rospy.Publisher("/mbcbf/odom", Odometry, queue_size=1, tcp_nodelay=True)
    cmd = rospy.Publisher("/mbcbf/cmd_vel_desired", Twist, queue_size=1)
    deadline = time.time() + 120.0
    while not got:  # the node loads its numba kernels first
        if time.time() > deadline:
            raise RuntimeError("the safety filter never answered")
        _publish(pub, cmd, 0.0, rospy)
        time.sleep(0.1)
    lat, x, period = [], 0.0, 1.0 / rate
    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end:
        n_before = len(got)
        t_pub = time.perf_counter()
        _publish(pub, cmd, x, rospy)
        while len(got) == n_before and time.perf_counter() - t_pub < period * 0.9:
            time.sleep(0.0002)
        if len(got) > n_before:
            lat.append(got[n_before] - t_pub)
        x = (x + 0.02) % 2.0
        time.sleep(max(0.0, period - (time.perf_counter() - t_pub)))
    return np.array(lat)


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


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description="odometry -> safe command latency of nodes/safety_filter")
    ap.add_argument("--seconds", type=float, default=20.0)
    args = ap.parse_args(argv)
    procs = _start(_free_port())
    try:
        lat = measure(args.seconds) * 1e3
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=10)
    p50, p99 = np.percentile(lat, [50, 99])
    print(f"ros latency odom->cmd_vel_safe at 50 Hz: n={len(lat)} p50={p50:.2f} ms p99={p99:.2f} ms "
          f"max={lat.max():.2f} ms (target p99 <= 5 ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
