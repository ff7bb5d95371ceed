"""A building map's shapes: walls, boxes and discs, and the filter's obstacles they make (no rospy).

``Map.obstacles()`` is what the filter gets: each wall segment and box edge as an ``mbcbf.obstacles.Segment``
with the element's margin, each disc as an ``Obstacle`` of radius ``radius + margin``.  ``Map.check_free(pose)``
refuses a start pose inside a box or within the margin of any wall, box edge or disc.  The map files (YAML)
that make a Map: mbcbf.maps.
"""
import math
from dataclasses import dataclass, field
from typing import List, Sequence, Tuple, Union

import numpy as np

from .obstacles import Obstacle, Segment


@dataclass(frozen=True)
class Wall:
    """One straight piece of wall: a Segment (its margin is the clearance kept) and its height [m]."""

    segment: Segment
    height: float
    source: str  # where it came from, e.g. "walls[2] point 1-2" or "boxes[0] edge 3"


@dataclass(frozen=True)
class Box:
    """A rectangle: centre (x, y) [m], size (length along yaw, width) [m], yaw [rad]."""

    x: float
    y: float
    length: float
    width: float
    yaw: float
    margin: float
    height: float
    source: str

    def corners(self) -> np.ndarray:
        """The 4 corners, counter-clockwise, shape (4, 2)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        half = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * (0.5 * self.length, 0.5 * self.width)
        return half @ np.array([[c, s], [-s, c]]) + (self.x, self.y)

    def contains(self, p) -> bool:
        """Whether the point p (x, y) lies inside the rectangle (its edges included)."""
        d = np.asarray(p, dtype=float)[:2] - (self.x, self.y)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return abs(c * d[0] + s * d[1]) <= 0.5 * self.length and abs(-s * d[0] + c * d[1]) <= 0.5 * self.width

    def walls(self) -> List[Wall]:
        k = self.corners().tolist()  # plain floats: the segments go into YAML, messages and dataclass equality
        return [Wall(Segment(*k[i], *k[(i + 1) % 4], margin=self.margin), self.height, f"{self.source} edge {i}")
                for i in range(4)]


@dataclass(frozen=True)
class Disc:
    """A round thing of physical ``radius`` [m] at (x, y) [m], moving at (vx, vy) [m/s]."""

    x: float
    y: float
    radius: float
    vx: float = 0.0
    vy: float = 0.0
    margin: float = 0.45
    height: float = 1.0
    source: str = "disc"

    def obstacle(self) -> Obstacle:
        """The filter's disc: radius + margin."""
        return Obstacle(self.x, self.y, self.vx, self.vy, self.radius + self.margin)


@dataclass(frozen=True)
class Map:
    """A parsed map: the walls (box edges included), boxes and discs, all in ``frame_id``."""

    walls: Tuple[Wall, ...] = ()
    boxes: Tuple[Box, ...] = ()
    discs: Tuple[Disc, ...] = ()
    frame_id: str = "global"
    name: str = "map"
    box_walls: Tuple[Wall, ...] = field(default=(), repr=False)

    def __post_init__(self):
        object.__setattr__(self, "box_walls", tuple(w for b in self.boxes for w in b.walls()))

    def all_walls(self) -> List[Wall]:
        """The walls' segments, then the boxes' edges."""
        return list(self.walls) + list(self.box_walls)

    def obstacles(self) -> List[Union[Obstacle, Segment]]:
        """The filter's obstacles: every wall segment and box edge (Segment), then every disc (Obstacle)."""
        return [w.segment for w in self.all_walls()] + [d.obstacle() for d in self.discs]

    def check_free(self, pose, what: str = "the start") -> None:
        """ValueError when the point (x, y) of ``pose`` lies inside a box or within the margin of a wall,
        a box edge or a disc (at t = 0); the message names the element."""
        p = np.asarray(pose, dtype=float)[:2]
        if p.shape != (2,) or not np.all(np.isfinite(p)):
            raise ValueError(f"{what} must be finite [x, y, ...]; got {pose!r}")
        for b in self.boxes:
            if b.contains(p):
                raise ValueError(f"map {self.name!r}: {what} ({p[0]:.3f}, {p[1]:.3f}) lies inside {b.source}")
        for w in self.all_walls():
            d = segment_distance(p, w.segment) - w.segment.margin
            if d <= 0.0:
                raise ValueError(f"map {self.name!r}: {what} ({p[0]:.3f}, {p[1]:.3f}) lies inside {w.source} "
                                 f"(within its margin {w.segment.margin} m: {-d:.3f} m too close)")
        for dsc in self.discs:
            d = math.hypot(p[0] - dsc.x, p[1] - dsc.y) - dsc.radius - dsc.margin
            if d <= 0.0:
                raise ValueError(f"map {self.name!r}: {what} ({p[0]:.3f}, {p[1]:.3f}) lies inside {dsc.source} "
                                 f"(within its radius + margin: {-d:.3f} m too close)")

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """(lo, hi) corners of every wall point and disc, shape (2,) each."""
        pts = [np.array([[w.segment.x1, w.segment.y1], [w.segment.x2, w.segment.y2]]) for w in self.all_walls()]
        pts += [np.array([[d.x - d.radius, d.y - d.radius], [d.x + d.radius, d.y + d.radius]]) for d in self.discs]
        if not pts:
            return np.zeros(2), np.zeros(2)
        allp = np.vstack(pts)
        return allp.min(axis=0), allp.max(axis=0)


# ------------------------------------------------------------------------------------------------ geometry
def segment_distance(p, s: Segment) -> float:
    """Distance from the point p (x, y) to the segment s [m]: perpendicular inside, to the end point beyond."""
    px, py = float(p[0]), float(p[1])
    dx, dy = s.x2 - s.x1, s.y2 - s.y1
    u = ((px - s.x1) * dx + (py - s.y1) * dy) / (dx * dx + dy * dy)
    u = min(max(u, 0.0), 1.0)
    return math.hypot(px - (s.x1 + u * dx), py - (s.y1 + u * dy))


def clearance(state, obstacles: Sequence, t: float = 0.0) -> float:
    """h of a point robot: min over discs of |p - p_o(t)| - R and over segments of dist(p, s) - margin [m];
    +inf without obstacles.  (The reference for ``mbcbf.obstacles.barrier`` on segments, footprint None.)"""
    p = np.asarray(state, dtype=float)[:2]
    best = math.inf
    for o in obstacles:
        if isinstance(o, Segment):
            best = min(best, segment_distance(p, o) - o.margin)
        else:
            best = min(best, math.hypot(p[0] - o.x - o.vx * t, p[1] - o.y - o.vy * t) - o.radius)
    return best


def walls_as_discs(obstacles: Sequence, spacing: float) -> List[Obstacle]:
    """Each Segment as static discs every <= ``spacing`` [m] along it (both ends included), radius
    margin + spacing / 2; discs pass unchanged.  The discs-only baseline: between two neighbouring discs
    the union still keeps >= margin + spacing/2 - spacing^2 / (8 (margin + spacing/2)) off the wall's line,
    so a state the filter keeps outside the discs is outside the segment's margin."""
    if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"walls_as_discs spacing must be a finite number > 0; got {spacing!r}")
    out: List[Obstacle] = []
    for o in obstacles:
        if not isinstance(o, Segment):
            out.append(o)
            continue
        n = max(int(math.ceil(o.length / spacing)), 1)
        for k in range(n + 1):
            a = k / n
            out.append(Obstacle(o.x1 + a * (o.x2 - o.x1), o.y1 + a * (o.y2 - o.y1), radius=o.margin + 0.5 * spacing))
    return out


# ------------------------------------------------------------------------------------------------ parsing
