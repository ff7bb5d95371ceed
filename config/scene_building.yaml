# The building scene of `make demo SCENE=building` (launch/sim.launch scene:=building), loaded at the root
# namespace after config/robot.yaml and config/perception.yaml: each top-level key is a node's name.
# The building itself (corridor, 0.9 m door, room with a table and chairs) is config/maps/building.yaml.

# Indoors the filter knows the GVR-Bot's own footprint, so every radius and wall margin below is the obstacle's
# size plus a 5 cm safety margin (not + 0.45 m, half the robot's length, as the point robot of the open field
# needs): a 0.9 m door leaves 0.9 - 0.52 - 2 x 0.05 = 0.28 m of play, where the point robot had none.
safety_filter:
  static_obstacles: []        # no traffic cone: every obstacle comes from static_obstacles (yaml) or the tracker (sensed)
  filter:
    footprint: [[-0.2967, 0.2993], [0.0, 0.2993], [0.2967, 0.2993]]  # mbcbf.footprint.GVR_BOT (0.89 x 0.52 m hull)
    # the building profile (docs/buildings.md): k_b4 sidestep beside the paper's three and the stop, and every
    # evasive maneuver's terminal set "then stand safely" (h_3); better in every building family at n = 30 and
    # identical on the 13 open-field families at n = 20 (it is not the open-field default: config/default.yaml)
    backups: [turn_away, straight_away, turn_toward_reverse, stop, sidestep]
    terminal: stop
    # keep_turn (the stop QP's answer that turns against the driver's turn re-solved with "that way or not at all")
    # stays off here: at 0.3 rad/s YAML lab +2 goals of 270 on seeds 0-2, nothing lost elsewhere, but with sensed
    # obstacles corridor 6 of seed 1 went from -0.044 to -0.212 m and corridor 12 was lost (docs/buildings.md,
    # "Session 25")
    keep_turn: 0.0
    hold_reversal: true       # fallbacks 3 and 5 pass over a backup input that reverses within its held step (no shaking)
    # pass_by (a person may walk past the standing robot: the holders' rows allow their pass's rate of h) stays off
    # here: on, it gained 1-3 corridor goals a seed with YAML obstacles, but with sensed obstacles a corridor episode
    # that keeps h >= 0 without it went below (corridor 4 to -0.42 m at pass_heading 0, corridor 7 to -0.45 m at
    # 0.05 and 0.1; docs/filter.md)
    pass_by: 0.0
    # follow_backup (fallback 3's stop / sidestep input kept on for a while: no QP / k_b4 shaking) stays off here
    # too, for the same reason: at 0.3 s corridor reach 90/97/83 -> 93/100/83 % and blocked under 5 % on seeds 0-2,
    # but sensed corridors 1 and 7 went below h = 0 (n = 10; docs/filter.md); both re-measured on 2026-12-25 with
    # best_flow's reversal check: still 3 of 10 sensed corridor episodes below h = 0 each (1 without)
    follow_backup: 0.0
    # fallback 5 (x in no C_E) ranks the flows by their terminal set after their depth into obstacles, and flows
    # k_b4 "away" too, whose input backs out of a person's lane where k_b1's backs down it. Sensed corridor (n = 20):
    # 7 -> 3 of 20 episodes below h = 0 (lab: one goal traded for another); YAML seeds 0-2 unchanged (docs/filter.md).
    # The terminal set counts the obstacles that contain x too: a camera's disc round a crate held the robot standing
    # inside it for 15 s (sensed lab n = 20: 70 -> 75 % reached, longest blocked 15.1 -> 1.5 s; docs/buildings.md)
    best_flow_terminal: true
    best_flow_away: true
    # ... and keeps to fallback 5 for 0.3 s once it began (rule 4's stop QP undid its turn every other step): sensed
    # corridor (n = 20) 3 -> 1 of 20 below h = 0, min h -0.346 -> -0.008 m (docs/filter.md)
    best_flow_dwell: 0.3
    unblock:                  # a long body beside furniture (docs/never-block.md, "Counting the turn, and backing off")
      switch_turns: true      # nothing moves the robot: the backup that turns it as asked beats one that holds it
      backoff: {speed: 0.3, creep_max: 0.3}  # a refused turn in place, or a refused creep at full lock: back off
      assist:
        through_gap: 0.5      # no assist for a driver aiming between two obstacles (a door's posts): it steered round
                              # one post into the wall by the other (sensed doorway-narrow 6: stood 18 s facing it)
        follow: {undos: 2}    # a driver who undid the assist twice in 5 s gets their own way round it for 10 s
        min_progress: 0.1     # an assist whose input stands still (its turn refused) is not taken: with the QP
                              # polish's distinct rows, YAML corridor 90/97/83 -> 100/100/100 % on seeds 0-2, lab
                              # 87/83/87 -> 83/80/87 %; sensed h unchanged since the cameras' seam fix
                              # (docs/never-block.md, "The steering assist")

static_obstacles:             # nodes/static_obstacles (obstacles:=yaml)
  obstacles_from: ""          # not the cone of robot.yaml
  margin: 0.05                # clearance kept from the map's walls, box edges and discs (overrides the map's) [m]
  obstacles:                  # two people standing in the room; radius = 0.25 m person + 0.05 m margin [m]
    - {x: 12.6, y: -1.0, radius: 0.3}
    - {x: 11.4, y: 2.1, radius: 0.3}

obstacle_tracker:             # obstacles:=sensed: the same 5 cm margins on what the sensors see
  segmenter:
    max_radius: 0.4           # a camera cluster wider than 0.8 m is a wall: segments, as the laser's max_object_size;
                              # at 0.6 a side camera's 1 m piece of the corridor wall became a disc of radius 0.63
                              # centred on the wall (0.6 m into a 1.6 m corridor): blocked 86 % (docs/buildings.md)
    round_discs: true         # the door's frame seen from the corridor (an inner corner) fitted discs of radius
                              # 0.5-0.6 centred in the doorway: segments instead (mbcbf.perception.cloud_cuts)
    bearing_step: 0.02        # one point per bearing bin (about one column of the 80 per camera) before the split:
                              # the far walls' zigzag segments (median 84 per array) made the filter step 15 ms
    join_overlap: true        # a person in the blind strip between the front and a side camera's views (+-43.5 deg,
                              # 0.28 m wide) was two arcs, two tracks; the moving one was lost and the other, cut by
                              # the views' edges, was never made moving: a person walking at the robot was published
                              # standing for 2.8 s (sensed corridor 10, seed 1: h -0.39 m). One body, one disc
    flat_chords: true         # a far wall's piece too thin in bearing for a segment (one bearing_step bin) is the
                              # segment along its points, not its enclosing disc (r up to 0.22 m) on the wall: about
                              # 5 such discs a frame on each corridor wall narrowed it by 0.2-0.3 m (docs/buildings.md)
    min_sagitta: 0.005        # a circle fit whose arc over its cluster bulges less than 5 mm is no fit (a flat face:
                              # the enclosing circle, then a segment): a door post's 5 cm end on a view's edge was
                              # fitted r 0.22 m centred 0.21 m behind the wall, and its held track reached 0.37 m into
                              # the doorway (sensed building demo, h -0.23 m; docs/buildings.md "Session 23")
  static_map:
    segment_hold: 2.0         # wall pieces out of the cameras' view stay 2 s: leaving the room the door post fell
                              # into the blind wedge by the front corner and the footprint entered its margin (4 cm)
  scan:
    segment_margin: 0.05
  tracker:
    robot_buffer: 0.05
    hold_still: true          # a still track out of view stays where it was seen (a chair's and a door post's discs
                              # coasted toward the robot, r growing: the filter read h -0.3..-0.45 m, 2026-12-24)
  # no map: the tracker has none, so with obstacles:=sensed the filter knows only what the three cameras see
  # (as mbcbf.perception.sensed_eval --no-map); the map reaches only sim_sensors, which ray-casts it

sim_sensors:                  # nodes/sim_sensors (obstacles:=sensed): the same people as cylinders, the map as panels
  scene:
    - {x: 12.6, y: -1.0, radius: 0.25, height: 1.7}
    - {x: 11.4, y: 2.1, radius: 0.25, height: 1.7}
