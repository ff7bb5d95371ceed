# Obstacles seen at header.stamp, in header.frame_id.
Header header
mbcbf/Obstacle[] obstacles   # discs moving at constant velocity
mbcbf/Segment[] segments     # static line segments (walls, box edges)
