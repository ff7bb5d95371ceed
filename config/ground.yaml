# Ground station tunables other than the pad's (those are in config/xbox.yaml).
# Each section is named after its node: launch/ground_station.launch loads this file in its own namespace,
# so that a section becomes that node's private params (rosrun: `rosparam load config/ground.yaml` first).

haptics:                      # nodes/haptics: rumble when h(x) nears the safe set's boundary (driver's taste)
  h_warn: 0.5                 # [m] start rumbling when h drops below this
  h_critical: 0.05            # [m] full strength at and below this h
  strength_min: 0.25          # rumble intensity (0..1) just below h_warn
  strength_max: 1.0           # rumble intensity (0..1) at h_critical; linear in between
  weak_ratio: 0.5             # weak-motor intensity as a fraction of the strong motor's
  hysteresis: 0.05            # [m] stop only once h >= h_warn + hysteresis (no buzzing on the threshold)
  rate: 10.0                  # [Hz] most rumble updates per second (the stop goes out at once)
  status_timeout: 0.5         # [s] no SafetyStatus for this long -> stop rumbling

markers:                      # nodes/markers: the rviz display (rviz/mbcbf.rviz shows /mbcbf/markers)
  frame: global               # fixed frame of every marker (OpenVINS' world frame)
  rate: 10.0                  # [Hz] MarkerArray publish rate
  lifetime: 0.5               # [s] a marker not renewed for this long disappears (stale data vanishes)
  n_backups: 4                # backup flows subscribed: /mbcbf/backup_flow/k0 .. k{n-1} (filter.backups' length)
  robot_length: 0.9           # [m] footprint drawn for the robot (GVR-Bot about 0.9 x 0.55 m)
  robot_width: 0.55           # [m]
  obstacle_buffer: 0.45       # [m] part of an obstacle's radius R_o that is the robot's buffer: the solid
                              # cylinder has radius R_o - buffer, the translucent one R_o
  static_obstacles: []        # obstacles always drawn, e.g. [{x: 3.0, y: 0.0, radius: 0.6}] (vx, vy optional)
  static_obstacles_from: ""   # ... or, when static_obstacles is empty, the list in this param ("" = none; the
                              # filter's obstacles, static ones included, arrive on /mbcbf/obstacles anyway)
  # the driver's intermediate goal x_g is cmd_vel_desired held for the filter's filter.unblock.horizon
  # (config/default.yaml; the node reads /safety_filter/filter): no horizon here
  goal_steps: 20              # integration points of the x_g path
  flow_colors:                # RGBA per backup controller: k_b0 orange, k_b1 green, k_b2 violet, k_b3 (stop) red;
    - [1.0, 0.5, 0.0, 1.0]    # k_b3's flow stands still: it shows as its end sphere on the robot
    - [0.2, 0.8, 0.2, 1.0]
    - [0.7, 0.3, 1.0, 1.0]
    - [0.9, 0.15, 0.15, 1.0]
  flow_width: 0.04            # [m] line width of an inactive flow (the active one is 3x, and opaque)
  dial_radius: 0.6            # [m] radius of the tanh(h) dial (the per-backup tanh(min h along flow) dials: half)
  dial_offset: [-0.6, 1.9]    # [m] dial centre relative to the robot, in the global frame
  reward_offset: [1.6, 1.4]   # [m] reward bars' origin relative to the robot, in the global frame

teleop_keyboard:              # nodes/teleop_keyboard (teleop_twist_keyboard's keys)
  speed: 0.5                  # [m/s] initial forward speed per key (q/z/w/x change it by 10 %)
  turn: 1.0                   # [rad/s] initial turn rate per key (q/z/e/c change it by 10 %)
  # the caps are the filter's v_max and w_max: config/default.yaml, loaded into ~filter by ground_station.launch
  repeat_rate: 20.0           # [Hz] cmd_vel_desired publish rate
  key_timeout: 0.6            # [s] no key for this long -> stop (longer than the terminal's key-repeat delay)
