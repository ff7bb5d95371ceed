# Obstacles seen at header.stamp, in header.frame_id.
Header header
mbcbf/Obstacle[] obstacles
