#!/usr/bin/env python3
"""rostest: a scripted run on the simulated robot (robot_sim_run.test).

Records the drive topic, SafetyStatus and odometry for ``~duration`` seconds after the scripted
driver starts, kills the intention node at ``~kill_at`` seconds, and checks: the drive command rate,
h >= 0 from the odometry (h = |p - p_o| - R_o written out here) and in SafetyStatus, that labels
switched the backup, and that the filter kept filtering (never a stop) after the kill.
"""
import math
import unittest

import rosnode
import rospy
import rostest
from geometry_msgs.msg import Twist
from mbcbf.msg import SafetyStatus
from nav_msgs.msg import Odometry
from std_msgs.msg import Int8
from timed_log import TimedLog, clearance_and_distance

from mbcbf.reasons import StopReason

H_TOL = 1e-3  # [m]
LIVE_RATE = 25.0  # [Hz]: half the nominal 50 Hz -- the filter and the bridge still run (not a speed target)


class SimRun(TimedLog, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_sim_run")
        cls.cones = rospy.get_param("/safety_filter/static_obstacles")
        cls.drive, cls.status, cls.odom, cls.desired = [], [], [], []
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cls.record(cls.drive, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/mbcbf/safety_status", SafetyStatus, lambda m: cls.record(cls.status, m))
        rospy.Subscriber("/mbcbf/odom", Odometry, lambda m: cls.record(cls.odom, (m.pose.pose.position.x,
                                                                                m.pose.pose.position.y)))
        rospy.Subscriber("/mbcbf/cmd_vel_desired", Twist, lambda m: cls.record(cls.desired, m.linear.x))
        cls.requests = []  # the intention node's requests: proof that it runs before it is killed
        rospy.Subscriber("/mbcbf/requested_backup", Int8, lambda m: cls.record(cls.requests, m.data))
        end = rospy.get_time() + 90.0  # nodes start and load their kernels (torch, numba)
        while not any(abs(v) > 0.05 for v in cls.values(cls.desired)):
            if rospy.get_time() > end:
                raise AssertionError("the scripted driver never drove")
            rospy.sleep(0.1)
        cls.t0 = rospy.get_time()
        while not cls.requests:  # the intention node runs before it is killed (it may start after the driver)
            if rospy.get_time() > end:
                raise AssertionError("the intention node never published a request")
            rospy.sleep(0.1)
        rospy.sleep(max(0.0, cls.t0 + rospy.get_param("~kill_at") - rospy.get_time()))
        cls.t_kill = rospy.get_time()
        cls.killed, cls.kill_tries = cls.kill("/intention_node")
        rospy.sleep(max(0.0, rospy.get_param("~duration") - (rospy.get_time() - cls.t0)))
        cls.t1 = rospy.get_time()

    @staticmethod
    def kill(name, within=20.0):
        """``rosnode kill`` of ``name``, tried again while its XML-RPC call fails (a node busy on a loaded CPU
        can miss one); returns (the names killed, the tries)."""
        end, tries = rospy.get_time() + within, 0
        while True:
            tries += 1
            killed = rosnode.kill_nodes([name])[0]
            if killed or rospy.get_time() > end:
                return killed, tries
            rospy.sleep(0.5)

    def test_drive_rate(self):
        n = len(self.values(self.drive, self.t0, self.t1))
        rate = n / (self.t1 - self.t0)
        print(f"drive command rate: {rate:.1f} Hz over {self.t1 - self.t0:.1f} s")
        # the bridge sends at 50 Hz; a stalled chain shows as a rate near 0. Half the rate is the liveness floor
        # (a loaded 2-core CI machine gave 43-44 Hz): the speed itself is a benchmark's business, not a test's
        self.assertGreaterEqual(rate, LIVE_RATE)

    def test_h_nonnegative_from_odometry(self):
        pts = self.values(self.odom, self.t0, self.t1)
        self.assertGreater(len(pts), 100)
        min_h, travelled = clearance_and_distance(pts, self.cones)
        print(f"min h from odometry {min_h:.3f} m, travelled {travelled:.1f} m")
        self.assertGreater(travelled, 3.0, "the robot barely moved: the run proves nothing")
        self.assertLess(min_h, 0.6, "the robot never came near the cone: the run proves nothing")
        self.assertGreaterEqual(min_h, -H_TOL)

    def test_h_nonnegative_in_status_and_switches(self):
        status = self.values(self.status, self.t0, self.t1)
        # h is NaN only while no odometry has arrived (the driver may start before the simulated robot's first
        # odometry reaches the filter on a loaded machine): those stops come first, never once odometry flows
        waiting = [i for i, s in enumerate(status) if s.stop_reason == StopReason.NO_ODOMETRY.value]
        self.assertEqual(waiting, list(range(len(waiting))), "odometry lost mid-run")
        self.assertTrue(all(s.u.linear.x == 0.0 and s.u.angular.z == 0.0 for s in status[:len(waiting)]))
        status = status[len(waiting):]
        self.assertGreater(len(status), 100)
        self.assertFalse(any(math.isnan(s.h) for s in status))
        self.assertGreaterEqual(min(s.h for s in status), -H_TOL)
        active = [s.active_backup for s in status]
        switches = sum(1 for a, b in zip(active, active[1:]) if a != b)
        print(f"backups used {sorted(set(active))}, {switches} switches")
        self.assertGreaterEqual(len(set(active)), 2, "no switch happened")

    def test_intention_killed_robot_stays_safe(self):
        self.assertIn("/intention_node", self.killed, f"not killed after {self.kill_tries} tries")
        self.assertNotIn("/intention_node", rosnode.get_node_names())
        after = self.values(self.status, self.t_kill, self.t1)
        rate = len(after) / (self.t1 - self.t_kill)
        print(f"status rate after the kill: {rate:.1f} Hz")
        self.assertGreater(rate, LIVE_RATE, "the filter stopped publishing after the kill")
        odometry_stops = (StopReason.STALE_ODOMETRY, StopReason.NO_ODOMETRY)
        self.assertTrue(all(StopReason.parse(s.stop_reason)[0] not in odometry_stops for s in after),
                        sorted({s.stop_reason for s in after})[:5])
        self.assertGreaterEqual(min(s.h for s in after), -H_TOL)


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "robot_sim_run", SimRun)
