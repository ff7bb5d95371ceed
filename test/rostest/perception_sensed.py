#!/usr/bin/env python3
"""rostest: the stack on sensed obstacles (perception_sensed.test).

Drives for ``~duration`` seconds after the scripted driver starts, then feeds bad input.  Truth:
/mbcbf/sim/true_obstacles (true radii, velocities) moved to each odometry stamp; true h =
|p - c| - (radius + ~buffer) is written out here.
"""
import math
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
from geometry_msgs.msg import Twist
from mbcbf.msg import Obstacle, ObstacleArray, SafetyStatus
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Header
from timed_log import TimedLog

H_TOL = 1e-3  # [m]


class SensedRun(TimedLog, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("perception_sensed")
        cls.odom, cls.truth, cls.obstacles, cls.status, cls.drive, cls.desired, cls.logs = [], [], [], [], [], [], []
        rospy.Subscriber("/mbcbf/odom", Odometry, lambda m: cls.record(cls.odom, (
            m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y)))
        rospy.Subscriber("/mbcbf/sim/true_obstacles", ObstacleArray, lambda m: cls.record(cls.truth, m))
        rospy.Subscriber("/mbcbf/obstacles", ObstacleArray, lambda m: cls.record(cls.obstacles, m))
        rospy.Subscriber("/mbcbf/safety_status", SafetyStatus, lambda m: cls.record(cls.status, m))
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cls.record(cls.drive, (m.linear.x, m.angular.z)))
        rospy.Subscriber("/mbcbf/cmd_vel_desired", Twist, lambda m: cls.record(cls.desired, m.linear.x))
        rospy.Subscriber("/rosout", Log, lambda m: cls.record(cls.logs, (m.name, m.msg)))
        end = rospy.get_time() + 120.0
        while not any(abs(v) > 0.05 for v in cls.values(cls.desired)):
            if rospy.get_time() > end:
                raise AssertionError("the scripted driver never drove")
            rospy.sleep(0.1)
        cls.t0 = rospy.get_time()
        rospy.sleep(rospy.get_param("~duration"))
        cls.publishers = [p for t, p in rosgraph.Master("/perception_sensed").getSystemState()[0]
                          if t == "/mbcbf/obstacles"]
        cls.t1 = rospy.get_time()
        cls.bad_input()
        cls.t2 = rospy.get_time()

    @classmethod
    def bad_input(cls):
        """Empty, all-NaN and unknown-frame clouds to the tracker; a wrong-frame obstacle array to the filter."""
        cloud = rospy.Publisher("/cam_front/depth/points", PointCloud2, queue_size=5)
        rogue = rospy.Publisher("/mbcbf/obstacles", ObstacleArray, queue_size=5)
        rospy.sleep(1.0)
        fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
        nan = np.full((4, 4, 3), np.nan, dtype=np.float32).tobytes()
        for _ in range(30):
            now = rospy.Time.now()
            cloud.publish(PointCloud2(header=Header(stamp=now, frame_id="cam_front_depth_optical_frame"), height=1,
                                      width=0, fields=fields, point_step=12, row_step=0, data=b""))
            rospy.sleep(0.02)
            cloud.publish(PointCloud2(header=Header(stamp=now, frame_id="cam_front_depth_optical_frame"), height=4,
                                      width=4, fields=fields, point_step=12, row_step=48, data=nan))
            rospy.sleep(0.02)
            cloud.publish(PointCloud2(header=Header(stamp=now, frame_id="nowhere"), height=1, width=1, fields=fields,
                                      point_step=12, row_step=12, data=np.zeros(3, np.float32).tobytes()))
            x, y = cls.values(cls.odom)[-1][1:]
            arr = ObstacleArray(obstacles=[Obstacle(x, y, 0.0, 0.0, 1.0)])  # on the robot, in a wrong frame
            arr.header.stamp, arr.header.frame_id = now, "map"
            rogue.publish(arr)
            rospy.sleep(0.06)
        rospy.sleep(0.5)

    def true_h(self, t0, t1):
        """(stamp, true h) at every odometry message, the truth moved to its stamp."""
        truth = sorted(self.values(self.truth, t0 - 1.0, t1), key=lambda m: m.header.stamp.to_sec())
        stamps = np.array([m.header.stamp.to_sec() for m in truth])
        buffer = rospy.get_param("~buffer")
        out = []
        for stamp, x, y in self.values(self.odom, t0, t1):
            k = int(np.searchsorted(stamps, stamp)) - 1
            if k < 0:
                continue
            m = truth[k]
            dt = stamp - m.header.stamp.to_sec()
            out.append((stamp, min(math.hypot(x - o.x - o.vx * dt, y - o.y - o.vy * dt) - o.radius - buffer
                                   for o in m.obstacles)))
        return out

    def test_1_one_publisher_of_the_obstacle_topic(self):
        self.assertEqual(self.publishers, [["/obstacle_tracker"]])

    def test_2_true_h_nonnegative(self):
        h = self.true_h(self.t0, self.t2)
        pts = self.values(self.odom, self.t0, self.t1)
        travelled = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(pts, pts[1:]))
        steps = [s for s in self.values(self.status, self.t0, self.t1) if not s.stop_reason]
        acted = max((s.intervention for s in steps), default=0.0)
        print(f"min true h {min(v for _, v in h):.3f} m over {len(h)} odometry messages, travelled {travelled:.1f} m, "
              f"largest intervention {acted:.3f} over {len(steps)} filter steps")
        self.assertGreater(len(h), 500)
        self.assertGreater(travelled, 3.0, "the robot barely moved: the run proves nothing")
        # not vacuous: the robot passed near what it sensed, and the filter changed the driver's command for it
        self.assertLess(min(v for _, v in h), 1.0, "the robot never came near an obstacle: the run proves nothing")
        self.assertGreater(acted, 0.05, "the filter never changed the command on the sensed obstacles: the run "
                                        "proves nothing")
        self.assertGreaterEqual(min(v for _, v in h), -H_TOL)
        drive = self.values(self.drive, self.t0, self.t2)
        self.assertTrue(all(math.isfinite(v) and math.isfinite(w) and abs(v) <= 1.0 + 1e-9 for v, w in drive))

    def test_3_the_moving_person_is_tracked(self):
        """Some published obstacle sits within 0.15 m of the person, moving within 0.15 m/s of its velocity, for
        more than 2 s of the run: in more than 20 of its 0.1 s bins (a count of arrays would depend on the rate the
        tracker keeps on a loaded machine; its runs here gave 167-534 good arrays of ~600)."""
        truth = self.values(self.truth, self.t0, self.t1)
        good, bins, arrays = 0, set(), 0
        for msg in self.values(self.obstacles, self.t0, self.t1):
            t = msg.header.stamp.to_sec()
            ref = min(truth, key=lambda m: abs(m.header.stamp.to_sec() - t))
            p = ref.obstacles[1]
            dt = t - ref.header.stamp.to_sec()
            px, py = p.x + p.vx * dt, p.y + p.vy * dt
            arrays += 1
            if any(math.hypot(o.x - px, o.y - py) < 0.15 and math.hypot(o.vx - p.vx, o.vy - p.vy) < 0.15
                   for o in msg.obstacles):
                good += 1
                bins.add(int(math.floor(t / 0.1)))
        print(f"person tracked in {good} of {arrays} obstacle arrays, {len(bins)} bins of 0.1 s")
        self.assertGreater(len(bins), 20)  # 2 s

    def test_4_bad_input_warned_and_survived(self):
        logs = self.values(self.logs, self.t1, self.t2 + 1.0)
        text = " | ".join(msg for name, msg in logs)
        for needle in ("empty cloud", "NaN/inf", "no transform", "refused an ObstacleArray in frame 'map'"):
            self.assertIn(needle, text)
        n = sum(m.header.frame_id == "global" for m in self.values(self.obstacles, self.t1 + 1.0, self.t2))
        self.assertGreater(n / (self.t2 - self.t1 - 1.0), 10.0, "the tracker stopped publishing")
        status = self.values(self.status, self.t1 + 1.0, self.t2)
        self.assertTrue(status and min(s.h for s in status) > -0.5, "the wrong-frame obstacle reached the filter")


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "perception_sensed", SensedRun)
