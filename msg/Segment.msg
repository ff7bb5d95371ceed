# A static line segment (a wall, a box edge) in the odometry frame.
float64 x1       # first end point [m]
float64 y1
float64 x2       # second end point [m]
float64 y2
float64 margin   # clearance kept from the segment [m] (as an Obstacle's radius)
