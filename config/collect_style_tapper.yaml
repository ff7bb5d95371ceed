# A plan for launch/collect.launch (plan:=...) driven in a driver style the shipped intention model never trained
# on: the held-out "tapper" (mbcbf.intention.training.styles.HELD_OUT_STYLE["style-tapper"]; test_sim_styled_pad
# checks that the two are equal).  Pulse steering (taps of 1.5 rad/s in 0.5 s cycles), reaction 0.45 s, 0.8 m/s,
# label presses 0.5 s after the motion changed.  The legs are config/collect_plan_mirrored.yaml's.  Cone at (3, 0).
style: {name: tapper, steering: pulse, pulse_period: 0.5, w_pulse: 1.5, delay: 0.45, speed: 0.8, label_lag: 0.5}
legs:
  - {intention: go-to-goal, goal: [6.0, -1.0], duration: 12.0}  # past the cone (k_b0)
  - {intention: stop-near, goal: [4.2, 0.0], duration: 7.0}     # turn back, stop in front of the cone (k_b1)
  - {intention: back-away, goal: [7.0, 0.0], duration: 6.0}     # reverse away, facing it (k_b2)
  - {intention: go-to-goal, goal: [0.0, 1.0], duration: 14.0}   # back past the cone (k_b0)
  - {intention: stop-near, goal: [1.8, 0.0], duration: 7.0}     # (k_b1)
  - {intention: back-away, goal: [-1.0, 0.0], duration: 6.0}    # (k_b2)
