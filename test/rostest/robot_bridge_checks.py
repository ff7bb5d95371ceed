#!/usr/bin/env python3
"""rostest: nodes/gvrbot_bridge against its spec (config/bridge.yaml values, read from the param server).

A rogue node (rogue_pub.py) publishes 0.9 m/s on /mbcbf/cmd_vel_safe and e-stop releases all the
time: the watchdog and e-stop checks fail if the bridge took any of them.  The last check kills the
bridge while commands stream: its last word on /cmd_vel must be zero.
"""
import math
import threading
import unittest

import rosnode
import rospy
import rostest
from geometry_msgs.msg import Twist
from std_msgs.msg import Bool, Float64MultiArray


def twist(v, w):
    msg = Twist()
    msg.linear.x, msg.angular.z = v, w
    return msg


class BridgeChecks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_bridge_checks")
        cls.p = dict(rospy.get_param("/gvrbot_bridge"))
        for name in ("v_max", "w_max"):  # the clamps: the filter's, from config/default.yaml in ~filter
            cls.p.setdefault(name, cls.p["filter"][name])
        cls.lock = threading.Lock()
        cls.drive, cls.tracks = [], []
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cls.record(cls.drive, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/gvrbot_bridge/tracks", Float64MultiArray, lambda m: cls.record(cls.tracks, tuple(m.data)))
        cls.rogue = []
        rospy.Subscriber("/mbcbf/cmd_vel_safe", Twist, lambda m: cls.record(
            cls.rogue, m.linear.x) if m._connection_header.get("callerid") == "/rogue" else None)
        cls.pub = rospy.Publisher("/mbcbf/cmd_vel_safe", Twist, queue_size=1)
        cls.estop = rospy.Publisher("/mbcbf/estop", Bool, queue_size=1, latch=True)
        cls.wait_for(lambda: cls.pub.get_num_connections() > 0 and len(cls.drive) > 0, 20.0)

    @classmethod
    def record(cls, store, value):
        with cls.lock:
            store.append((rospy.get_time(), value))

    @staticmethod
    def wait_for(cond, timeout):
        end = rospy.get_time() + timeout
        while not cond():
            if rospy.get_time() > end:
                raise AssertionError("timed out waiting for the bridge")
            rospy.sleep(0.05)

    def stream(self, v, w, seconds):
        """Publish the safe command at 50 Hz; return the drive commands received meanwhile (after 0.2 s)."""
        t0 = rospy.get_time()
        rate = rospy.Rate(50)
        while rospy.get_time() - t0 < seconds:
            self.pub.publish(twist(v, w))
            rate.sleep()
        return self.since(t0 + 0.2)

    def since(self, t, store=None):
        with self.lock:
            return [value for (ts, value) in (store if store is not None else self.drive) if ts >= t]

    def silence(self, seconds):
        t0 = rospy.get_time()
        rospy.sleep(seconds)
        return t0

    def test_1_forward_clamp_tracks(self):
        got = self.stream(0.5, 0.3, 1.0)
        self.assertGreater(len(got), 20)
        for v, w in got:
            self.assertAlmostEqual(v, 0.5, places=6)
            self.assertAlmostEqual(w, self.p["angular_sign"] * 0.3, places=6)
        t_big = rospy.get_time()
        got = self.stream(5.0, -9.0, 1.0)
        for v, w in got:
            self.assertAlmostEqual(v, self.p["v_max"], places=6)
            self.assertAlmostEqual(w, -self.p["angular_sign"] * self.p["w_max"], places=6)
        s = self.p["slip"] * self.p["track_separation"]
        tracks = self.since(t_big + 0.2, self.tracks)
        self.assertGreater(len(tracks), 20)
        for left, right in tracks:  # v -/+ w s / 2 of the clamped command
            self.assertAlmostEqual(left, self.p["v_max"] + self.p["w_max"] * s / 2, places=6)
            self.assertAlmostEqual(right, self.p["v_max"] - self.p["w_max"] * s / 2, places=6)

    def test_2_watchdog_stops(self):
        self.stream(0.5, 0.0, 0.5)
        t0 = self.silence(self.p["timeout"] + 0.5)
        late = [u for u in self.since(t0 + self.p["timeout"] + 0.15)]
        self.assertGreater(len(late), 5)
        self.assertTrue(all(u == (0.0, 0.0) for u in late), f"watchdog did not stop: {late[:5]}")
        got = self.stream(0.4, 0.0, 0.6)  # and it recovers with fresh commands
        self.assertAlmostEqual(got[-1][0], 0.4, places=6)

    def test_3_estop_latches(self):
        self.estop.publish(Bool(data=True))
        got = self.stream(0.5, 0.2, 1.0)
        self.assertGreater(len(got), 20)
        self.assertTrue(all(u == (0.0, 0.0) for u in got), "e-stop did not stop the robot")
        self.estop.publish(Bool(data=False))
        rospy.sleep(0.2)
        got = self.stream(0.5, 0.2, 0.8)
        self.assertAlmostEqual(got[-1][0], 0.5, places=6)

    def test_4_nan_dropped(self):
        self.stream(0.3, 0.0, 0.5)
        t0 = rospy.get_time()
        self.stream(float("nan"), 0.1, 0.3)
        self.stream(0.3, float("inf"), 0.6)  # NaN/inf only: the last valid one ages out -> watchdog zero
        got = self.since(t0)
        self.assertTrue(all(math.isfinite(v) and math.isfinite(w) for v, w in got))
        self.assertEqual(got[-1], (0.0, 0.0))

    def test_5_rogue_publisher_is_refused(self):
        t0 = rospy.get_time()
        self.stream(0.3, 0.0, 0.5)
        rospy.sleep(1.0)
        self.assertGreater(len(self.since(t0, self.rogue)), 10, "the rogue node is not publishing")
        with self.lock:
            driven = [v for _, (v, _) in self.drive]
        self.assertNotIn(0.9, driven, "the bridge drove a rogue command")
        self.assertEqual(self.since(t0 + 0.5 + self.p["timeout"] + 0.1)[-1], (0.0, 0.0))

    def test_9_shutdown_sends_a_final_zero(self):
        """Killed while a command streams: the last /cmd_vel message is zero, no timer publish after it."""
        done = threading.Event()

        def kill():
            rospy.sleep(0.5)
            rosnode.kill_nodes(["/gvrbot_bridge"])
            done.set()
        threading.Thread(target=kill, daemon=True).start()
        t0 = rospy.get_time()
        self.stream(0.5, 0.0, 1.5)
        self.assertTrue(done.is_set())
        rospy.sleep(1.0)
        got = self.since(t0)
        self.assertGreater(len(got), 10)
        self.assertIn((0.5, 0.0), got)
        self.assertEqual(got[-1], (0.0, 0.0), f"last drive commands: {got[-5:]}")


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "robot_bridge", BridgeChecks)
