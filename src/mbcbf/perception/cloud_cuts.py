"""Where a camera's cluster is cut by something nearer: the laser's occluded ends (mbcbf.perception.scan) on the
depth cameras' clusters (mbcbf.perception.segment, step 7).

Past ~2.5 m the front camera's columns hit a side wall at a grazing angle farther apart than the cluster tolerance:
the wall breaks into small pieces at fixed bearings that slide with the robot.  Each piece's near end has, one
column beyond it, the wall again, nearer: that end is hidden, so the piece's motion is no evidence that anything
moves.  A person in a corridor has the far background beyond both ends.
"""
import math

import numpy as np


def hidden_end(polar, members: np.ndarray, angle: float, gap: float) -> bool:
    """Step 7 of mbcbf.perception.segment: polar = (bearing (n,), range (n,)) of a frame's band points about the base
    origin; the cluster of points ``members`` has an end of its bearing extent with another point, within ``angle``
    [rad] beyond it, nearer than that end by more than ``gap`` [m].  False when ``angle`` is 0."""
    a, r = polar
    if angle <= 0 or len(members) == 0:
        return False
    centre = math.atan2(np.sin(a[members]).mean(), np.cos(a[members]).mean())
    d = (a - centre + math.pi) % (2 * math.pi) - math.pi  # bearing relative to the cluster's
    other = np.ones(len(a), dtype=bool)
    other[members] = False
    dm = d[members]
    for end, sign in ((int(np.argmax(dm)), 1.0), (int(np.argmin(dm)), -1.0)):
        beyond = sign * (d - dm[end])
        if (other & (beyond > 0) & (beyond <= angle) & (r < r[members][end] - gap)).any():
            return True
    return False
