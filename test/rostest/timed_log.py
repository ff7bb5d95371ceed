"""Thread-safe logs of (receipt time, value), shared by the rostest scripts' TestCase classes.

A class that mixes this in keeps its logs as class attributes (lists) filled by subscriber
callbacks, which run in rospy's threads; ``record`` appends under one lock, ``values`` reads the
values received in [t0, t1].
"""
import math
import threading

import rospy


class TimedLog:
    lock = threading.Lock()

    @classmethod
    def record(cls, store, value):
        with cls.lock:
            store.append((rospy.get_time(), value))

    @classmethod
    def values(cls, store, t0=-math.inf, t1=math.inf):
        with cls.lock:
            return [v for (t, v) in store if t0 <= t <= t1]


def clearance_and_distance(points, cones):
    """(min over the points of h = min over the cones of |p - c| - radius, path length) of [(x, y)] odometry."""
    h = min(min(math.hypot(x - c["x"], y - c["y"]) - c["radius"] for c in cones) for x, y in points)
    return h, sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:]))
