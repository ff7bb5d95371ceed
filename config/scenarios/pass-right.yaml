# Pass a cone on the right and drive on to the goal behind it; the driver wants k_b0.
name: pass-right
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 4.0, y: 0.1, radius: 0.6}
goal: [8.0, 0.0]              # [m]
tolerance: 0.3                # [m]
duration: 25.0                # [s]
rate: 50.0                    # [Hz]
driver: {intention: pass-right}
