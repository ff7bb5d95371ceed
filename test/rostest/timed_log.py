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
