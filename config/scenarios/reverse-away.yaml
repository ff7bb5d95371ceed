# Start facing a cone, close to it, and reverse away to a goal behind; the driver wants k_b2
# (turn toward, reverse).
name: reverse-away
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 0.9, y: 0.05, radius: 0.6}
goal: [-3.0, 1.0]             # [m]
tolerance: 0.3                # [m]
duration: 15.0                # [s]
rate: 50.0                    # [Hz]
driver: {intention: back-away}
