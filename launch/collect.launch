<!-- Data collection for the intention estimator: the robot side with labels switching the backup
     (the driver's pad buttons) and a rosbag of every topic the dataset reads (mbcbf.intention.bags).
       roslaunch mbcbf collect.launch prefix:=/data/mbcbf/run          (on the robot, with the ground station)
       roslaunch mbcbf collect.launch sim:=true headless:=true         (on the simulated robot, scripted driver) -->
<launch>
  <arg name="sim" default="false" doc="collect on the simulated robot (sim.launch) instead of the real one"/>
  <arg name="headless" default="false" doc="sim only: no ground station, scripted driver"/>
  <arg name="odom_topic" default="/ov_msckf/odomimu" doc="real robot only: the odometry topic"/>
  <arg name="prefix" default="/tmp/mbcbf_collect" doc="bag file prefix (rosbag record -o); its folder must exist"/>

  <include if="$(arg sim)" file="$(find mbcbf)/launch/sim.launch">
    <arg name="headless" value="$(arg headless)"/>
    <arg name="intention" value="false"/>
    <arg name="label_override" value="true"/>
  </include>
  <include unless="$(arg sim)" file="$(find mbcbf)/launch/robot.launch">
    <arg name="odom_topic" value="$(arg odom_topic)"/>
    <arg name="intention" value="false"/>
    <arg name="label_override" value="true"/>
  </include>
  <!-- on the robot the odometry is OpenVINS' topic: read such bags with mbcbf.intention.bags.BagTopics(odom=...) -->
  <node pkg="rosbag" type="record" name="collect_record" output="screen"
        args="-o $(arg prefix) /mbcbf/odom $(arg odom_topic) /mbcbf/cmd_vel_desired /mbcbf/cmd_vel_safe /mbcbf/obstacles
              /mbcbf/backup_label /mbcbf/safety_status /mbcbf/requested_backup /mbcbf/rewards /cmd_vel joy"/>
</launch>
