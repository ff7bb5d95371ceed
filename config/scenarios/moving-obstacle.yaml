# A cone crosses the robot's path from the right; the driver passes behind it (on its right) to the
# goal.  The driver wants k_b0.
name: moving-obstacle
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 5.0, y: -2.0, vx: 0.0, vy: 0.25, radius: 0.6}
goal: [9.0, 0.0]              # [m]
tolerance: 0.3                # [m]
duration: 25.0                # [s]
rate: 50.0                    # [Hz]
driver: {intention: pass-right}
