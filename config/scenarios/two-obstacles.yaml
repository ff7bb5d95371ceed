# A slalom: pass the first cone on one side and the second on the other; the driver wants k_b0.
name: two-obstacles
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 3.5, y: 0.3, radius: 0.6}
  - {x: 7.0, y: -0.4, radius: 0.6}
goal: [10.5, 0.0]             # [m]
tolerance: 0.3                # [m]
duration: 30.0                # [s]
rate: 50.0                    # [Hz]
driver: {intention: go-around}
