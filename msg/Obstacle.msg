# A circular obstacle moving at constant velocity, in the odometry frame.
float64 x        # centre [m]
float64 y        # centre [m]
float64 vx       # velocity [m/s]
float64 vy       # velocity [m/s]
float64 radius   # radius including the robot's buffer [m]
