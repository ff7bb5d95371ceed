<!-- The whole stack on the simulated robot: sim_robot + robot.launch + the ground side.
     headless:=false  the ground station (joystick, teleop, labels, haptics, markers, rviz; ground_station.launch)
     headless:=true   the ground station without pad and rviz
     scripted_driver:=true (default: = headless) a scripted person on the pad (nodes/scripted_joy) publishes
                      sensor_msgs/Joy on `joy` instead of the pad, through the teleop node (used by `make demo`). -->
<launch>
  <arg name="headless" default="false"/>
  <arg name="scripted_driver" default="$(arg headless)" doc="a scripted pad driver (nodes/scripted_joy)"/>
  <arg name="intention" default="true"/>
  <arg name="model_path" default="$(find mbcbf)/models/intent-lstm.pt"/>
  <arg name="label_override" default="true" doc="labels (pad buttons) switch the backup in the sim"/>
  <arg name="least_intervention" default="false"/>
  <arg name="obstacles" default="yaml" doc="yaml: the cone of robot.yaml; sensed: simulated cameras (nodes/sim_sensors,
       scene in config/perception.yaml: the cone and a person crossing at 0.3 m/s) and the obstacle tracker"/>

  <include file="$(find mbcbf)/launch/robot.launch">
    <arg name="odom_topic" value="/mbcbf/odom"/>
    <arg name="drive_topic" value="/cmd_vel"/>
    <arg name="intention" value="$(arg intention)"/>
    <arg name="model_path" value="$(arg model_path)"/>
    <arg name="label_override" value="$(arg label_override)"/>
    <arg name="least_intervention" value="$(arg least_intervention)"/>
    <arg name="obstacles" value="$(arg obstacles)"/>
    <arg name="cloud_topics" value="[/cam_front/depth/points, /cam_left/depth/points, /cam_right/depth/points]"/>
  </include>

  <group if="$(eval obstacles == 'sensed')">
    <node pkg="mbcbf" type="sim_sensors" name="sim_sensors" output="screen">
      <remap from="odom" to="/mbcbf/odom"/>
    </node>
    <!-- the simulated cameras render 160 x 120 (a decimation of 4), so every 2nd pixel gives the 80 x 60 of stride 8 -->
    <param name="/obstacle_tracker/segmenter/stride" value="2"/>
  </group>

  <!-- the simulated robot's odometry is base_link's own: no lever arm, whatever robot.yaml says for the GVR-Bot -->
  <rosparam param="/base_in_imu">{xyz: [0.0, 0.0, 0.0], quaternion: [0.0, 0.0, 0.0, 1.0]}</rosparam>

  <node pkg="mbcbf" type="sim_robot" name="sim_robot" output="screen">
    <remap from="drive" to="/cmd_vel"/>
    <remap from="odom" to="/mbcbf/odom"/>
  </node>

  <!-- the ground side: the full ground station, or without pad and rviz when headless (teleop, labels, haptics, markers) -->
  <include file="$(find mbcbf)/launch/ground_station.launch">
    <arg name="use_pad" value="$(eval not scripted_driver)"/>
    <arg name="use_rviz" value="$(eval not headless)"/>
  </include>

  <node if="$(arg scripted_driver)" pkg="mbcbf" type="scripted_joy" name="scripted_joy" output="screen">
    <rosparam command="load" file="$(find mbcbf)/config/sim.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/scripted_joy.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/xbox.yaml"/>
  </node>
</launch>
