# Perception: the robot's sensors -> tracked discs (moving or still) and wall segments for the filter (issues 12, 19).
# Loaded at the root namespace by launch/robot.launch (obstacles:=sensed) and launch/sim.launch: each
# top-level key is a node's name. The core reads the same sections (mbcbf.perception.load_config).

obstacle_tracker:             # nodes/obstacle_tracker (mbcbf.ros.perception.TrackerNodeConfig)
  frame_id: global            # the filter's frame: obstacles are published in it (tf2 from each sensor frame)
  base_frame: base_link       # the robot's base: the height band is applied in it
  rate: 30.0                  # tracker frames per second: each uses the messages that came since the last [Hz]
  sensor_timeout: 0.5         # a sensor whose newest usable message is older than this is stale: warned by
                              # name, and nothing is published until it is fresh again (the filter stops) [s]
  tf_timeout: 0.05            # wait at most this long for a transform at a message's stamp [s]
  cloud_topics: [cam_front/depth/points, cam_left/depth/points, cam_right/depth/points]  # PointCloud2 (set by the launch args)
  scan_topics: []             # sensor_msgs/LaserScan topics, each with its own frame and tf (e.g. [front_scan, rear_scan])
  markers: true               # publish the tracks (velocity arrows, uncertainty) and segments on ~markers for rviz
  static_obstacles: []        # merged into every published array, in frame_id (same form as robot.yaml)
  segmenter:                  # depth clouds: mbcbf.perception.segment.SegmenterConfig
    z_min: 0.05               # height band in base_frame: lower edge [m] (removes the ground)
    z_max: 1.8                # upper edge [m] (removes overhead points the robot passes under)
    range_max: 6.0            # points farther than this from their sensor are dropped [m]
    stride: 8                 # organized clouds: every 8th row and column (640 x 480 -> 80 x 60 per camera)
    voxel: 0.05               # xy grid cell [m]: one point per cell for clustering
    cluster_tolerance: 0.15   # cells closer than this are one obstacle [m]
    min_points: 4             # clusters with fewer cells are noise
    min_radius: 0.05          # fitted radii outside [min_radius, max_radius] -> enclosing circle [m]
    max_radius: 0.6           # a cluster whose circle would be larger is a wall: published as segments [m]
    edge_columns: 1           # a cluster with a point in the outermost 1 column on either side of the subsampled
                              # image is cut by the camera's field of view (it slides as the camera moves): it
                              # cannot start a track moving (0: no edge)
    edge_rows: 0              # ... likewise the outermost rows at the top and bottom (0: off; they cut a person's
                              # height, not the outline the tracker follows)
    hidden_end_angle: 0.1     # a disc's cluster is hidden (occluded: its motion is no evidence) when, within this
                              # bearing beyond one of its ends (about the base), a point lies nearer than that end
    hidden_end_gap: 0.3       # by more than this: a side wall's far pieces between the columns [rad, m] (0: off)
    round_discs: false        # true: a cluster is a disc only when its circle's centre lies beyond its points by a
                              # quarter of its radius (a round body: a person, a post); an inner corner (a door's
                              # frame: its circle's centre is in front of it) or a flat wall piece is segments
                              # (config/scene_building.yaml sets it; off here: not measured on the real bags)
    bearing_step: 0.0         # > 0: a cluster split into segments keeps only its nearest point per bearing bin of
                              # this width, as a laser's one return per beam (several rows per column zigzag
                              # across a far wall: one short segment per zigzag) [rad]; 0: every point (off here,
                              # as round_discs)
    join_overlap: false       # true: clusters whose circles contain each other's centres are one body, one disc (a
                              # person in the 0.28 m blind strip between the front and a side camera's views is two
                              # arcs: two tracks, neither moving); off here as round_discs (config/scene_building.yaml)
    flat_chords: false        # true (with round_discs): a cluster that is no round body but too thin in bearing for
                              # segments (a far wall piece at a grazing angle: one bearing_step bin) is the segment
                              # along its points, not its enclosing disc on the wall; off here as round_discs
    min_sagitta: 0.0          # > 0: a circle fit whose arc over its cluster bulges less than this is no fit (a flat
                              # face: the enclosing circle, then with round_discs a segment) [m]; 0.005 in the
                              # building profile (config/scene_building.yaml: a door post's ghost disc)
  scan:                       # laser scans (ordered beams): mbcbf.perception.scan.ScanConfig; names as obstacle_detector
    range_max: 8.0            # returns farther than this are dropped (also the laser's own range_max) [m]
    min_group_points: 3       # groups of fewer consecutive returns are noise
    max_group_distance: 0.1   # neighbouring returns closer than this ...
    distance_proportion: 2.5  # ... + this x the beam spacing at their range (r x increment) are one group
    max_split_distance: 0.05  # a return farther than this from its piece's chord splits the piece (walls -> segments) [m]
    max_merge_separation: 0.2 # consecutive segments with a gap below this ...
    max_merge_spread: 0.05    # ... whose joint line leaves every return within this are merged [m]
    max_object_size: 0.8      # a group of at most this diameter is an object (disc); larger ones are segments [m]
    max_circle_radius: 0.4    # largest radius accepted from a circle fit (legs, poles); else a box [m]
    min_radius: 0.05          # smallest object radius reported [m]
    segment_margin: 0.45      # clearance kept from a published segment (the robot's half length, as robot_buffer) [m]
    free_margin: 0.3          # a coasting track is dropped when a beam returns this far beyond it [m]
  static_map:                 # local map of static structure (fixed frame): mbcbf.perception.staticmap.StaticMapConfig
    cell: 0.1                 # [m]
    static_age: 0.8           # a cell occupied this long is static structure [s]
    forget: 2.5               # a cell not hit for this long is free again [s]
    clouds: false             # true: the depth cameras' clusters use the map as the laser's do (a wall piece that
                              # slides with the camera's view stays on the wall's cells: still; false movers in the
                              # sensed corridor 37 -> 2 %), but a person crossing at 0.3 m/s then becomes static
                              # structure (rostest perception_sensed: tracked moving in 7-21 arrays, > 60 needed):
                              # off until the map tells a slow walker from a wall (docs/buildings.md)
    segment_hold: 0.0         # > 0: a camera wall segment's pieces (0.2 m) out of view are published this long after
                              # the frame that saw them -- the blind wedges beside the front corners, behind the
                              # robot (mbcbf.perception.segment_hold) [s]; 0: each frame's own segments only
    hold_tolerance: 0.1       # a held piece is seen again (dropped: the frame's own segments describe it) when a
                              # band point lies within this of its middle [m]
  tracker:                    # mbcbf.perception.tracker.TrackerConfig
    meas_std: 0.03            # std of a detected centre [m]
    accel_std: 0.5            # white-acceleration std of the constant-velocity model [m/s^2]
    init_vel_std: 1.0         # velocity std of a new track [m/s]
    gate: 9.21                # chi-square gate on the squared Mahalanobis distance (2 dof, 99 %)
    gate_distance: 0.0        # detections this close to a track are gated in whatever the covariance [m]
    max_jump: 0.6             # detections farther than this from a track never are [m]
    min_hits: 2               # detections before a track is published
    tentative_time: 0.15      # a track not yet published is dropped when not seen for this long [s]
    lost_time: 0.5            # a published track not seen for this long is dropped; until then it coasts
                              # (and is dropped at once when a laser sees through it) [s]
    blind_radius: 1.0         # ... except beside the robot (camera clouds only): a published track last seen
                              # within this of the base is kept, still where last seen: a person who walks up to
                              # the robot leaves the cameras' view (nearer than range_min, or the rear wedge)
                              # while still there (0: off; on since 2026-12-24: the live camera + laser rostest
                              # tracks the crossing person as well with it as without, docs/perception.md) [m]
    blind_time: 3.0           # ... for at most this long after its last detection [s]
    radius_smoothing: 0.2     # weight of a new detection's radius in the track's average radius
    robot_buffer: 0.45        # added to every radius: half the robot's length, as in the YAML obstacles [m]
    k_sigma: 2.0              # + k_sigma x the worst-axis position std of the track ...
    max_margin: 0.3           # ... capped at this [m]
    max_object_radius: 0.6    # the track's own radius is capped at this: no disc is published larger than
                              # max_object_radius + robot_buffer + max_margin [m]
    max_speed: 2.0            # published velocities are clipped to this [m/s]
    motion_model: cv          # cv: each track is one constant-velocity Kalman filter; imm: an IMM of a still and a
                              # constant-velocity model (mbcbf.perception.imm) whose CV mode probability decides
                              # moving (fewer still movers, but it did not meet the datmo velocity target and
                              # publishes walking legs moving less often: docs/perception-real.md)
    still_std: 0.05           # imm: random-walk std of a standing object's centre [m/sqrt(s)]
    switch_rate: 1.0          # imm: rate of switching between standing and moving [1/s]
    moving_probability: 0.5   # imm: evidence of motion = constant-velocity mode probability above this (0.5: the more likely mode)
    moving_speed: 0.15        # a track is published moving (with its velocity) when faster than this ...
    moving_gate: 4.0          # ... with evidence of motion (cv: a significant velocity, v^T P_v^-1 v above this) ...
    moving_hits: 5            # ... seen this often ...
    moving_window: 1.0        # cv: evidence of motion also from the last this long of its detected centres: their
                              # least-squares velocity significant against meas_std (moving_gate); the filter's own
                              # P_v settles at sigma_v ~0.18 m/s, so a walker below ~0.37 m/s was never published
                              # moving (a person at 0.33 m/s walked into the standing robot in the sensed corridor,
                              # 2026-12-25; docs/perception.md) [s]; 0: off
    dynamic_threshold: 0.5    # ... and its returns mostly off static structure (average fraction above this)
    dynamic_smoothing: 0.3    # weight of a new detection in that average
    release_distance: 0.15    # a track moving significantly this far from where it stood (along its velocity)
                              # is no longer held still by the static cells its own returns made [m]
    ego_match: 0.25           # a flat face that moves as the sensor's view slides along it (within this) is
                              # a wall, not a mover [m/s] ...
    flat_width: 0.1           # ... flat: at most this deep [m] ...
    normal_incidence: 0.25    # ... seen at normal incidence: |cos(ray, face)| below this
    induced_min_range: 1.5    # ... farther than this (a near wall returns at any incidence: it is a segment) [m]
    prove_frames: 8           # frames of motion unexplained by the sensor's that make a track a proven mover
    box_memory: 40            # box extents remembered per track (detections); the remembered box never shrinks
    depth_prior: 0.5          # a box whose depth was never seen is taken this fraction of its length deep
    hold_still: false         # true: a still track (not published moving) that misses frames is published where it
                              # was last seen, not predicted with its velocity, which is no evidence of motion (a
                              # chair whose faces changed as the robot turned coasted 0.3-0.5 m toward it in the
                              # building demo); off here: not measured on the real bags (config/scene_building.yaml)
    blind_walk: true          # a moving track kept beside the robot (blind_radius) is published twice: standing where
                              # it was last seen and walking on from there with its velocity -- held standing only, a
                              # person walking past the robot's side out of the cameras' view walked into it (sensed
                              # room 2 of seed 2: h -0.27 m; docs/perception.md); false: standing only
    held_jump: 0.3            # a track published where it was last seen (beside the robot, or still with hold_still)
                              # that missed frames takes only a detection within this of that place: its covariance
                              # grew unseen, it took a stool's detection 0.47 m off and the person standing there
                              # was erased (sensed lab 11, 2026-12-25) [m]; 0: off (max_jump and the gate only)

static_obstacles:             # nodes/static_obstacles: publishes the YAML obstacles when nothing is sensed
  rate: 5.0                   # [Hz]
  frame_id: global
  # the obstacles themselves: ~obstacles, set by the launch file from safety_filter/static_obstacles

sim_sensors:                  # nodes/sim_sensors: simulated cameras and laser on the simulated robot
  rate: 30.0                  # frames per second of the cameras [Hz] (RealSense D457 depth: 30 Hz)
  scan_rate: 10.0             # laser scans per second [Hz]; used only when laser is set
  base_frame: base_link
  seed: 0                     # noise and dropout seed
  camera_defaults:            # every camera: mbcbf.sim.sensors.CameraConfig (a camera's own keys override)
    width: 160                # simulated pixels (a RealSense decimation of 4 from 640 x 480; stride 2 below)
    height: 120
    hfov: 87.0                # [deg]
    vfov: 58.0                # [deg]
    range_min: 0.3            # [m]
    range_max: 6.0            # [m]
    noise: 0.005              # range noise std [m] ...
    noise_quadratic: 0.002    # ... + this x range^2 [1/m] (stereo depth error)
    dropout: 0.05             # fraction of lost returns
  cameras:                    # mount in base_frame (x, y, z [m], yaw [deg]); frame <name>_depth_optical_frame
    - {name: cam_front, x: 0.2, y: 0.0, z: 0.3, yaw: 0.0}
    - {name: cam_left, x: 0.0104, y: 0.1997, z: 0.3, yaw: 87.0}
    - {name: cam_right, x: 0.0104, y: -0.1997, z: 0.3, yaw: -87.0}
  laser: {}                   # none; e.g. {name: laser, z: 0.25, beams: 720, fov: 360.0, noise: 0.01, dropout: 0.02}
  scene:                      # true cylinders (no buffer) in the odometry frame at t = 0 (node start) [m, m/s]
    - {x: 3.0, y: 0.0, radius: 0.15, height: 0.7}            # the traffic cone
    - {x: 6.5, y: 1.8, vx: 0.0, vy: -0.3, radius: 0.25, height: 1.7}   # a person walking across at 0.3 m/s
