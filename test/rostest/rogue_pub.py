#!/usr/bin/env python3
"""A rogue node for the security rostest: drives /mbcbf/cmd_vel_safe and releases the e-stop, all the time.

Params: ~v (linear.x it sends), ~rate [Hz].  The bridge must refuse both (config/bridge.yaml sources).
"""
import rospy
from geometry_msgs.msg import Twist
from std_msgs.msg import Bool

if __name__ == "__main__":
    rospy.init_node("rogue")
    cmd = rospy.Publisher("/mbcbf/cmd_vel_safe", Twist, queue_size=1)
    estop = rospy.Publisher("/mbcbf/estop", Bool, queue_size=1)
    msg = Twist()
    msg.linear.x = float(rospy.get_param("~v", 0.9))
    rate = rospy.Rate(float(rospy.get_param("~rate", 20.0)))
    while not rospy.is_shutdown():
        cmd.publish(msg)
        estop.publish(Bool(data=False))
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
