#!/usr/bin/env python3
"""rostest: the robot and the ground station as two roslaunch processes with their own ROS_IP (two_machines.test).

The robot side runs under rostest with ROS_IP=127.0.0.1 (it holds the master); this test starts the
ground station (two_machines_ground.launch) as a second roslaunch with ROS_IP=127.0.0.2 and
ROS_MASTER_URI pointing at the robot's master, as on the Jetson and the ground-station laptop.
Checks: every node advertises the address of its machine (XML-RPC and the topics' TCPROS), the
driver's commands cross from the ground to the robot (the robot drives), the robot's status
crosses back (the markers node on the ground publishes), and h >= 0 from the odometry.
"""
import math
import os
import signal
import subprocess
import threading
import unittest
from urllib.parse import urlparse

import rosgraph
import rosnode
import rospy
import rostest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from visualization_msgs.msg import MarkerArray

ROBOT_IP, GROUND_IP = "127.0.0.1", "127.0.0.2"
ROBOT_NODES = ("/safety_filter", "/gvrbot_bridge", "/sim_robot", "/two_machines")
GROUND_NODES = ("/teleop_joy", "/label_buttons", "/haptics", "/markers", "/scripted_joy")
H_TOL = 1e-3


class TwoMachines(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("two_machines")
        cls.cones = rospy.get_param("/safety_filter/static_obstacles")
        cls.lock = threading.Lock()
        cls.odom, cls.drive, cls.markers = [], [], []
        rospy.Subscriber("/mbcbf/odom", Odometry, lambda m: cls.record(cls.odom, (m.pose.pose.position.x,
                                                                                m.pose.pose.position.y)))
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cls.record(cls.drive, m.linear.x))
        rospy.Subscriber("/mbcbf/markers", MarkerArray, lambda m: cls.record(cls.markers, len(m.markers)))
        port = urlparse(rosgraph.get_master_uri()).port
        env = dict(os.environ, ROS_IP=GROUND_IP, ROS_MASTER_URI=f"http://{ROBOT_IP}:{port}")
        env.pop("ROS_HOSTNAME", None)
        launch = os.path.join(os.path.dirname(os.path.abspath(__file__)), "two_machines_ground.launch")
        cls.ground = subprocess.Popen(["roslaunch", launch], env=env, start_new_session=True,
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        cls.ground_log = []
        threading.Thread(target=lambda: cls.ground_log.extend(cls.ground.stdout), daemon=True).start()
        end = rospy.get_time() + 90.0
        while not cls.moved() > 2.0:
            if rospy.get_time() > end or cls.ground.poll() is not None:
                break
            rospy.sleep(0.2)
        cls.uris = {name: rosnode.get_api_uri(rosgraph.Master("/two_machines"), name, skip_cache=True) for name in
                    ROBOT_NODES + GROUND_NODES}
        cls.state = rosgraph.Master("/two_machines").getSystemState()
        cls.t1 = rospy.get_time()

    @classmethod
    def tearDownClass(cls):
        if cls.ground.poll() is None:
            os.killpg(cls.ground.pid, signal.SIGINT)
            try:
                cls.ground.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(cls.ground.pid, signal.SIGKILL)

    @classmethod
    def record(cls, store, value):
        with cls.lock:
            store.append((rospy.get_time(), value))

    @classmethod
    def values(cls, store):
        with cls.lock:
            return [v for (_, v) in store]

    @classmethod
    def moved(cls):
        pts = cls.values(cls.odom)
        return sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts, pts[1:]))

    def test_1_each_node_advertises_its_machines_address(self):
        log = "".join(self.ground_log[-40:])
        for names, ip in ((ROBOT_NODES, ROBOT_IP), (GROUND_NODES, GROUND_IP)):
            for name in names:
                uri = self.uris[name]
                self.assertIsNotNone(uri, f"{name} is not running; ground log:\n{log}")
                self.assertEqual(urlparse(uri).hostname, ip, f"{name} at {uri}")

    def test_2_commands_cross_from_the_ground_to_the_robot(self):
        publishers = dict((topic, nodes) for topic, nodes in self.state[0])
        self.assertEqual(publishers.get("/mbcbf/cmd_vel_desired"), ["/teleop_joy"])
        self.assertGreater(self.moved(), 2.0, "the robot did not drive on the ground station's commands")
        self.assertGreater(max(self.values(self.drive)), 0.3)

    def test_3_status_crosses_from_the_robot_to_the_ground(self):
        subscribers = dict((topic, nodes) for topic, nodes in self.state[1])
        self.assertIn("/haptics", subscribers.get("/mbcbf/safety_status", []))
        self.assertGreater(len(self.values(self.markers)), 10, "the ground's markers node published nothing")

    def test_4_h_nonnegative(self):
        pts = self.values(self.odom)
        h = [min(math.hypot(x - c["x"], y - c["y"]) - c["radius"] for c in self.cones) for x, y in pts]
        self.assertGreaterEqual(min(h), -H_TOL)


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "two_machines", TwoMachines)
