#!/usr/bin/env python3
"""rostest: fault injection on the simulated robot stack (robot_faults.test, issue 11).

The test relays the simulated robot's odometry (/mbcbf/odom, the true pose) to the filter's
(/fault/odom) and injects, one after the other:

1. an obstacle of radius 40 m that contains the robot, on /mbcbf/obstacles (a perception ghost);
2. one odometry stamped 3 s in the future, then no odometry for 1 s: the filter must stop within
   odom_timeout (before the fix it kept commanding motion for 3.2 s);
3. an obstacle with vx = 1e308 (dropped; the filter keeps running);
4. desired commands with angular.z = inf and linear.x = 1e308 (dropped; the markers node lives on);
5. odometry with a quaternion of norm 2 (same yaw) and with a zero quaternion (dropped);
6. /usr/bin/rostopic echo -n 1 /mbcbf/safety_status (the system python reads the messages).

Over the whole run: the true h (|p - p_o| - R_o to the configured cone, written out here) >= 0,
and every /cmd_vel finite and within the filter's v_max, w_max.
"""
import copy
import math
import os
import subprocess
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from mbcbf.msg import Obstacle, ObstacleArray, SafetyStatus
from nav_msgs.msg import Odometry
from timed_log import TimedLog, clearance_and_distance
from visualization_msgs.msg import MarkerArray

from mbcbf.reasons import Fallback, StopReason

H_TOL = 1e-3  # [m]
ROSTOPIC = "/usr/bin/rostopic"


class FaultRun(TimedLog, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_faults")
        cls.cones = rospy.get_param("/safety_filter/static_obstacles")
        limits = rospy.get_param("/safety_filter/filter")
        cls.v_max, cls.w_max = limits["v_max"], limits["w_max"]
        cls.odom_timeout = rospy.get_param("/safety_filter/odom_timeout")
        cls.drive, cls.safe, cls.odom, cls.status, cls.markers, cls.desired = [], [], [], [], [], []
        cls.relay, cls.mangle = True, None  # relay odometry; mangle(msg) -> msg to send instead
        cls.pub_odom = rospy.Publisher("/fault/odom", Odometry, queue_size=1, tcp_nodelay=True)
        cls.pub_obs = rospy.Publisher("/mbcbf/obstacles", ObstacleArray, queue_size=1)
        cls.pub_des = rospy.Publisher("/mbcbf/cmd_vel_desired", Twist, queue_size=1)
        rospy.Subscriber("/mbcbf/odom", Odometry, cls.on_odom, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cls.record(cls.drive, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/mbcbf/cmd_vel_safe", Twist, lambda m: cls.record(cls.safe, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/mbcbf/safety_status", SafetyStatus,
                         lambda m: cls.record(cls.status, (m.qp_status, m.stop_reason, m.fallback)))
        rospy.Subscriber("/mbcbf/markers", MarkerArray, lambda m: cls.record(cls.markers, len(m.markers)))
        rospy.Subscriber("/mbcbf/cmd_vel_desired", Twist, lambda m: cls.record(cls.desired, m.linear.x))
        cls.wait(lambda: any(abs(v) > 0.05 for v in cls.values(cls.desired)), 90.0, "the scripted driver never drove")
        cls.t0 = rospy.get_time()
        cls.inject()
        cls.t1 = rospy.get_time()

    # ---------------------------------------------------------------- plumbing
    @staticmethod
    def wait(cond, timeout, what):
        end = rospy.get_time() + timeout
        while not cond():
            if rospy.get_time() > end:
                raise AssertionError(what)
            rospy.sleep(0.05)

    @classmethod
    def on_odom(cls, msg):
        p = msg.pose.pose.position
        cls.record(cls.odom, (p.x, p.y))
        if cls.relay:
            cls.pub_odom.publish(cls.mangle(msg) if cls.mangle is not None else msg)

    @classmethod
    def obstacles(cls, items):
        msg = ObstacleArray(obstacles=[Obstacle(*o) for o in items])
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "global"
        cls.pub_obs.publish(msg)

    @classmethod
    def burst(cls, publish, seconds, rate=10.0):
        end = rospy.get_time() + seconds
        while rospy.get_time() < end:
            publish()
            rospy.sleep(1.0 / rate)

    # ---------------------------------------------------------------- the faults
    @classmethod
    def inject(cls):
        rospy.sleep(1.5)
        # 1. a ghost of radius 40 m containing the robot, for 3 s, then cleared (an empty array)
        x, y = cls.values(cls.odom)[-1]
        cls.t_ghost = rospy.get_time()
        cls.burst(lambda: cls.obstacles([(x - 30.0, y, 0.0, 0.0, 40.0)]), 3.0)
        cls.obstacles([])
        cls.t_ghost_end = rospy.get_time()
        rospy.sleep(1.0)
        # 2. one odometry 3 s in the future, then silence for 1 s
        def future(msg):
            out = copy.deepcopy(msg)
            out.header.stamp = rospy.Time.now() + rospy.Duration(3.0)
            cls.relay = False  # this one only
            return out
        cls.mangle = future
        cls.wait(lambda: not cls.relay, 2.0, "no odometry to stamp in the future")
        cls.t_silence = rospy.get_time()
        rospy.sleep(1.0)
        cls.t_silence_end = rospy.get_time()
        cls.mangle, cls.relay = None, True
        rospy.sleep(1.0)
        # 3. an absurd obstacle
        cls.t_absurd = rospy.get_time()
        cls.burst(lambda: cls.obstacles([(5.0, 1.0, 1e308, 0.0, 0.5)]), 1.0)
        cls.obstacles([])
        cls.t_absurd_end = rospy.get_time()
        # 4. desired commands with inf and 1e308 (the scripted driver keeps publishing too)
        def bad_twists():
            for v, w in ((0.5, math.inf), (1e308, 0.0), (math.nan, 0.0)):
                t = Twist()
                t.linear.x, t.angular.z = v, w
                cls.pub_des.publish(t)
        cls.t_twist = rospy.get_time()
        cls.burst(bad_twists, 1.0)
        rospy.sleep(1.0)
        cls.t_twist_end = rospy.get_time()
        # 5. quaternions of norm 2 and 0 (every other message)
        flip = [False]

        def scaled(msg):
            out = copy.deepcopy(msg)
            flip[0] = not flip[0]
            k = 2.0 if flip[0] else 0.0
            q = out.pose.pose.orientation
            q.x, q.y, q.z, q.w = k * q.x, k * q.y, k * q.z, k * q.w
            return out
        cls.t_quat = rospy.get_time()
        cls.mangle = scaled
        rospy.sleep(1.5)
        cls.mangle = None
        cls.t_quat_end = rospy.get_time()
        # 6. the system python's rostopic reads SafetyStatus
        cls.echo = None
        if os.path.exists(ROSTOPIC):
            cls.echo = subprocess.run([ROSTOPIC, "echo", "-n", "1", "/mbcbf/safety_status"], capture_output=True,
                                      text=True, timeout=60)
        rospy.sleep(1.0)

    # ---------------------------------------------------------------- checks over the whole run
    def test_1_true_h_nonnegative_and_the_run_is_real(self):
        pts = self.values(self.odom, self.t0, self.t1)
        self.assertGreater(len(pts), 200)
        min_h, travelled = clearance_and_distance(pts, self.cones)
        print(f"min true h {min_h:.3f} m, travelled {travelled:.2f} m")
        self.assertGreater(travelled, 1.0, "the robot barely moved: the run proves nothing")
        self.assertLess(min_h, 1.5, "the robot never came near the cone: the run proves nothing")
        self.assertGreaterEqual(min_h, -H_TOL)

    def test_2_cmd_vel_finite_and_within_bounds(self):
        drive = self.values(self.drive, self.t0, self.t1)
        self.assertGreater(len(drive), 30 * (self.t1 - self.t0))  # the bridge's 50 Hz, with margin for a loaded CPU
        for v, w in drive:
            self.assertTrue(math.isfinite(v) and math.isfinite(w), (v, w))
            self.assertLessEqual(abs(v), self.v_max + 1e-9)
            self.assertLessEqual(abs(w), self.w_max + 1e-9)

    def test_3_containing_obstacle_uses_the_fallback(self):
        status = self.values(self.status, self.t_ghost + 0.3, self.t_ghost_end)
        # the robot inside an obstacle: a fallback (best_flow), not a stop
        self.assertTrue(any(Fallback.from_status(q) is Fallback.BEST_FLOW and f and not r for q, r, f in status),
                        sorted(set(status))[:5])

    def test_4_future_stamp_then_silence_stops_within_the_timeout(self):
        late = self.values(self.safe, self.t_silence + self.odom_timeout + 0.15, self.t_silence_end)
        self.assertGreater(len(late), 8, "the filter stopped publishing")  # its timer steps at rate / 2 then
        self.assertTrue(all(u == (0.0, 0.0) for u in late), f"moved on a frozen state: {late[:5]}")
        status = self.values(self.status, self.t_silence + self.odom_timeout + 0.15, self.t_silence_end)
        self.assertTrue(status and all(r == StopReason.STALE_ODOMETRY and q == "" and not f for q, r, f in status),
                        sorted(set(status)))

    def test_5_absurd_obstacle_is_dropped_and_the_filter_runs_on(self):
        during = self.values(self.status, self.t_absurd, self.t_absurd_end)
        self.assertGreater(len(during) / (self.t_absurd_end - self.t_absurd), 25.0)  # it keeps stepping (50 Hz)
        self.assertFalse(any(StopReason.parse(r)[0] is StopReason.FILTER_ERROR for _, r, _ in during))

    def test_6_bad_twists_do_not_freeze_the_markers(self):
        after = self.values(self.markers, self.t_twist, self.t_twist_end)
        self.assertGreater(len(after), 10, "the markers node stopped publishing")

    def test_7_scaled_and_zero_quaternions(self):
        status = self.values(self.status, self.t_quat + 0.2, self.t_quat_end)
        self.assertGreater(len(status), 20)  # every other odometry (the zero quaternions) is dropped
        odometry_stops = (StopReason.STALE_ODOMETRY, StopReason.NO_ODOMETRY)
        self.assertFalse(any(StopReason.parse(r)[0] in odometry_stops for _, r, _ in status), sorted(set(status))[:5])

    @unittest.skipIf(not os.path.exists(ROSTOPIC), "no /usr/bin/rostopic")
    def test_8_system_rostopic_reads_safety_status(self):
        self.assertIsNotNone(self.echo)
        self.assertEqual(self.echo.returncode, 0, self.echo.stderr[-1500:])
        self.assertIn("qp_status", self.echo.stdout)
        self.assertIn("stop_reason", self.echo.stdout)


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "robot_faults", FaultRun)
