<!-- The ground-station side of two_machines.test, started by two_machines.py as its own roslaunch process with
     ROS_IP=127.0.0.2 (the ground station's address) against the robot's master: the ground station without pad
     and rviz, and a scripted person on the pad (Joy -> teleop -> /mbcbf/cmd_vel_desired). -->
<launch>
  <include file="$(find mbcbf)/launch/ground_station.launch">
    <arg name="use_pad" value="false"/>
    <arg name="use_rviz" value="false"/>
  </include>
  <node pkg="mbcbf" type="scripted_joy" name="scripted_joy" output="screen">
    <rosparam command="load" file="$(find mbcbf)/config/sim.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/scripted_joy.yaml"/>
    <rosparam command="load" file="$(find mbcbf)/config/xbox.yaml"/>
    <param name="start_delay" value="0.5"/>
    <rosparam param="legs">
      - {intention: go-to-goal, goal: [6.0, 1.0], duration: 30.0}
    </rosparam>
  </node>
</launch>
