# GVR-Bot bridge params (nodes/gvrbot_bridge, mbcbf.ros.bridge.BridgeConfig), loaded into ~ by the launch files.
# See docs/robot.md, "Running on the GVR-Bot", for how to check them on the hardware.
rate: 50.0                # drive command rate [Hz] (public GVR-Bot lab code streams ~10 Hz; faster is fine)
timeout: 0.25             # watchdog: safe command older than this -> zero Twist [s]
# The |linear.x| and |angular.z| clamps are the filter's v_max and w_max: config/default.yaml, loaded into
# ~filter by the launch files, is the one place they are set.
angular_sign: 1.0         # +1, or -1 when the drive computer turns the other way for +angular.z (verify on hardware)
track_separation: 0.42    # s: distance between the track centres [m] (measure on the robot)
slip: 1.0                 # skid-steer multiplier on s (> 1: the tracks slip; fit w_measured = (v_r - v_l) / (slip s))
publish_tracks: false     # also publish [v_left, v_right] = v -/+ w slip s / 2 on ~tracks (Float64MultiArray)
drive_topic: /cmd_vel     # the drive computer's geometry_msgs/Twist topic (launch/robot.launch's drive_topic arg sets it)
# Who may drive (ROS 1 has no authentication; see docs/robot.md, "Security"): the callerid of the publisher,
# from the message's connection header.  Commands from any other node are refused and logged.
command_sources: [/safety_filter]        # nodes whose /mbcbf/cmd_vel_safe is driven ("*": anyone; tests only)
estop_release_sources: [/estop_panel]    # nodes that may release the latched e-stop (anyone may engage it)
