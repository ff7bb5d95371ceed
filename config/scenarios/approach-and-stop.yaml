# Drive straight up to a cone and stop just in front of it; the driver wants k_b1 (straight away).
name: approach-and-stop
start: [0.0, 0.0, 0.0]        # x [m], y [m], theta [rad]
obstacles:                    # centre x, y [m], velocity vx, vy [m/s], radius incl. buffer [m]
  - {x: 4.0, y: 0.0, radius: 0.6}
goal: [3.25, 0.0]             # 0.15 m from the cone's edge [m]
tolerance: 0.3                # [m]
duration: 15.0                # [s]
rate: 50.0                    # [Hz]
driver: {intention: stop-near}
