# A plan for launch/collect.launch (plan:=...) driven in a driver style the shipped intention model never trained
# on: the held-out "hesitant" (mbcbf.intention.training.styles.HELD_OUT_STYLE["style-hesitant"]; test_sim_styled_pad
# checks that the two are equal).  Reaction 0.5 s, 0.5 m/s, a 1 s deadman pause about every 5 s (zero command),
# presses 0.5 s before the motion follows.  The legs are config/scripted_joy.yaml's.  Cone at (3, 0).
style: {name: hesitant, delay: 0.5, speed: 0.5, pause_rate: 0.2, pause_length: 1.0, label_lag: -0.5}
legs:
  - {intention: go-to-goal, goal: [6.0, 1.0], duration: 12.0}   # past the cone (k_b0)
  - {intention: stop-near, goal: [4.2, 0.0], duration: 7.0}     # turn back, stop in front of the cone (k_b1)
  - {intention: back-away, goal: [7.0, 0.0], duration: 6.0}     # reverse away, facing it (k_b2)
  - {intention: go-to-goal, goal: [0.0, -1.0], duration: 14.0}  # back past the cone (k_b0)
  - {intention: stop-near, goal: [1.8, 0.0], duration: 7.0}     # (k_b1)
  - {intention: back-away, goal: [-1.0, 0.0], duration: 6.0}    # (k_b2)
