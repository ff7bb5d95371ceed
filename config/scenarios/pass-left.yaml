# Pass a cone on the left and drive on to the goal behind it; the driver wants k_b0 (turn away, drive on).
name: pass-left
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # mbcbf.Obstacle: centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 4.0, y: -0.1, radius: 0.6}
goal: [8.0, 0.0]              # [m]
tolerance: 0.3                # goal reached within this distance [m]
duration: 25.0                # [s]
rate: 50.0                    # control rate [Hz]
driver: {intention: pass-left}   # mbcbf.sim.drivers: intention + any config/sim.yaml driver key
