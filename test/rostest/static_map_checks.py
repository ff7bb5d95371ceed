#!/usr/bin/env python3
"""rostest: nodes/static_obstacles publishes a map (static_map.test); the markers node draws its walls."""
import unittest

import rospy
import rostest
from mbcbf.msg import ObstacleArray
from visualization_msgs.msg import Marker, MarkerArray

from mbcbf.maps import load_map, walls_as_discs
from mbcbf.obstacles import Obstacle, Segment
from mbcbf.ros import conversions as conv


class StaticMapChecks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("static_map_checks")
        cls.m = load_map("building")

    def test_segments_discs_and_list_are_published(self):
        msg = rospy.wait_for_message("/mbcbf/obstacles", ObstacleArray, timeout=20.0)
        got, _ = conv.obstacles_from_msg(msg)
        expected = self.m.obstacles() + [Obstacle(12.6, -1.0, radius=0.7)]
        self.assertEqual(msg.header.frame_id, "global")
        self.assertEqual([o for o in got if isinstance(o, Segment)], [o for o in expected if isinstance(o, Segment)])
        self.assertEqual([o for o in got if isinstance(o, Obstacle)], [o for o in expected if isinstance(o, Obstacle)])
        self.assertEqual(len(msg.segments), 28)

    def test_walls_as_discs(self):
        msg = rospy.wait_for_message("/static_discs/obstacles", ObstacleArray, timeout=20.0)
        self.assertEqual(len(msg.segments), 0)
        self.assertEqual(len(msg.obstacles), len(walls_as_discs(self.m.obstacles(), 0.5)))

    def test_markers_draw_the_walls(self):
        end = rospy.get_time() + 20.0
        while rospy.get_time() < end:
            arr = rospy.wait_for_message("/mbcbf/markers", MarkerArray, timeout=20.0)
            walls = [m for m in arr.markers if m.ns == "walls"]
            if walls:
                self.assertEqual(walls[0].type, Marker.LINE_LIST)
                self.assertEqual(len(walls[0].points), 2 * 28)
                return
        self.fail("no walls marker within 20 s")


if __name__ == "__main__":
    rostest.rosrun("mbcbf", "static_map", StaticMapChecks)
