#!/usr/bin/env python3
"""An obstacle publisher for the obstacle-sources rostest: a stand-in source, or a rogue.

Params: ~obstacles (list of [x, y, vx, vy, radius]), ~rate [Hz], ~mode: "fixed" publishes ~obstacles;
"rogue" alternates an empty array and ~n obstacles (default 500) scattered over ~area (x0, y0, x1, y1),
none of them on the filter's cone -- what a replayed bag or a stray node would send.
"""
import random

import rospy
from mbcbf.msg import Obstacle, ObstacleArray

if __name__ == "__main__":
    rospy.init_node("obstacle_pub")
    mode = rospy.get_param("~mode", "fixed")
    fixed = [Obstacle(*o) for o in rospy.get_param("~obstacles", [])]
    x0, y0, x1, y1 = rospy.get_param("~area", [-5.0, -5.0, 10.0, 5.0])
    rnd = random.Random(int(rospy.get_param("~seed", 0)))
    many = [Obstacle(rnd.uniform(x0, x1), rnd.uniform(y0, y1), 0.0, 0.0, 0.3)
            for _ in range(int(rospy.get_param("~n", 500)))]
    pub = rospy.Publisher("/mbcbf/obstacles", ObstacleArray, queue_size=1)
    rate = rospy.Rate(float(rospy.get_param("~rate", 10.0)))
    k = 0
    while not rospy.is_shutdown():
        msg = ObstacleArray(obstacles=fixed if mode == "fixed" else ([] if k % 2 else many))
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), "global"
        pub.publish(msg)
        k += 1
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
