"""Where a camera's cluster is cut by something nearer: the laser's occluded ends (mbcbf.perception.scan) on the
depth cameras' clusters (mbcbf.perception.segment, step 7).

Past ~2.5 m the front camera's columns hit a side wall at a grazing angle farther apart than the cluster tolerance:
the wall breaks into small pieces at fixed bearings that slide with the robot.  Each piece's near end has, one
column beyond it, the wall again, nearer: that end is hidden, so the piece's motion is no evidence that anything
moves.  A person in a corridor has the far background beyond both ends.

A round body (a person, a bin, a post) shows the camera its near side: the circle fitted to its points has its
centre beyond them.  An inner corner (a door's frame seen from the corridor) fits a circle whose centre lies
nearer than its points, in the free space in front of the corner, and a flat piece of wall gets the enclosing
circle about its centroid, on the wall: either disc fills free space that the robot needs (:func:`round_body`).
A flat strip fits a circle of any radius the noise gives it, often centred behind the strip: a fit counts only
where its arc visibly bulges (:func:`sagitta`, step 11).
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


def overlapping_groups(circles: np.ndarray, max_radius: float) -> list:
    """Step 9 of mbcbf.perception.segment: the circles (K, 3) = (cx, cy, r) in groups (lists of indices, in order of
    their first member) joined transitively where two circles, each of radius at most ``max_radius``, overlap so that
    one's centre lies inside the other's circle (centre distance < the larger radius): two disjoint round bodies'
    circles never do (their centres are at least the sum of the radii apart), two arcs of one body's outline fit
    nearly the same circle.  A larger circle (a wall's cluster, split into segments) is never joined."""
    c = np.asarray(circles, dtype=float).reshape(-1, 3)
    parent = list(range(len(c)))

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    small = np.flatnonzero(c[:, 2] <= max_radius)
    for a_i, a in enumerate(small):
        for b in small[a_i + 1:]:
            if math.hypot(c[a, 0] - c[b, 0], c[a, 1] - c[b, 1]) < max(c[a, 2], c[b, 2]):
                parent[root(int(b))] = root(int(a))
    groups: dict = {}
    for k in range(len(c)):
        groups.setdefault(root(k), []).append(k)
    return sorted(groups.values(), key=lambda g: g[0])


def round_body(xy: np.ndarray, circle, depth: float = 0.25) -> bool:
    """Step 8 of mbcbf.perception.segment: the circle (cx, cy, r) of a cluster's points xy (n, 2) (base frame) is
    a round body's seen from the base origin: its centre lies beyond the points' mean range by at least ``depth``
    x r (a whole cylinder of radius r seen from 1.2 r to 20 r away: 0.93 r to 0.79 r with its points even in
    bearing, 0.81 r to 0.64 r even along its arc)."""
    cx, cy, r = circle
    return math.hypot(cx, cy) >= float(np.hypot(xy[:, 0], xy[:, 1]).mean()) + depth * r


def bearing_scan(xy: np.ndarray, step: float) -> np.ndarray:
    """Step 5 of mbcbf.perception.segment: a cluster's points xy (n, 2) (base frame) in bearing order about the base
    origin, as a laser returns them.  ``step`` > 0 [rad]: only the nearest point of each bearing bin of that width
    (several image rows see each column's bearing, each with its own depth noise: in bearing order they zigzag
    across a far wall, one short segment per zigzag); 0: every point."""
    a = np.arctan2(xy[:, 1], xy[:, 0])
    if step <= 0:
        return xy[np.argsort(a)]
    k = np.floor(a / step).astype(np.int64)
    order = np.lexsort((np.hypot(xy[:, 0], xy[:, 1]), k))  # by bin, nearest first within a bin
    first = np.ones(len(order), dtype=bool)
    first[1:] = k[order][1:] != k[order][:-1]
    return xy[order[first]]


def sagitta(xy: np.ndarray, cx: float, cy: float, r: float) -> float:
    """Step 11 of mbcbf.perception.segment: how far the arc of the circle (cx, cy, r) over the points' chord
    bulges from the chord, r - sqrt(r^2 - (c / 2)^2), c the points' extent across the direction from their mean to
    the centre; r when the chord is as wide as the circle."""
    m = xy.mean(axis=0)
    d = np.array([cx - m[0], cy - m[1]])
    n = float(np.hypot(*d))
    across = np.array([-d[1], d[0]]) / n if n > 0.0 else np.array([1.0, 0.0])
    t = (xy - m) @ across
    half = 0.5 * float(t.max() - t.min())
    return r - math.sqrt(max(r * r - half * half, 0.0))
