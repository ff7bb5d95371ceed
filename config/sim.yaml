# Simulation parameters (mbcbf.sim.SimConfig). Loaded by `mbcbf sim`, `mbcbf eval` and the benchmark.
sim:
  substeps: 10            # fine integration steps per control period (zero-order hold on the command)
  actuation_lag: 0.0      # first-order lag time constant of the tracks on (v, w) [s]; 0 = none (default)
  odom_noise_xy: 0.0      # std of the white odometry noise on x and y seen by driver and filter [m]; 0 = none
  odom_noise_theta: 0.0   # std of the white odometry noise on theta [rad]; 0 = none
  stop_at_goal: true      # end the episode when the goal is first reached
  flow_every: 0.5         # store every backup's flow each this many seconds, for the plots [s]
  walls_as_discs: 0.0     # > 0: the filter and the selector see each wall and box edge as static discs every this many
                          # metres (radius margin + spacing / 2; mbcbf.maps.walls_as_discs), the baseline for a
                          # discs-only filter; true h still uses the segments. 0 = the segments themselves [m]

# Scripted human-like drivers (mbcbf.sim.drivers.DriverParams); a scenario's `driver:` section overrides these.
driver:
  speed: 0.8              # cruise speed |v| [m/s] (clipped to the filter's v_max)
  k_heading: 2.5          # heading gain: w = k_heading * heading error [1/s] (clipped to w_max)
  k_stop: 1.0             # slow-down gain near the goal: |v| <= k_stop * distance [1/s]
  margin: 0.35            # clearance the driver aims for beside an obstacle it passes [m]
  capture: 0.5            # a pass point counts as reached within this distance (then on to the next) [m]
  delay: 0.2              # reaction delay: the driver acts on what it saw this long ago [s]
  noise_v: 0.05           # std of the driver's Ornstein-Uhlenbeck noise on v [m/s]
  noise_w: 0.15           # std of the driver's Ornstein-Uhlenbeck noise on w [rad/s]
  noise_tau: 0.5          # correlation time of that noise [s]
  v_max: 1.0              # full-scale |v| of the pad [m/s]; commands are clipped to it
  w_max: 1.5              # full-scale |w| of the pad [rad/s]
  steer_at: 0.0           # pass intentions head for the goal until the robot is within this distance of an
                          # obstacle's edge, then steer for the pass point (a late steerer); 0 = from the start [m]
  arrive: 0.1             # within this distance of its final target the driver lets go of the stick (v = w = 0):
                          # without it the heading error to a point a few cm away (seen `delay` late) made the
                          # driver spin on the spot at every goal; 0 = never lets go [m]

# Hindsight labels (mbcbf.sim.labels): roll out each backup from the current state with the same driver.
labels:
  horizon: 2.0            # length of each rollout [s]
  every: 0.25             # one hindsight label each this many seconds (held in between) [s]
  fallback_cost: 1.0      # cost added per second of rollout spent in a filter fallback [m/s]
  tie_tol: 0.02           # costs within this of the best count as ties; a tie keeps the driver's own label

# `mbcbf eval`: N seeded random scenarios x selectors.
eval:
  n: 20                   # number of random scenarios
  seed: 0                 # base seed; scenario i uses seed + i
  selectors: [0, 1, 2, least-intervention, oracle]  # "learned" is added when the intention model is available
  duration: 25.0          # episode length [s]

# The blocked-driver metric (Episode.metrics() blocked_share, blocked_longest; mbcbf eval; the demo's report):
# a step is blocked when the driver asks to move and the robot does not move, or the driver asks to turn and the
# robot neither moves nor turns.
blocked:
  v_des_min: 0.3          # the driver asks to move: |v_des| >= this [m/s]
  speed_max: 0.05         # the robot does not move: its odometry speed < this [m/s]
  w_des_min: 0.5          # the driver asks to turn: |w_des| >= this [rad/s] ...
  yaw_rate_max: 0.1       # ... and the robot does not turn: its odometry yaw rate < this [rad/s] (nor moves)
  window: 0.2             # speed and yaw rate of step k from the poses over [t_k, t_k + window] (odometry noise) [s]
  net_window: 1.0         # ... and step k is blocked too when the driver's mean command over [t_k, t_k + net_window]
                          # asks to move or turn and the robot's NET motion over it is below the same rates: a robot
                          # turning back and forth (dithering) moves on every 0.2 s window and gets nowhere [s]; 0 off
  exclude_labels: [1]     # steps whose driver label is one of these never count (k_b1 = stop near: stopping is meant)
  # The stall (Episode.metrics() stalled_longest; mbcbf eval's "longest stall"): the longest stretch over which the
  # driver asks to move at every step (the v_des_min / w_des_min above) and the robot stays within stall_radius and
  # stall_heading of the pose where the stretch began. A robot rocking forward and back with a period longer than
  # net_window moves in every window above and counts as blocked in bits only; the stall counts all of it.
  stall_radius: 0.25      # [m]; 0 turns the stall off (stalled_longest 0)
  stall_heading: 0.5      # [rad]

# Driver metrics (mbcbf.sim.driver_metrics; `mbcbf eval` writes driver.md, driver.csv, paired.md and driver.png).
driver_metrics:
  lookahead: 1.0          # lateral/heading deviation: the driver's next this many seconds of u_des, integrated
                          # open loop from the robot's pose, against where the robot got to [s]
  stride: 0.1             # one such window starts every this many seconds [s]
  w_turn: 0.1             # "turns against the driver": both |w_des| and |w| at least this, opposite signs [rad/s]
  min_path: 0.5           # path ratio only when the driver's own path is at least this long [m]
  n_boot: 2000            # bootstrap resamples of the episodes for each interval
  confidence: 0.95        # the intervals' confidence level
  seed: 0                 # seeds the bootstrap (each cell's generator also hashes its family, selector, metric)

# The building families of `mbcbf eval --families corridor,doorway,...` (mbcbf.sim.buildings).
buildings:
  margin: 0.45            # clearance the filter keeps from every wall, box edge and disc (table leg, person) surface:
                          # half the robot's length for the disc-robot filter; a safety margin only with a footprint [m]
