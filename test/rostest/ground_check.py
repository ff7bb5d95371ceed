#!/usr/bin/env python3
"""rostest checks of the ground station (test/rostest/ground_station.test): scripted Joy and SafetyStatus in,
Twist, labels, backup requests and rumble out, compared with config/xbox.yaml and config/ground.yaml."""
import os
import unittest

import rospy
import rostest
import yaml
from geometry_msgs.msg import Twist
from mbcbf.msg import BackupLabel, SafetyStatus
from sensor_msgs.msg import Joy, JoyFeedbackArray
from std_msgs.msg import Int8

from mbcbf.ground.haptics import HapticsConfig, strength

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load(name):
    with open(os.path.join(ROOT, "config", name)) as f:
        return yaml.safe_load(f)


class GroundStation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("ground_check")
        cls.xbox, cls.haptics = load("xbox.yaml"), HapticsConfig.from_params(load("ground.yaml")["haptics"])
        cls.got = {"twist": [], "label": [], "request": [], "rumble": []}
        rospy.Subscriber("/mbcbf/cmd_vel_desired", Twist, cls.got["twist"].append)
        rospy.Subscriber("/mbcbf/backup_label", BackupLabel, cls.got["label"].append)
        rospy.Subscriber("/mbcbf/requested_backup", Int8, cls.got["request"].append)
        rospy.Subscriber("joy/set_feedback", JoyFeedbackArray, cls.got["rumble"].append)
        cls.joy = rospy.Publisher("joy", Joy, queue_size=10)
        cls.status = rospy.Publisher("/mbcbf/safety_status", SafetyStatus, queue_size=10)
        for pub, n in ((cls.joy, 2), (cls.status, 1)):  # joy: the teleop and the label buttons
            deadline = rospy.get_time() + 20.0
            while pub.get_num_connections() < n and rospy.get_time() < deadline:
                rospy.sleep(0.1)

    def wait(self, key, pred, timeout=5.0):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline:
            hits = [m for m in list(self.got[key]) if pred(m)]
            if hits:
                return hits
            rospy.sleep(0.05)
        self.fail(f"no matching {key} message; got {self.got[key][-3:]}")

    def send_joy(self, axes, pressed, times=3):
        buttons = [0] * self.xbox["n_buttons"]
        for b in pressed:
            buttons[b] = 1
        for _ in range(times):
            self.joy.publish(Joy(axes=axes, buttons=buttons))
            rospy.sleep(0.05)

    def test_teleop_labels_and_override(self):
        axes = [0.0] * self.xbox["n_axes"]
        axes[self.xbox["axis_linear"]["x"]], axes[self.xbox["axis_angular"]["yaw"]] = 0.5, -0.4
        self.send_joy(axes, [self.xbox["enable_button"]])
        v, w = 0.5 * self.xbox["scale_linear"]["x"], -0.4 * self.xbox["scale_angular"]["yaw"]
        self.wait("twist", lambda m: abs(m.linear.x - v) < 1e-6 and abs(m.angular.z - w) < 1e-6)
        n_before = len(self.got["twist"])
        self.send_joy(axes, [self.xbox["label_buttons"][1]])  # deadman released, Y pressed
        rospy.sleep(0.3)
        after = self.got["twist"][n_before:]
        self.assertEqual([(m.linear.x, m.angular.z) for m in after], [(0.0, 0.0)])  # exactly one zero Twist
        self.assertEqual([m.backup for m in self.wait("label", lambda m: True)], [1])
        self.assertEqual(self.wait("request", lambda m: True)[-1].data, 1)

    def test_haptics_rumble_and_stop(self):
        h = 0.5 * (self.haptics.h_warn + self.haptics.h_critical)
        for _ in range(5):
            self.status.publish(SafetyStatus(h=h))
            rospy.sleep(0.05)
        hits = self.wait("rumble", lambda m: m.array and m.array[0].intensity > 0.0)
        self.assertAlmostEqual(hits[0].array[0].intensity, strength(self.haptics, h), places=5)
        self.status.publish(SafetyStatus(h=self.haptics.h_warn + self.haptics.hysteresis + 0.5))
        self.wait("rumble", lambda m: all(f.intensity == 0.0 for f in m.array))


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "ground_station", GroundStation)
