# The driver first heads for a stop in front of the cone (k_b1), then changes its mind at t = 2.5 s
# and passes it on the left to the goal behind (k_b0).
name: change-mind
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 4.0, y: 0.0, radius: 0.6}
goal: [8.0, 0.5]              # [m]
tolerance: 0.3                # [m]
duration: 25.0                # [s]
rate: 50.0                    # [Hz]
driver: {intention: change-mind, first: stop-near, then: pass-left, at: 2.5}   # at: when it changes [s]
