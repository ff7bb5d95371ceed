# Robot-side node params, loaded at the root namespace by launch/robot.launch and launch/sim.launch:
# each top-level key is a node's name, so its entries become that node's private params (~name).
# The filter's own gains (~filter/...) come from config/default.yaml.
# One key is no node's: base_in_imu (/base_in_imu), read by every node that reads the odometry.

base_in_imu:                  # pose of base_link in the odometry's child frame (OpenVINS: the IMU), applied by
                              # mbcbf.ros.frames.base_odometry, the one robot pose of the filter, the intention node,
                              # the markers, the simulated sensors and the scripted pad;
                              # `rosrun tf tf_echo imu base_link` on the robot (launch/sim.launch: identity)
  xyz: [0.0, 0.0, 0.0]        # translation [m]; measure on the GVR-Bot
  quaternion: [0.0, 0.0, 0.0, 1.0]  # rotation [x, y, z, w] (unit)

safety_filter:                # nodes/safety_filter (mbcbf.ros.safety.LoopConfig)
  rate: 50.0                  # control rate [Hz]; a step runs when odometry arrives, at most this often on average
  step_burst: 2.0             # steps saved for jittered odometry (a short interval after a long one still steps;
                              # faster odometry is thinned to `rate`, never more than this many steps back to back)
  odom_timeout: 0.2           # odometry older than this (stamp vs now) -> the filter commands a stop [s]
  cmd_timeout: 0.5            # no desired command for this long -> the desired command is zero [s]
  request_timeout: 1.0        # requested backup older than this -> keep the active backup (dead intention node) [s]
  label_override: false       # a driver's BackupLabel overrides the requested backup ...
  label_hold: 3.0             # ... for this long after the press [s]
  least_intervention: false   # true: ignore requests, pick the least-intervention backup every step (baseline)
  initial_backup: 0           # backup active at start (0 turn away, 1 straight away, 2 turn toward + reverse)
  flow_every: 1               # publish the backup flows (nav_msgs/Path) every this many steps (1 = every step)
  frame_id: global            # frame of the odometry, obstacles and flows (OpenVINS' "global")
  obstacle_sources:           # publishers (callerids) whose ObstacleArrays are taken; the filter keeps the latest
                              # array of each and uses their union; any other publisher is refused and named in the log
    - /static_obstacles       # nodes/static_obstacles: the map
    - /obstacle_tracker       # nodes/obstacle_tracker: the sensed obstacles ('*' alone takes anyone: tests only)
  required_obstacle_sources: []  # no motion before each of these has sent an array (robot.launch: the one it starts)
  obstacles_timeout: 0.0      # a source silent this long, or none heard yet -> stop [s]; 0: off (robot.launch: 1.0)
                              # (an empty array is a source that sees nothing, not a silent one)
  apply_static_obstacles: true  # add static_obstacles below in the filter itself (robot.launch: false, the map
                              # publisher carries them)
  static_obstacles:           # always present, in frame_id: the traffic cone; radius includes the robot's buffer
    - {x: 3.0, y: 0.0, vx: 0.0, vy: 0.0, radius: 0.6}
  input_limits:               # finite values beyond these are faults: the message is dropped and logged (mbcbf.ros.inputs)
    max_position: 10000.0     # |x|, |y| of the odometry and of an obstacle centre [m]
    max_speed: 20.0           # obstacle speed [m/s]
    max_radius: 1000.0        # obstacle radius [m]
    max_command: 100.0        # |v|, |w| of the desired command (sane values beyond the bounds are clipped by the filter)
    future_tolerance: 0.05    # an input stamped further ahead of its receipt is logged; its time is the receipt time [s]

intention_node:               # nodes/intention_node (the INTENT helper's predictor)
  model_path: ""              # the trained intention model file (set by the launch files; see models/)
  cmd_timeout: 0.5            # no desired command for this long -> u_des = 0 in the features [s]
  on_missing_model: least-intervention   # no usable model: request least-intervention (-1), or "hold" (request nothing)

sim_robot:                    # nodes/sim_robot (mbcbf.ros.sim_robot.SimRobotConfig)
  rate: 50.0                  # integration and odometry rate [Hz]
  x0: 0.0                     # initial pose [m]
  y0: 0.0                     # [m]
  theta0: 0.0                 # [rad]
  cmd_timeout: 0.5            # no drive command for this long -> the robot stops, like the drive computer [s]
  angular_sign: 1.0           # the simulated drive computer's yaw convention; keep equal to the bridge's
  frame_id: global            # odometry frame, as OpenVINS
  child_frame_id: base_link
