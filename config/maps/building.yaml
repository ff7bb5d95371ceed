# A building for `make demo SCENE=building`: a corridor 1.6 m wide, a 0.9 m door into a room with a table and chairs.
# Loaded by mbcbf.maps.load_map (schema in docs/buildings.md): nodes/static_obstacles publishes it on /mbcbf/obstacles,
# nodes/sim_sensors ray-casts it, the markers node draws it.  The robot starts at (0, 0) facing +x down the corridor.
#
#   y
#   3 |            +------------------------------+
#     |            |          [chair] [chair]     |
#     |            |          [    table     ]    |
# 0.8 +------------+          [chair] [chair]     |
#   0 |  start ->     door (0.9 m)                |
#-0.8 +------------+                              |
#     |            |                              |
#  -3 |            +------------------------------+
#     +-1----------10-----------------------------16--> x
frame_id: global        # frame of every coordinate below (the filter's odometry frame, OpenVINS' "global")
margin: 0.45            # clearance the filter keeps from every wall, box edge and disc surface [m]: half the robot's
                        # length for the disc-robot filter; only a safety margin once FilterConfig.footprint is set.
                        # Each element may override it; the static_obstacles node's param `margin` overrides this one.
height: 2.0             # default height of walls and boxes, seen by the simulated cameras and laser [m]

walls:                  # polylines [[x, y], ...] [m]: consecutive points are segments; `closed: true` joins the last
                        # point to the first.  Two equal consecutive points are refused (a zero-length segment).
  - {points: [[10.0, 0.8], [-1.0, 0.8], [-1.0, -0.8], [10.0, -0.8]]}   # the corridor: its two sides and its end
  - {points: [[10.0, 0.45], [10.0, 3.0], [16.0, 3.0], [16.0, -3.0], [10.0, -3.0], [10.0, -0.45]]}  # the room; the
                                                                       # gap x = 10, -0.45 < y < 0.45 is the door

boxes:                  # rectangles: centre [x, y] [m], size [length, width] [m] (length along yaw), yaw [deg];
                        # each becomes its 4 edges.  A size <= 0 is refused.
  - {centre: [13.5, 1.6], size: [1.6, 0.8], yaw: 0.0, height: 0.75}    # the table
  - {centre: [13.1, 0.95], size: [0.45, 0.45], height: 0.9}             # chairs
  - {centre: [13.9, 0.95], size: [0.45, 0.45], height: 0.9}
  - {centre: [13.1, 2.25], size: [0.45, 0.45], yaw: 10.0, height: 0.9}
  - {centre: [13.9, 2.25], size: [0.45, 0.45], yaw: -8.0, height: 0.9}

discs:                  # round things: centre x, y [m], physical radius [m] (the margin is added), optional vx, vy
                        # [m/s] (constant velocity from t = 0) and height [m] (default 1.0)
  - {x: 15.2, y: -2.3, radius: 0.2, height: 1.0}                        # a bin in the room's corner
