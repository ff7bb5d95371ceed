# A plan for launch/collect.launch (plan:=...): config/scripted_joy.yaml's legs mirrored in y (y -> -y).
# Each leg: an mbcbf.sim.drivers intention, its goal [x, y] (m) and how long it lasts (s); the legs loop.
# The label of a leg is its intention's backup (go-to-goal k_b0, stop-near k_b1, back-away k_b2). Cone at (3, 0).
legs:
  - {intention: go-to-goal, goal: [6.0, -1.0], duration: 12.0}  # past the cone (k_b0)
  - {intention: stop-near, goal: [4.2, 0.0], duration: 7.0}     # turn back, stop in front of the cone (k_b1)
  - {intention: back-away, goal: [7.0, 0.0], duration: 6.0}     # reverse away, facing it (k_b2)
  - {intention: go-to-goal, goal: [0.0, 1.0], duration: 14.0}   # back past the cone (k_b0)
  - {intention: stop-near, goal: [1.8, 0.0], duration: 7.0}     # (k_b1)
  - {intention: back-away, goal: [-1.0, 0.0], duration: 6.0}    # (k_b2)
