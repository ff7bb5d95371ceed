<!-- The whole stack on the simulated robot: sim_robot + robot.launch + the ground side.
     headless:=false  the ground station (joystick, teleop, labels, haptics, markers, rviz; ground_station.launch)
     headless:=true   the ground station without pad and rviz
     scripted_driver:=true (default: = headless) a scripted person on the pad (nodes/scripted_joy) publishes
                      sensor_msgs/Joy on `joy` instead of the pad, through the teleop node (used by `make demo`).
     scene:=building  config/maps/building.yaml (corridor, 0.9 m door, room with a table and chairs) and the people and
                      plan of config/scene_building.yaml instead of the traffic cone (`make demo SCENE=building`). -->
<launch>
  <arg name="headless" default="false"/>
  <arg name="scripted_driver" default="$(arg headless)" doc="a scripted pad driver (nodes/scripted_joy)"/>
  <arg name="intention" default="true"/>
  <arg name="model_path" default="$(find mbcbf)/models/intent-lstm.pt"/>
  <arg name="label_override" default="true" doc="labels (pad buttons) switch the backup in the sim"/>
  <arg name="least_intervention" default="false"/>
  <arg name="scene" default="cone" doc="cone: the traffic cone of robot.yaml; building: config/maps/building.yaml"/>
  <arg name="map" default="$(eval find('mbcbf') + '/config/maps/building.yaml' if scene == 'building' else '')"/>
  <arg name="walls_as_discs" default="0.0" doc="&gt; 0: walls as discs this far apart, for a discs-only filter [m]"/>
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
    <arg name="map" value="$(arg map)"/>
    <arg name="walls_as_discs" value="$(arg walls_as_discs)"/>
    <arg name="cloud_topics" value="[/cam_front/depth/points, /cam_left/depth/points, /cam_right/depth/points]"/>
  </include>

  <!-- after robot.launch's robot.yaml and perception.yaml: the building's people, plan and no cone -->
  <rosparam if="$(eval scene == 'building')" command="load" file="$(find mbcbf)/config/scene_building.yaml"/>

  <group if="$(eval obstacles == 'sensed')">
    <node pkg="mbcbf" type="sim_sensors" name="sim_sensors" output="screen">
      <remap from="odom" to="/mbcbf/odom"/>
      <param name="map" value="$(arg map)"/>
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
    <arg name="rviz_config" value="$(eval find('mbcbf') + '/rviz/' + ('building' if scene == 'building' else 'mbcbf') + '.rviz')"/>
  </include>

  <node if="$(arg scripted_driver)" pkg="mbcbf" type="scripted_joy" name="scripted_joy" output="screen">
    <rosparam command="load" file="$(find mbcbf)/config/sim.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/scripted_joy.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/xbox.yaml"/>
    <rosparam if="$(eval scene == 'building')" command="load" file="$(find mbcbf)/config/scripted_joy_building.yaml"/>
  </node>
</launch>
