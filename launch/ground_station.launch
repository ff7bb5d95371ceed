<!-- The ground station: pad driver, teleop, label buttons, haptics, rviz markers and rviz.
     roslaunch mbcbf ground_station.launch [use_pad:=false] [use_rviz:=false] [manual_override:=true]
     Without a pad, run the keyboard teleop in a terminal instead: rosrun mbcbf teleop_keyboard
       (its params: section teleop_keyboard of config/ground.yaml, loaded by this launch file). -->
<launch>
  <arg name="use_pad" default="true" doc="start the joystick driver (false: Joy comes from elsewhere, e.g. scripted_joy)"/>
  <arg name="use_teleop" default="true" doc="start the Joy -> /mbcbf/cmd_vel_desired teleop"/>
  <arg name="use_rviz" default="true" doc="start rviz with rviz/mbcbf.rviz"/>
  <arg name="manual_override" default="false" doc="label buttons also request that backup (/mbcbf/requested_backup)"/>
  <arg name="pad_config" default="$(find mbcbf)/config/xbox.yaml" doc="pad layout, teleop and label params"/>
  <arg name="ground_config" default="$(find mbcbf)/config/ground.yaml" doc="haptics, markers and keyboard params"/>
  <arg name="rviz_config" default="$(find mbcbf)/rviz/mbcbf.rviz"/>

  <node if="$(arg use_pad)" pkg="mbcbf" type="joystick" name="joystick" output="screen">
    <rosparam command="load" file="$(arg pad_config)"/>
  </node>
  <node if="$(arg use_teleop)" pkg="mbcbf" type="teleop_joy" name="teleop_joy" output="screen">
    <rosparam command="load" file="$(arg pad_config)"/>
  </node>
  <node pkg="mbcbf" type="label_buttons" name="label_buttons" output="screen">
    <rosparam command="load" file="$(arg pad_config)"/>
    <param name="manual_override" value="$(arg manual_override)"/>
  </node>
  <!-- ground.yaml's sections are named after the nodes: haptics, markers, teleop_keyboard -->
  <rosparam command="load" file="$(arg ground_config)"/>
  <!-- the keyboard teleop's caps are the filter's v_max, w_max (rosrun mbcbf teleop_keyboard reads them here) -->
  <rosparam command="load" file="$(find mbcbf)/config/default.yaml" ns="teleop_keyboard"/>
  <node pkg="mbcbf" type="haptics" name="haptics" output="screen"/>
  <node pkg="mbcbf" type="markers" name="markers" output="screen"/>
  <node if="$(arg use_rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
