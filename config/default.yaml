# Safety-filter parameters (mbcbf.FilterConfig). Loaded by the filter node and the CLI.
filter:
  v_max: 1.0            # |v| bound [m/s]; the backup controllers drive at this speed
  w_max: 1.5            # |w| bound [rad/s]
  eps: 0.1              # tanh smoothing of the backup controllers (paper's epsilon)
  horizon: 3.0          # T [s]: length of each backup flow
  n_samples: 60         # N_tau: flow constraints at tau_i = i T / N_tau, i = 0..N_tau
  alpha: 1.0            # class-K gain of the flow constraints, alpha(h) = alpha * h [1/s]
  alpha_b: 1.0          # class-K gain of the terminal backup-set constraint [1/s]
  # > 0: the holding backups' rows (stop, sidestep: their flows end standing) let a moving disc's h fall at up to
  # pass_by times the rate at which a person walking past a standing robot at zero clearance makes it fall, where
  # that is more than alpha h: alpha_j(h) = max(alpha h, pass_by |v_j| sqrt(h (h + 2 R)) / (h + R)), only while the
  # person walks toward the row's circle and past every circle of the robot standing at that sample (mbcbf.flow.
  # pass_rate). With alpha h alone a robot standing beside a person's lane -- safe by the terminal set -- has rows
  # it cannot meet standing, and the QP backs it away from a person who would walk past. Not on the paper's three:
  # their flows jump as the nearest obstacle changes, and on them it cost h < 0 (docs/filter.md). 0: alpha h only,
  # the paper's; off in the building profile too: with sensed obstacles it cost h < 0 (config/scene_building.yaml)
  pass_by: 0.0
  # ... and only where the person, walking up to pass_heading radians off the predicted line, still passes every
  # circle: the lateral offset must be >= R + pass_heading L_0, L_0 the walk still to go to the circle from where the
  # person is now (a tracker's velocity is a few degrees off; at 0 the sensed corridor lost 0.42 m, docs/filter.md).
  # Used only with pass_by > 0 [rad]
  pass_heading: 0.0
  # The backup set, k_b0 first (mbcbf.backups.BACKUPS; docs/backups.md). The paper's three come first, in this
  # order: they are the intention model's three outputs. "stop" (k_b3, u = 0, safe for all time while nobody walks
  # into the standing robot) is the backup of confined space: the model never asks for it; the filter uses it only
  # when no evasive backup can (fallback order), and the anti-blocking law when the others block the driver.
  # [turn_away, straight_away, turn_toward_reverse] runs the paper's three alone.
  backups: [turn_away, straight_away, turn_toward_reverse, stop]
  # true: a holding backup (stop) is used only where no evasive backup's C_E holds x with a solvable QP -- as the
  # fallback, in least intervention, and as the active backup -- so that in the open field the filter does what the
  # paper's three do. false: stop is one more backup (least intervention then takes it wherever its plain CBF-QP
  # changes u_des least: in the corridors of issue 18 that drives the robot on, in the open field it departs from
  # the paper's three wherever stop's constraints are looser). docs/backups.md has the measurements.
  holding_last: true
  # x in no backup's C_E (a person the prediction missed, a track that grew, the robot pushed): solve every
  # backup's BCBF-QP anyway -- outside C_E its rows still ask every h along the flow (and h_b) to climb back at
  # rate alpha |h|, the CBF condition's pull toward the set -- and use the solved one with least intervention
  # (Fallback.RECOVER, the qp_status prefix recover). Not when an obstacle contains the robot, nor when no such QP
  # solves: then the best flow's backup input (best_flow). false: best_flow always (as before 2026-12-24). docs/filter.md
  recovery: true
  # The evasive backups' terminal set. "own": the paper's h_b (k_b0: moving away from the nearest obstacle, ...),
  # which says nothing beyond T -- reversing down a corridor ahead of a person is "safe" for 3 s and then meets
  # the dead end. "stop": k_b3's h_3 (standing still is safe for all time against people at constant velocity), so
  # each evasive maneuver counts only if it ends where the robot can stand; stricter, for buildings (docs/backups.md).
  terminal: own
  # k_b4 "sidestep" (mbcbf.backups.sidestep; only when `backups` lists it): step out of the lane of a person walking
  # toward the robot, diagonally, turn back parallel and stand -- "k_b4 for T, then stop" (its set is k_b3's h_3).
  sidestep:
    speed: 1.0          # v_s / v_max: how fast it steps aside (at 0.5 a person walking at 0.57 m/s caught its
                        # front end in the corridor family; docs/buildings.md, the corridor in session 9)
    angle: 30.0         # beta: the diagonal's angle off the lane [deg] (not across: the robot is long)
    target: 0.03        # h_t: the standing clearance h_3 it steps aside to [m]
    flatten: 0.2        # delta: the diagonal flattens (the heading turns back parallel) over this much of h_3
                        # below the target [m]
    eps_h: 0.05         # its speed falls to 0 over a few of these beyond the target [m]
    eps_c: 0.1          # tanh smoothing of its forward/backward choice
    bias: 0.05          # that choice ("away") leans this much toward backing out (and the tie at parallel is broken)
    # ahead: it steps aside driving forward, so the robot leaves the person's lane early and stands beside it (the
    # corridor family at n = 30: 90 % of goals reached); away: backward, away from an approaching person along
    # their walk -- it outruns the person, so the filter held the robot in their lane, reversing ahead of them
    # for up to 9 s (50 % reached). docs/buildings.md, the corridor in session 10.
    direction: ahead
  membership_tol: 1.0e-4  # x counts as in C_E when min h >= -tol and h_b >= -tol [m]
  # Fallback 3 (x in a C_E, no QP solved: that backup's own input k_b(x), safe in continuous time). The command is
  # held for one control period, so each candidate's k_b(x) is checked held for this long [s] (50 Hz odometry) and
  # used only if every h stays >= -membership_tol at the hold's middle and end: evasive candidates first, then stop
  # (u = 0, exact when held); none passing: the one whose held step ends highest. Lab 11 of the building family
  # ended 0.6 mm inside a margin after one held full-speed k_b1 step without it. 0: no check. docs/filter.md
  hold_check: 0.02
  # With hold_reversal, a candidate whose own input at the held step's end drives the other way (its speed changes
  # sign) is passed over too: a straight-away backup wedged between two obstacles (the nearest alternating ahead and
  # behind) otherwise shakes the robot +-1 m/s every step (lab 20 of seed 0, 12 s). Off here (the intention model's
  # training episodes were simulated without it), on in the building profile (config/scene_building.yaml)
  hold_reversal: false
  # With hold_reversal, fallback 5 (best_flow: x in no C_E) passes over a backup whose input reverses within its held
  # step as well, for the next best flow whose keys (its depth into obstacles, its min h) are each within this of
  # the best's [m]. Cornered in a person's lane (sensed corridor), k_b1's input flipped +0.1 / -1.0 m/s every step
  # as the nearest obstacle flipped between the person ahead and the closed end behind: sensed corridor (n = 10) 2
  # -> 1 of 10 episodes below h = 0, min h -0.206 -> -0.098 m (docs/filter.md)
  reversal_tol: 0.05
  # Fallback 5 (best_flow: x in no C_E) ranks the candidate flows by their depth into obstacles, then (with
  # best_flow_terminal) by their terminal set's violation min(0, h_b(phi_T)), then by their min h: of two flows that
  # stay clear, the one that ends where its backup set holds wins; false: the terminal set is not read.
  best_flow_terminal: false
  # ... and with best_flow_away, k_b4 (sidestep, when `backups` lists it) is flowed a second time with direction
  # "away" (forward or backward, whichever leaves an approaching person behind) as one more candidate of fallback 5
  # only: cornered in a person's lane, its input backs out of the lane where k_b1's backs down it (docs/filter.md).
  best_flow_away: false
  # > 0: a step of fallback 5 while no dwell runs starts one: for this long [s] the supervisor takes fallback 5 where
  # a step would take rule 4 (recover, x in no C_E); cornered in a person's lane the two alternate step by step, rule
  # 4's stop QP turning the heading straight back from best_flow's k_b4 "away" turn; 0: off (docs/filter.md)
  best_flow_dwell: 0.0
  # > 0: once fallback 3 applied a holding backup's own input (stop, sidestep: x in its C_E, no QP solvable), the
  # supervisor keeps applying that backup's input for this long [s], while x stays in its C_E and the input passes
  # the held checks above (qp_status "backup_input: kept_on"; the QP is not tried meanwhile). Without it the
  # corridor's k_b4 alternates a QP step backing the robot off and a full-speed k_b4(x) step forward: 796 such
  # reversals in 20 of 90 building episodes (seed 0; 183 in 22 with 0.3). Not for the evasive backups (following
  # their full-speed maneuvers lost a room goal). Off here and in the building profile: at 0.3 it
  # gained corridor goals with YAML obstacles but cost one more sensed corridor episode its h >= 0 (docs/filter.md)
  follow_backup: 0.0
  # The robot's footprint (mbcbf.footprint): circles [offset along the heading from the odometry's base_link [m],
  # radius [m]]; h = min over circles k and obstacles j of dist(circle centre, obstacle) - R_j - r_k.
  # [[0.0, 0.0]] is the point robot: every obstacle's radius (and a wall's margin) then carries the robot's size
  # too, as the paper's scenarios do (the traffic cone: 0.15 m + 0.45 m, half the GVR-Bot's length). The GVR-Bot's
  # own footprint (PackBot 510 hull, 0.89 m x 0.52 m, flippers stowed, covered exactly by three circles:
  # mbcbf.footprint.GVR_BOT) is [[-0.2967, 0.2993], [0.0, 0.2993], [0.2967, 0.2993]]; with it, radii and margins
  # mean the obstacle's own size plus a safety margin only.
  footprint: [[0.0, 0.0]]
  # With two or more circles the filter adds a row at x for every (circle, obstacle) pair besides the obstacle's
  # nearest circle (mbcbf.flow.circle_rows): circle k may close on obstacle j no faster than it would reach the
  # nearest circle's h in `circle_lead` seconds (plus the CBF's alpha h). Without it a circle nearly as near could
  # overtake the nearest one within a control step (a stool between two circles as the robot turns: -4 mm).
  # Smaller is stricter; unused by the point robot [s]
  circle_lead: 0.05
  osqp_eps: 1.0e-3      # OSQP eps_abs = eps_rel: enough to find the active set, then polished exactly
  osqp_eps_refine: 1.0e-7  # OSQP tolerance of the re-solve when the exact polish cannot certify
  osqp_max_iter: 4000   # OSQP iteration cap per solve
  # QP objective (u - u_des)^T W (u - u_des), W = diag(w_v, w_w). [1.0, 1.0] is the paper's W = I. The default
  # makes turning 50x cheaper than braking, so that the filter steers a driver round an obstacle before it slows
  # them down; the constraints (hence safety) do not depend on W. See docs/never-block.md.
  input_weight: [1.0, 0.02]
  # W while no moving obstacle's edge is within static_weight_radius [m] of the robot's centre ([]: off, input_weight
  # always; not null, which the ROS parameter server cannot hold). Beside furniture input_weight's cheap turn
  # rotates a long robot against the driver's own turn (building lab 20: into a corner). Measured in the building profile at [1.0, 0.1] (docs/buildings.md, "Session 22"): YAML
  # labs and rooms +8 goals of 270, h >= 0 everywhere, sensed labs' long stands gone, but a sensed corridor seed
  # went to -0.57 m (a walker published standing is "no moving obstacle"), so it is off everywhere.
  static_weight: []
  static_weight_radius: 3.0
  # > 0: where the stop backup's QP would turn the robot against a target turn of at least this [rad/s]
  # (input_weight's cheap turn: a long robot rotated into a corner rather than brake, building lab 20), it is solved
  # again with the row "turn the target's way or not at all", used when that solves; every BCBF row still holds (a
  # smaller feasible set; the never-block law's back-off is exempt). 0: off, here and in the building profile: YAML
  # lab goals gained, but a sensed corridor episode went 0.21 m into its margin (docs/buildings.md, "Session 25").
  keep_turn: 0.0
  # What a request (the intention model's, a label button's) may cost the driver (mbcbf.supervisor): > 0, every
  # backup's QP is solved and the requested backup is used while its objective exceeds the smallest by at most
  # this [same units as the objective: (m/s)^2]; beyond it the step is least intervention's. 0: the request is
  # always tried first (the paper's switching).  docs/filter.md, "Request tolerance".
  request_tolerance: 0.0
  # Never block the driver (mbcbf.unblock.NeverBlock, run by mbcbf.Supervisor after each BCBF step; docs/never-block.md):
  # when the safe input of the backup in use makes less than `progress` of the driver's progress toward the
  # intermediate goal x_g (u_des held for `horizon`), switch to the backup whose C_E holds x and whose QP input makes
  # the most progress, if it makes `margin` more; keep it `hold` seconds. Switches only into a C_E that holds x, like
  # every switch; the assist only moves a QP's target and objective, never its constraints.
  unblock:
    enabled: true       # false: the requested backup only (the paper's plain switching)
    horizon: 1.0        # T_g [s]: x_g = the pose reached holding u_des this long. The one x_g horizon: the
                        # intention features (a model trained with another is refused) and the markers read it
    v_min: 0.3          # the law acts while the driver asks |v_des| >= this [m/s] ...
    w_min: 0.5          # ... or |w_des| >= this [rad/s]
    heading_scale: 0.5  # |v_des| < v_min: progress in |dp| + scale * |dtheta| [m/rad]
    progress: 0.5       # a backup blocks when its input makes less than this share of the driver's progress
    margin: 0.2         # switch only to a backup whose progress share is larger by at least this
    hold: 1.0           # keep the backup the law chose this long against other requests (no chatter) [s]
    nudge: 0.0          # a driver turning in place (|v_des| < v_min) who is refused the turn -- a long body beside
                        # furniture swings a corner into it -- is offered the turn with this speed forward or
                        # backward, whichever keeps more of the turn rate, if `margin` more of it [m/s]; 0 off.
                        # Opt-in: 0.3 rocked the building demo forward and back (docs/never-block.md)
    # switch_turns and backoff serve a long footprint beside furniture: on in the building profile
    # (config/scene_building.yaml), off here, where the intention model's training data were simulated without
    # them (on, 7 of its episodes come out otherwise: a retrain; the 13 open-field families: 25 of 26 rows the same)
    switch_turns: false # no backup makes `margin` more progress toward x_g: compare them again with the heading
                        # counted (heading_scale), so a backup that turns the robot as asked beats one that holds it
                        # still (lab scenario 26: the stop turned 1.5 rad/s where the backup in use gave 0)
    backoff:            # a driver turning in place refused the turn (a long body beside furniture): back off
                        # straight, away from the nearest obstacle, turning what the rows allow; then the turn again
      speed: 0.0        # [m/s]; 0 off (the building profile: 0.3)
      after: 1.0        # starts when over this long the robot turned (net) less than `progress` of the turn asked [s]
      time: 1.0         # lasts at most this long, while the driver still turns in place the same way [s]
      v_des_max: 0.1    # only for a driver asking |v_des| below this (turning in place): a driver creeping forward
                        # while turning was backed off against their push and then stood 10 s (lab scenario 23) [m/s]
      creep_max: 0.0    # ... or creeping below this, if over `after` the creep was refused too (net less than
                        # `progress` of the distance asked): the nose at a stool, full lock (YAML lab 9 rocked 18 s);
                        # 0 off (the building profile: 0.3) [m/s]
    assist:             # no backup helps and the driver heads into the nearest obstacle: steer round it
      gain: 2.5         # turn rate per rad of heading error [1/s]; 0 off. The way round is the one the robot
                        # already heads (kept while the assist is on)
      outward: 0.1      # the assist's direction: plus this much of the obstacle's outward normal
      clearance: 0.05   # the assist's path keeps this far off the edge: a standing obstacle seen from outside this
                        # ring is passed on the line that touches it; within it the direction turns outward from the
                        # edge's tangent (45 deg at the edge), so h keeps a margin [m]
      hold: 1.0         # once on, the assist stays on (same side round) while the driver still heads into the
                        # obstacle, until this long after its last step, blocked or not [s]
      weight: [1.0, 1.0]  # the assist's QP objective diag(w_v, w_w): unlike input_weight it keeps the assist's
                          # turn rather than trade it for a little speed
      min_speed: 0.0    # the assist steers only a driver asking |v_des| >= this [m/s]; 0: at any speed. 0.1 frees
                        # a driver turning in place whom the assist held still beside a wall (room family,
                        # scenario 8: 12 s), but alone it blocked others longer (room: 4.3 -> 6.4 % blocked):
                        # docs/never-block.md; opt-in, with unblock.nudge
      min_progress: 0.0 # the assist is taken only if its input makes more than this share of the progress toward
                        # its own target (heading counted); 0 off (the building profile: 0.1). A turn the rows
                        # refuse left the assist's input standing, on again every step: 18 s still (docs/never-block.md)
      through_gap: 0.0  # > 0: no assist for a driver whose line passes the nearest obstacle and, on the line's
                        # other side, another within this of contact -- aiming through a gap: between two door posts
                        # the assist steered round the nearer into the other (mbcbf.unblock.through_gap) [m]; 0 off
                        # (the building profile: 0.5)
      follow:           # a driver who keeps undoing the assist -- turns hard in place against its turn -- picked the
                        # other way round: the assist takes the driver's (docs/never-block.md, "Following the driver")
        undos: 0        # this many undos within `window` start it; 0 off (the building profile: 2). Off here: the
                        # intention model's training episodes were simulated without it
        window: 5.0     # [s]
        time: 10.0      # then, for this long, an assist that starts while the driver turns hard goes round their way [s]
        turn: 0.75      # a hard turn: |w_des| >= this [rad/s]
        crawl: 0.1      # an undo is a hard turn at |v_des| below this, against the assist's turn of the step before [m/s]
