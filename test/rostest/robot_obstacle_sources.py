#!/usr/bin/env python3
"""rostest: obstacle sources (robot_obstacle_sources.test, issue 20).

The filter takes the map (/static_obstacles: the cone) and a stand-in tracker (/obstacle_tracker:
one disc at (0, -2), nearer than the cone at the start); a rogue node sends an empty array and 500
obstacles on the robot's way, in turn, at 10 Hz.  Checks:

1. true h >= 0 to the cone over the whole run (the robot drove past it);
2. every SafetyStatus h before the kill equals min(h_cone, h_disc) at its odometry (the union of the
   two sources and nothing of the rogue's), and each of the two was the nearest at some time;
3. the rogue is refused and named in the filter's log;
4. the tracker killed mid-run: a silent source, the filter stops (u = 0, stale_obstacles naming it);
5. every /cmd_vel finite and within v_max, w_max.
"""
import math
import unittest

import rosnode
import rospy
import rostest
from geometry_msgs.msg import Twist
from mbcbf.msg import SafetyStatus
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from timed_log import TimedLog, clearance_and_distance

from mbcbf.reasons import StopReason

H_TOL = 1e-3  # [m]
DISC = {"x": 0.0, "y": -2.0, "radius": 0.5}  # the stand-in tracker's obstacle (robot_obstacle_sources.test)


class SourcesRun(TimedLog, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("robot_obstacle_sources")
        cls.cones = rospy.get_param("/safety_filter/static_obstacles")
        cls.timeout = rospy.get_param("/safety_filter/obstacles_timeout")
        cls.odom, cls.status, cls.safe, cls.log, cls.desired, cls.drive = [], [], [], [], [], []
        limits = rospy.get_param("/safety_filter/filter")
        cls.v_max, cls.w_max = limits["v_max"], limits["w_max"]
        cls.poses = {}  # odometry stamp (ns) -> (x, y)
        rospy.Subscriber("/mbcbf/odom", Odometry, cls.on_odom, queue_size=50)
        rospy.Subscriber("/mbcbf/safety_status", SafetyStatus, lambda m: cls.record(
            cls.status, (m.header.stamp.to_nsec(), m.h, m.stop_reason, (m.u.linear.x, m.u.angular.z))), queue_size=50)
        rospy.Subscriber("/mbcbf/cmd_vel_safe", Twist, lambda m: cls.record(cls.safe, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/mbcbf/cmd_vel_desired", Twist, lambda m: cls.record(cls.desired, m.linear.x))
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cls.record(cls.drive, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/rosout", Log, lambda m: cls.record(cls.log, (m.name, m.msg)), queue_size=200)
        end = rospy.get_time() + 150.0  # the filter compiles its kernels before it subscribes (cold cache)
        while not any(math.hypot(x, y) > 0.05 for x, y in cls.values(cls.odom)):
            if rospy.get_time() > end:
                raise AssertionError("the robot never moved: the driver or the filter never started")
            rospy.sleep(0.05)
        cls.t0 = rospy.get_time()
        # the kill once the robot is past the cone (or after kill_at s): conditions, not timings, on a loaded CPU
        end = cls.t0 + rospy.get_param("~kill_at")
        while rospy.get_time() < end and not any(x > 3.8 for x, _ in cls.values(cls.odom)):
            rospy.sleep(0.05)
        cls.t_kill = rospy.get_time()
        rosnode.kill_nodes(["/obstacle_tracker"])
        cls.t_dead = rospy.get_time()  # its last array arrived before this
        t_stale = cls.t_dead + cls.timeout + 0.3
        end = rospy.get_time() + rospy.get_param("~after_kill")
        while rospy.get_time() < end and (rospy.get_time() < t_stale + 1.0 or len(cls.values(cls.safe, t_stale)) < 30):
            rospy.sleep(0.05)
        cls.t1 = rospy.get_time()

    @classmethod
    def on_odom(cls, msg):
        p = msg.pose.pose.position
        cls.record(cls.odom, (p.x, p.y))
        with cls.lock:
            cls.poses[msg.header.stamp.to_nsec()] = (p.x, p.y)

    def test_1_true_h_nonnegative_and_the_run_is_real(self):
        pts = self.values(self.odom, self.t0, self.t1)
        self.assertGreater(len(pts), 200)
        min_h, travelled = clearance_and_distance(pts, self.cones)
        print(f"min true h {min_h:.3f} m (cone), travelled {travelled:.2f} m")
        self.assertGreater(travelled, 1.0, "the robot barely moved: the run proves nothing")
        self.assertLess(min_h, 1.5, "the robot never came near the cone: the run proves nothing")
        self.assertGreaterEqual(min_h, -H_TOL)

    def test_2_status_h_is_that_of_the_two_sources_union(self):
        matched, nearest = 0, set()
        for stamp, h, reason, _ in self.values(self.status, self.t0, self.t_kill):
            with self.lock:
                pose = self.poses.get(stamp)
            if pose is None or not math.isfinite(h):
                continue
            hs = {"cone": min(math.hypot(pose[0] - c["x"], pose[1] - c["y"]) - c["radius"] for c in self.cones),
                  "disc": math.hypot(pose[0] - DISC["x"], pose[1] - DISC["y"]) - DISC["radius"]}
            self.assertAlmostEqual(h, min(hs.values()), delta=1e-4, msg=f"{reason} at {pose}: {hs}")
            nearest.add(min(hs, key=hs.get))
            matched += 1
        self.assertGreater(matched, 30)
        self.assertEqual(nearest, {"cone", "disc"}, "one source never mattered: the merge is not shown")

    def test_3_rogue_refused_and_named(self):
        lines = [m for name, m in self.values(self.log) if name == "/safety_filter" and "refused" in m]
        self.assertTrue(any("'/rogue'" in m for m in lines), lines[:5])

    def test_4_silent_source_stops_the_robot(self):
        # steps on odometry stamped timeout after the tracker died ran at least that late (receipt times on a
        # loaded CPU lag; the stamps do not)
        t = self.t_dead + self.timeout + 0.05
        late = [(r, u) for stamp, _, r, u in self.values(self.status) if stamp * 1e-9 > t]
        self.assertGreater(len(late), 10)
        self.assertTrue(all(u == (0.0, 0.0) for _, u in late), late[:5])
        self.assertTrue(all(StopReason.parse(r)[0] is StopReason.STALE_OBSTACLES and "/obstacle_tracker" in r
                            for r, _ in late),
                        sorted({r for r, _ in late})[:5])
        lines = [m for name, m in self.values(self.log)
                 if name == "/safety_filter" and StopReason.STALE_OBSTACLES.value in m]
        self.assertTrue(any("/obstacle_tracker" in m for m in lines), lines[:5])

    def test_5_cmd_vel_finite_and_within_bounds(self):
        drive = self.values(self.drive, self.t0, self.t1)
        self.assertGreater(len(drive), 100)
        for v, w in drive:
            self.assertTrue(math.isfinite(v) and math.isfinite(w), (v, w))
            self.assertLessEqual(abs(v), self.v_max + 1e-9)
            self.assertLessEqual(abs(w), self.w_max + 1e-9)
        print(f"/cmd_vel: {len(drive)} commands, max |v| {max(abs(v) for v, _ in drive):.3f}, "
              f"max |w| {max(abs(w) for _, w in drive):.3f}")


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "robot_obstacle_sources", SourcesRun)
