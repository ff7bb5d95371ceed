# The Xbox pad on the ground station: the joystick driver, the teleop and the label buttons all read this
# file (launch/ground_station.launch loads it into each node's private namespace; launch/sim.launch loads it
# into scripted_joy's as well, so the scripted pad presses what the teleop reads).
#
# Joy layout (nodes/joystick with SDL's GameController mapping, as the ROS joy node gives an Xbox 360 pad):
#   axes    0 left stick left/right (left +1)   1 left stick up/down (up +1)     2 LT (+1 released, -1 pressed)
#           3 right stick left/right (left +1)  4 right stick up/down (up +1)    5 RT (+1 released, -1 pressed)
#           6 d-pad left/right (left +1)        7 d-pad up/down (up +1)
#   buttons 0 A  1 B  2 X  3 Y  4 LB  5 RB  6 back  7 start  8 guide (Xbox)  9 left stick  10 right stick
# A pad without an SDL GameController mapping gives its raw axes (negated, as the joy node does) and buttons.
#
# Defaults: hold LB and steer with the left stick (up: forward, left: turn left); X, Y, B label k_b0, k_b1, k_b2.

# --- joystick driver (nodes/joystick) ---
dev_name: ""                  # use the first pad whose SDL name contains this ("" = any pad)
prefer_gamecontroller: true   # use SDL's GameController mapping (the layout above) when SDL knows the pad
deadzone: 0.05                # stick deadzone as a fraction of full scale; output rescaled to keep [-1, 1]
autorepeat_rate: 20.0         # [Hz] republish the unchanged state this often (0 = only on change); the teleop
                              # streams cmd_vel_desired at this rate while the deadman is held
coalesce_interval: 0.001      # [s] publish a change at most this often, so that events close together go in one Joy
poll_rate: 200.0              # [Hz] how often SDL is polled for the pad's state and hot-plug events (one read of
                              # SDL's event queue per poll; autorepeat deadlines are met to within 1/poll_rate)
rescan_interval: 1.0          # [s] while no pad is open, scan SDL's device list at least this often (also on
                              # any device arrival or change in device count), in case a hot-plug event was lost
rumble_duration: 1.0          # [s] each rumble command lasts this long unless renewed or stopped (as the joy node)
frame_id: joy                 # header.frame_id of the Joy messages

# --- teleop (nodes/teleop_joy; teleop_twist_joy's names and meanings) ---
axis_linear: {x: 1}           # Joy axis for linear.x (forward speed v): left stick up/down
scale_linear: {x: 1.0}        # [m/s] v at full stick (the filter's v_max)
scale_linear_turbo: {x: 1.0}  # [m/s] v at full stick while the turbo button is held
axis_angular: {yaw: 0}        # Joy axis for angular.z (turn rate w): left stick left/right
scale_angular: {yaw: 1.5}     # [rad/s] w at full stick (the filter's w_max)
scale_angular_turbo: {yaw: 1.5}  # [rad/s] w at full stick while the turbo button is held
enable_button: 4              # deadman: LB; released -> one zero Twist, then nothing
enable_turbo_button: -1       # turbo button (acts as a deadman with the turbo scales); -1 = none (e.g. 5 for RB)
require_enable_button: true   # false: drive without holding the deadman (not for the real robot)
joy_timeout: 0.5              # [s] no Joy for this long while driving -> one zero Twist (stale input means stop)

# --- label buttons (nodes/label_buttons) ---
label_buttons: [2, 3, 1]      # pad button that labels backup k_b0, k_b1, k_b2: X, Y, B (press = one label)
label_source: joy_button      # BackupLabel.source of these labels
manual_override: false        # true: a label press also requests that backup on /mbcbf/requested_backup
                              # (std_msgs/Int8; run without the intention node, which publishes there too)
least_intervention_button: -1 # with manual_override: this button requests -1, the least-intervention selector
                              # (-1 = none; e.g. 0 for A)

# --- size of the Joy layout (read by the scripted pad, nodes/scripted_joy) ---
n_axes: 8                     # Joy axes in the layout above
n_buttons: 11                 # Joy buttons in the layout above
