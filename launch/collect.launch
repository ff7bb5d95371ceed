<!-- Data collection for the intention estimator: the robot side with labels switching the backup
     (the driver's pad buttons) and a rosbag of every topic the dataset reads (mbcbf.intention.training.bags).
       roslaunch mbcbf collect.launch prefix:=/data/mbcbf/run          (on the robot, with the ground station)
       roslaunch mbcbf collect.launch sim:=true headless:=true bag:=/tmp/run.bag duration:=60 seed:=7 \
                 plan:=/path/to/plan.yaml                              (simulated robot, scripted driver, headless)
     plan: a YAML with `legs:` as in config/scripted_joy.yaml (intention, goal [x, y], duration per leg);
     it replaces the scripted driver's legs (and any other scripted_joy key it holds). -->
<launch>
  <arg name="sim" default="false" doc="collect on the simulated robot (sim.launch) instead of the real one"/>
  <arg name="headless" default="false" doc="sim only: no rviz"/>
  <arg name="scripted_driver" default="$(arg headless)" doc="sim only: the scripted pad driver (nodes/scripted_joy) instead of the pad"/>
  <arg name="plan" default="$(find mbcbf)/config/scripted_joy.yaml" doc="scripted driver: YAML whose `legs` are the plan"/>
  <arg name="seed" default="0" doc="scripted driver: seed of the drivers' noise (leg i uses seed + i)"/>
  <arg name="duration" default="0" doc="stop recording (and the whole launch) after this many seconds; 0: run until Ctrl-C"/>
  <arg name="odom_topic" default="/ov_msckf/odomimu" doc="real robot only: the odometry topic"/>
  <arg name="prefix" default="/tmp/mbcbf_collect" doc="bag file prefix (rosbag record -o); its folder must exist"/>
  <arg name="bag" default="" doc="exact bag file name (rosbag record -O) instead of prefix + date"/>

  <include if="$(arg sim)" file="$(find mbcbf)/launch/sim.launch">
    <arg name="headless" value="$(arg headless)"/>
    <arg name="scripted_driver" value="$(arg scripted_driver)"/>
    <arg name="intention" value="false"/>
    <arg name="label_override" value="true"/>
  </include>
  <include unless="$(arg sim)" file="$(find mbcbf)/launch/robot.launch">
    <arg name="odom_topic" value="$(arg odom_topic)"/>
    <arg name="intention" value="false"/>
    <arg name="label_override" value="true"/>
  </include>
  <!-- the plan and the seed of the scripted driver (later params override those sim.launch loads) -->
  <group if="$(arg scripted_driver)">
    <rosparam ns="scripted_joy" command="load" file="$(arg plan)"/>
    <param name="scripted_joy/seed" value="$(arg seed)" type="int"/>
  </group>
  <!-- on the robot the odometry is OpenVINS' topic: read such bags with mbcbf.intention.training.bags.BagTopics(odom=...) -->
  <arg name="topics" value="/mbcbf/odom $(arg odom_topic) /mbcbf/cmd_vel_desired /mbcbf/cmd_vel_safe /mbcbf/obstacles /mbcbf/backup_label /mbcbf/safety_status /mbcbf/requested_backup /mbcbf/rewards /cmd_vel joy"/>
  <node pkg="rosbag" type="record" name="collect_record" output="screen" required="true"
        args="$(eval ('-O ' + bag if bag else '-o ' + prefix) + (' --duration=%s' % duration if float(duration) &gt; 0 else '') + ' ' + topics)"/>
</launch>
