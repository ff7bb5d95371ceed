<!-- The robot side: safety filter, intention estimator and GVR-Bot bridge.
     On the robot: roslaunch mbcbf robot.launch   (OpenVINS publishes /ov_msckf/odomimu; the drive computer
     listens on /cmd_vel).  launch/sim.launch includes this file with the simulated robot's topics. -->
<launch>
  <arg name="odom_topic" default="/ov_msckf/odomimu" doc="nav_msgs/Odometry the filter uses (OpenVINS)"/>
  <arg name="drive_topic" default="/cmd_vel" doc="geometry_msgs/Twist topic of the GVR-Bot drive computer"/>
  <arg name="intention" default="true" doc="run the intention node (requested backup from the LSTM-DNN)"/>
  <arg name="model_path" default="$(find mbcbf)/models/intent-lstm.pt" doc="trained intention model file"/>
  <arg name="label_override" default="false" doc="a driver's label overrides the requested backup"/>
  <arg name="least_intervention" default="false" doc="ignore requests; least-intervention selector"/>
  <arg name="obstacles" default="yaml" doc="yaml: nodes/static_obstacles publishes safety_filter/static_obstacles;
       sensed: nodes/obstacle_tracker tracks them in cloud_topics / scan_topics (config/perception.yaml)"/>
  <arg name="cloud_topics" default="[/cam_front/depth/color/points, /cam_left/depth/color/points, /cam_right/depth/color/points]"
       doc="sensor_msgs/PointCloud2 topics of the depth cameras (obstacles:=sensed); [] for none"/>
  <arg name="scan_topics" default="[]" doc="sensor_msgs/LaserScan topics, each with its own tf (obstacles:=sensed); [] for none"/>
  <arg name="map" default="" doc="obstacles:=yaml: a map YAML (walls, boxes, discs; mbcbf.maps) static_obstacles publishes
       beside its list; a path or a name under config/maps/; empty for none"/>
  <arg name="walls_as_discs" default="0.0" doc="&gt; 0: the map's walls go out as discs this far apart (a discs-only
       filter) [m]; 0: as segments"/>
  <arg name="obstacles_timeout" default="1.0" doc="no obstacle array for this long -> the filter stops [s]"/>

  <!-- per-node params: each top-level key of robot.yaml is a node name -->
  <rosparam command="load" file="$(find mbcbf)/config/robot.yaml"/>
  <rosparam command="load" file="$(find mbcbf)/config/perception.yaml"/>

  <node pkg="mbcbf" type="safety_filter" name="safety_filter" output="screen" required="true">
    <rosparam command="load" file="$(find mbcbf)/config/default.yaml"/>
    <param name="label_override" value="$(arg label_override)"/>
    <param name="least_intervention" value="$(arg least_intervention)"/>
    <!-- the sources below carry every obstacle (obstacle_sources in robot.yaml); the filter only subscribes,
         and waits for the one this launch starts -->
    <param name="apply_static_obstacles" value="false"/>
    <param name="obstacles_timeout" value="$(arg obstacles_timeout)"/>
    <rosparam if="$(eval obstacles == 'yaml')" param="required_obstacle_sources">[/static_obstacles]</rosparam>
    <rosparam if="$(eval obstacles == 'sensed')" param="required_obstacle_sources">[/obstacle_tracker]</rosparam>
    <remap from="/mbcbf/odom" to="$(arg odom_topic)"/>
  </node>

  <node if="$(eval obstacles == 'yaml')" pkg="mbcbf" type="static_obstacles" name="static_obstacles" output="screen">
    <param name="map" value="$(arg map)"/>
    <param name="walls_as_discs" value="$(arg walls_as_discs)"/>
  </node>
  <node if="$(eval obstacles == 'sensed')" pkg="mbcbf" type="obstacle_tracker" name="obstacle_tracker" output="screen">
    <rosparam param="cloud_topics" subst_value="true">$(arg cloud_topics)</rosparam>
    <rosparam param="scan_topics" subst_value="true">$(arg scan_topics)</rosparam>
  </node>

  <node if="$(arg intention)" pkg="mbcbf" type="intention_node" name="intention_node" output="screen">
    <rosparam command="load" file="$(find mbcbf)/config/intention.yaml"/>  <!-- ~predictor: the switching law -->
    <param name="model_path" value="$(arg model_path)"/>
    <remap from="/mbcbf/odom" to="$(arg odom_topic)"/>
  </node>

  <node pkg="mbcbf" type="gvrbot_bridge" name="gvrbot_bridge" output="screen">
    <rosparam command="load" file="$(find mbcbf)/config/bridge.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/default.yaml"/>  <!-- ~filter: v_max, w_max clamps -->
    <param name="drive_topic" value="$(arg drive_topic)"/>
  </node>
</launch>
