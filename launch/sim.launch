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

  <include file="$(find mbcbf)/launch/robot.launch">
    <arg name="odom_topic" value="/mbcbf/odom"/>
    <arg name="drive_topic" value="/cmd_vel"/>
    <arg name="intention" value="$(arg intention)"/>
    <arg name="model_path" value="$(arg model_path)"/>
    <arg name="label_override" value="$(arg label_override)"/>
    <arg name="least_intervention" value="$(arg least_intervention)"/>
  </include>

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
