#!/usr/bin/env python3
"""Publishes a fixed robot-side scene (odom, obstacles, safety status, flows, desired command, rewards) at
10 Hz, so that the markers node and rviz have something to draw without the robot stack.  Test helper."""
import math

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped, Twist
from mbcbf.msg import BackupRewards, Obstacle, ObstacleArray, SafetyStatus, Segment
from nav_msgs.msg import Odometry, Path

ROBOT = (1.2, 0.2, 0.15)  # x, y, theta
FLOWS = [(0.8, 0.9), (0.5, 0.0), (-0.6, -0.8), (0.0, 0.0)]  # (v, w) of the four backup flows drawn (k_b3 stands)


def unicycle_path(v, w, horizon=3.0, n=30):
    x, y, th = ROBOT
    path = Path()
    path.header.frame_id = "global"
    dt = horizon / n
    for _ in range(n + 1):
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y = x, y
        path.poses.append(pose)
        x, y, th = x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th + w * dt
    return path


def main():
    rospy.init_node("ground_scene_pub")
    pubs = {
        "odom": rospy.Publisher("/mbcbf/odom", Odometry, queue_size=1),
        "obstacles": rospy.Publisher("/mbcbf/obstacles", ObstacleArray, queue_size=1),
        "status": rospy.Publisher("/mbcbf/safety_status", SafetyStatus, queue_size=1),
        "cmd": rospy.Publisher("/mbcbf/cmd_vel_desired", Twist, queue_size=1),
        "rewards": rospy.Publisher("/mbcbf/rewards", BackupRewards, queue_size=1),
    }
    flow_pubs = [rospy.Publisher(f"/mbcbf/backup_flow/k{i}", Path, queue_size=1) for i in range(len(FLOWS))]
    odom = Odometry()
    odom.header.frame_id = "global"
    odom.pose.pose.position.x, odom.pose.pose.position.y = ROBOT[:2]
    odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = math.sin(ROBOT[2] / 2), math.cos(ROBOT[2] / 2)
    obstacles = ObstacleArray(obstacles=[Obstacle(x=3.0, y=0.0, radius=0.6),
                                         Obstacle(x=4.2, y=2.0, vx=-0.4, vy=-0.2, radius=0.5)],
                              segments=[Segment(x1=-1.0, y1=-2.2, x2=5.5, y2=-2.2, margin=0.45)])  # a wall
    obstacles.header.frame_id = "global"
    h = 1.2
    status = SafetyStatus(h=h, tanh_h=math.tanh(h), active_backup=1, requested_backup=1,
                          in_backup_set=[True, True, False, True], min_h_flow=[0.25, 0.7, -0.1, 1.2],
                          terminal_h_b=[0.1, 0.2, -0.3, 1.2], qp_status="solved", n_active=1, intervention=0.12)
    status.u_des.linear.x, status.u_des.angular.z = 0.8, 0.3
    tf = TransformStamped()  # global -> base_link, as the robot side (sim_robot, OpenVINS) broadcasts it
    tf.header.frame_id, tf.child_frame_id = "global", "base_link"
    tf.transform.translation.x, tf.transform.translation.y = ROBOT[:2]
    tf.transform.rotation = odom.pose.pose.orientation
    tf.header.stamp = rospy.Time.now()
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(tf)
    rewards = BackupRewards(rewards=[0.2, 0.75, 0.05], chosen=1)
    paths = [unicycle_path(v, w) for v, w in FLOWS]
    rate = rospy.Rate(10.0)
    while not rospy.is_shutdown():
        now = rospy.Time.now()
        for msg in (odom, obstacles, status, rewards):
            msg.header.stamp = now
        pubs["odom"].publish(odom)
        pubs["obstacles"].publish(obstacles)
        pubs["status"].publish(status)
        pubs["cmd"].publish(status.u_des)
        pubs["rewards"].publish(rewards)
        for pub, path in zip(flow_pubs, paths):
            pub.publish(path)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break


if __name__ == "__main__":
    main()
