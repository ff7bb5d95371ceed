#!/usr/bin/env python3
"""rostest: nodes/safety_filter under stale and bad inputs.

The test plays the robot: it publishes odometry at (0, 0, 0) and the desired command (0.5, 0) at
50 Hz, and checks the safe command and SafetyStatus while it stops the odometry (stop), sends NaN/inf
messages (dropped: the filter keeps going on the last valid ones) and stops the desired command (zero).
"""
import math
import threading
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from mbcbf.msg import Obstacle, ObstacleArray, SafetyStatus
from nav_msgs.msg import Odometry

from mbcbf.reasons import StopReason

V_DES = 0.5


class FilterInputs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_filter_inputs")
        cls.p = rospy.get_param("/safety_filter")
        cls.lock = threading.Lock()
        cls.safe, cls.status = [], []
        cls.send_odom, cls.send_cmd, cls.odom_x, cls.cmd_v = True, True, 0.0, V_DES
        rospy.Subscriber("/mbcbf/cmd_vel_safe", Twist, lambda m: cls.record(cls.safe, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/mbcbf/safety_status", SafetyStatus, lambda m: cls.record(cls.status, m))
        cls.pub_odom = rospy.Publisher("/mbcbf/odom", Odometry, queue_size=1)
        cls.pub_cmd = rospy.Publisher("/mbcbf/cmd_vel_desired", Twist, queue_size=1)
        cls.pub_obs = rospy.Publisher("/mbcbf/obstacles", ObstacleArray, queue_size=1)
        cls.timer = rospy.Timer(rospy.Duration(0.02), cls.tick)
        end = rospy.get_time() + 60.0  # the node compiles/loads its numba kernels first
        while not cls.filtering(cls.since(rospy.get_time() - 0.5, cls.status)):
            if rospy.get_time() > end:
                raise AssertionError("the filter never produced a filtered command")
            rospy.sleep(0.2)

    @classmethod
    def tearDownClass(cls):
        cls.timer.shutdown()  # no publish after rostest closes the topics ("publish() to a closed topic")

    @classmethod
    def tick(cls, _event):
        if cls.send_odom:
            msg = Odometry()
            msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "global"
            msg.pose.pose.position.x, msg.pose.pose.orientation.w = cls.odom_x, 1.0
            cls.pub_odom.publish(msg)
        if cls.send_cmd:
            t = Twist()
            t.linear.x = cls.cmd_v
            cls.pub_cmd.publish(t)

    @classmethod
    def record(cls, store, value):
        with cls.lock:
            store.append((rospy.get_time(), value))

    @classmethod
    def since(cls, t, store):
        with cls.lock:
            return [v for (ts, v) in store if ts >= t]

    @staticmethod
    def filtering(statuses):
        return bool(statuses) and all(StopReason.parse(s.stop_reason)[0] not in (StopReason.STALE_ODOMETRY,
                                                                                 StopReason.NO_ODOMETRY)
                                      for s in statuses)

    def test_1_filters_then_stops_on_stale_odometry(self):
        t0 = rospy.get_time()
        rospy.sleep(0.5)
        safe = self.since(t0, self.safe)
        self.assertTrue(all(v > 0.05 for v, _ in safe), f"expected forward motion: {safe[:3]}")
        self.assertTrue(all(v <= V_DES + 1e-6 for v, _ in safe))
        FilterInputs.send_odom = False
        t_stop = rospy.get_time()
        rospy.sleep(self.p["odom_timeout"] + 0.6)
        late = self.since(t_stop + self.p["odom_timeout"] + 0.1, self.safe)
        status = self.since(t_stop + self.p["odom_timeout"] + 0.1, self.status)
        self.assertGreater(len(late), 10, "the filter must keep publishing (stop commands) without odometry")
        self.assertTrue(all(u == (0.0, 0.0) for u in late), f"no stop on stale odometry: {late[:3]}")
        self.assertTrue(all(s.stop_reason == StopReason.STALE_ODOMETRY and not s.fallback and s.qp_status == ""
                            for s in status), sorted({(s.stop_reason, s.qp_status, s.fallback) for s in status})[:5])
        FilterInputs.send_odom = True
        rospy.sleep(0.5)
        recent = self.since(rospy.get_time() - 0.2, self.safe)
        self.assertGreater(recent[-1][0], 0.05, "no recovery with fresh odometry")

    def test_2_nan_inputs_dropped(self):
        nan = float("nan")
        t0 = rospy.get_time()
        bad_odom = Odometry()
        bad_odom.header.stamp = rospy.Time.now()
        bad_odom.pose.pose.position.x, bad_odom.pose.pose.orientation.w = nan, 1.0
        bad_cmd = Twist()
        bad_cmd.linear.x, bad_cmd.angular.z = math.inf, nan
        bad_obs = ObstacleArray(obstacles=[Obstacle(nan, 0.0, 0.0, 0.0, 0.6)])
        bad_obs.header.stamp = rospy.Time.now()
        for _ in range(20):  # interleaved with the valid stream (the valid one keeps the odometry fresh)
            self.pub_odom.publish(bad_odom)
            self.pub_cmd.publish(bad_cmd)
            self.pub_obs.publish(bad_obs)
            rospy.sleep(0.01)
        rospy.sleep(0.3)
        safe, status = self.since(t0, self.safe), self.since(t0, self.status)
        self.assertGreater(len(safe), 10)
        self.assertTrue(all(math.isfinite(v) and math.isfinite(w) for v, w in safe))
        self.assertTrue(all(v > 0.05 for v, _ in safe), "a NaN message changed the command")
        self.assertTrue(self.filtering(status))
        self.assertTrue(all(math.isfinite(s.h) and s.u_des.linear.x == V_DES for s in status))

    def test_3_no_desired_command_means_zero(self):
        FilterInputs.send_cmd = False
        t0 = rospy.get_time()
        rospy.sleep(self.p["cmd_timeout"] + 0.5)
        status = self.since(t0 + self.p["cmd_timeout"] + 0.1, self.status)
        FilterInputs.send_cmd = True
        self.assertGreater(len(status), 10)
        for s in status:
            self.assertEqual((s.u_des.linear.x, s.u_des.angular.z), (0.0, 0.0))
            self.assertLess(abs(s.u.linear.x), 1e-3, "u_des = 0 must give (about) zero here, far from the cone")


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "robot_filter_inputs", FilterInputs)
