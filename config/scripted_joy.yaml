# The scripted pad driver (nodes/scripted_joy, mbcbf.sim.scripted_pad) used by `make demo` and the rostests.
mode: joy                 # joy: sensor_msgs/Joy on `joy` (through teleop); twist: /mbcbf/cmd_vel_desired + labels
rate: 50.0                # publish rate [Hz]
start_delay: 2.0          # wait this long after the first odometry before driving [s]
wait_for_filter: true     # and start the plan only once the filter publishes /mbcbf/safety_status (it does
                          # after its warm-up; a first run after a core edit compiles kernels for minutes)
press_time: 0.3           # a label button is held this long at the start of each leg [s]
seed: 0                   # seed of the drivers' noise (leg i uses seed + i)
# The pad layout (axis_linear, scale_linear, axis_angular, scale_angular, enable_button, label_buttons, n_axes,
# n_buttons; teleop_twist_joy names) is the teleop node's: launch/sim.launch loads config/xbox.yaml on top of this.
# The plan, looped: each leg drives from where the robot is to its goal with a human-like driver
# (mbcbf.sim.drivers intentions; the leg's label is its intention's backup).  The cone is at (3, 0).
legs:
  - {intention: go-to-goal, goal: [6.0, 1.0], duration: 12.0}   # past the cone: the filter steers round (k_b0)
  - {intention: stop-near, goal: [4.2, 0.0], duration: 7.0}     # turn back, stop in front of the cone (k_b1)
  - {intention: back-away, goal: [7.0, 0.0], duration: 6.0}     # reverse away, facing it (k_b2)
  - {intention: go-to-goal, goal: [0.0, -1.0], duration: 14.0}  # back past the cone (k_b0)
  - {intention: stop-near, goal: [1.8, 0.0], duration: 7.0}     # (k_b1)
  - {intention: back-away, goal: [-1.0, 0.0], duration: 6.0}    # (k_b2)
