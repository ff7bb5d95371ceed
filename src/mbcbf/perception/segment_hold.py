"""Camera wall segments held while the cameras do not see their structure again (``static_map.segment_hold``).

The three depth cameras leave blind wedges beside the robot's front corners (the front camera's 87 deg field
starts 0.2 m ahead of the base, the side cameras' 0.2 m to each side) and see nothing behind it, and a frame's
segments were its own only: a wall end in a wedge -- the door post a robot turns past, leaving a room -- was in no
array, and the filter steered a footprint circle into its margin (the sensed building demo, 2026-12-24: true
clearance -0.04 m with the 5 cm margin, the filter reading +0.30 m).

Each cloud frame's segments (fixed frame) are cut into pieces of at most ``piece`` metres.  A piece is published
again in later frames while the current frame describes nothing there -- no segment within ``tolerance`` of the
piece's middle, no detected circle within its radius + ``tolerance`` -- and for at most ``hold`` seconds since
the frame that saw it.  (A first rule, "no band point near it", dropped a piece whenever a few of its points were
seen, whether or not they formed a segment.)  Only what was a segment -- static structure by the segmenter's
rules -- is held; tracks (people) are not.  A held piece of something that has gone (a door opened) stays at
most ``hold``: conservative, and bounded.  ``hold`` 0: the last frame's segments only, as before.
"""
import math

import numpy as np


def pieces(segments: np.ndarray, piece: float) -> np.ndarray:
    """Segments (M, 4) cut into equal pieces of at most ``piece`` [m] each, end to end, shape (K, 4)."""
    seg = np.asarray(segments, dtype=float).reshape(-1, 4)
    out = []
    for x1, y1, x2, y2 in seg:
        n = max(int(math.ceil(math.hypot(x2 - x1, y2 - y1) / piece)), 1)
        s = np.linspace(0.0, 1.0, n + 1)
        xs, ys = x1 + s * (x2 - x1), y1 + s * (y2 - y1)
        out.append(np.column_stack([xs[:-1], ys[:-1], xs[1:], ys[1:]]))
    return np.concatenate(out) if out else np.zeros((0, 4))


def distances(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance of each of points (n, 2) to each of segments (M, 4), shape (n, M)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    seg = np.asarray(segments, dtype=float).reshape(-1, 4)
    a, d = seg[:, :2], seg[:, 2:] - seg[:, :2]  # (M, 2)
    rel = p[:, None, :] - a[None, :, :]  # (n, M, 2)
    L2 = np.maximum((d * d).sum(axis=1), 1e-18)
    u = np.clip((rel * d[None]).sum(axis=2) / L2, 0.0, 1.0)  # (n, M)
    gap = rel - u[:, :, None] * d[None]
    return np.sqrt((gap * gap).sum(axis=2))


def nearest_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """For each segment (M, 4): the distance of the nearest of points (n, 2) to it, shape (M,) (inf without
    points)."""
    d = distances(points, segments)
    return d.min(axis=0) if d.shape[0] else np.full(d.shape[1], math.inf)


def nearest_distance_to(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """For each of points (n, 2): its distance to the nearest of segments (M, 4), shape (n,) (inf without any)."""
    d = distances(points, segments)
    return d.min(axis=1) if d.shape[1] else np.full(d.shape[0], math.inf)


class SegmentHold:
    """``update(t, segments, points)`` -> the segments to publish: the frame's own, then the held pieces."""

    def __init__(self, hold: float, tolerance: float = 0.1, piece: float = 0.2):
        self.hold, self.tolerance, self.piece = float(hold), float(tolerance), float(piece)
        self.kept, self.seen = np.zeros((0, 4)), np.zeros(0)  # held pieces (fixed frame), time each was seen

    def update(self, t: float, segments: np.ndarray, circles: np.ndarray) -> np.ndarray:
        """``segments`` (M, 4) and detected circles (K, 3) = (x, y, r) of the frame at t, in the fixed frame."""
        segments = np.asarray(segments, dtype=float).reshape(-1, 4)
        if self.hold <= 0:
            return segments
        fresh = t - self.seen <= self.hold
        kept, seen = self.kept[fresh], self.seen[fresh]
        if len(kept):
            mid = 0.5 * (kept[:, :2] + kept[:, 2:])
            c = np.asarray(circles, dtype=float).reshape(-1, 3)
            covered = nearest_distance_to(mid, segments) <= self.tolerance
            if len(c):
                covered |= (np.hypot(mid[:, None, 0] - c[None, :, 0], mid[:, None, 1] - c[None, :, 1])
                            <= c[None, :, 2] + self.tolerance).any(axis=1)
            kept, seen = kept[~covered], seen[~covered]
        new = pieces(segments, self.piece)
        self.kept, self.seen = np.vstack([new, kept]), np.concatenate([np.full(len(new), t), seen])
        return np.vstack([segments, kept])
