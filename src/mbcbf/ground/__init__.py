"""The ground station: pad, teleop, label buttons, haptics and rviz markers (pure logic, no rospy).

- ``joymap``: SDL pad readings -> the ROS joy node's axes/buttons (deadzone, Xbox layout, publish gate).
- ``pad``: the pygame/SDL pad with hot-plug and rumble (used by ``nodes/joystick``).
- ``rumble``: sensor_msgs/JoyFeedback entries -> (strong, weak) motor intensities.
- ``teleop``: Joy -> Twist with teleop_twist_joy's parameters and deadman.
- ``keyboard``: teleop_twist_keyboard's key bindings.
- ``labels``: pad buttons -> backup labels (rising edges).
- ``haptics``: h(x) -> rumble strength, rate-limited with hysteresis.
- ``markers``: dial, flow and goal geometry; ``marker_msgs`` builds the visualization_msgs from it.
"""
