"""Building maps: walls, boxes and discs from a YAML file -> the filter's obstacles (no rospy).

A map file (``config/maps/*.yaml``; the schema is commented in ``config/maps/building.yaml`` and in
docs/buildings.md) reads::

    frame_id: global        # the frame of every coordinate (the filter's odometry frame)
    margin: 0.45            # default clearance kept from walls, box edges and disc surfaces [m]
    height: 2.0             # default height of walls and boxes, for the simulated sensors [m]
    walls:                  # polylines: consecutive points are segments; closed: true joins last to first
      - {points: [[0.0, 0.8], [12.0, 0.8]]}
    boxes:                  # rectangles: centre [x, y] [m], size [length, width] [m], yaw [deg] -> 4 edges
      - {centre: [14.0, 2.0], size: [1.6, 0.8], yaw: 0.0, height: 0.75}
    discs:                  # round things (table legs, posts, people): physical radius [m], optional velocity
      - {x: 13.3, y: 1.7, radius: 0.03}

Every length is in metres, every angle in degrees.  Any element may override ``margin`` and
``height``.  ``Map.obstacles()`` is what the filter gets: each wall segment and box edge as an
``mbcbf.obstacles.Segment`` with the element's margin, each disc as an ``Obstacle`` of radius
``radius + margin``.  The margin is the clearance the filter keeps from the physical surface: half
the robot's length (0.45 m) for the disc-robot filter, only a safety margin once the filter has a
footprint (``FilterConfig.footprint``).  ``load_map(path, margin=...)`` overrides the file's default.

Bad input is refused at load time with a message that names the element: unknown keys, NaN or inf,
a zero-length segment (two equal consecutive points), a box with a size <= 0, a negative margin or
a height <= 0.  ``Map.check_free(pose)`` refuses a start pose inside a box or within the margin of
any wall, box edge or disc.
"""
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import yaml

from .config import REPO_ROOT
from .obstacles import MIN_SEGMENT_LENGTH, Obstacle, Segment

MAP_DIR = Path(REPO_ROOT) / "config" / "maps"
TOP_KEYS = ("frame_id", "margin", "height", "walls", "boxes", "discs")
WALL_KEYS = ("points", "closed", "margin", "height")
BOX_KEYS = ("centre", "size", "yaw", "margin", "height")
DISC_KEYS = ("x", "y", "radius", "vx", "vy", "margin", "height")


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
def _number(value, where: str, low: Optional[float] = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where} must be a number; got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{where} must be finite; got {value!r}")
    if low is not None and (value < low or (strict and value == low)):
        raise ValueError(f"{where} must be {'>' if strict else '>='} {low}; got {value!r}")
    return value


def _point(value, where: str) -> Tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"{where} must be a point [x, y]; got {value!r}")
    return _number(value[0], f"{where} x"), _number(value[1], f"{where} y")


def _keys(item, known: Sequence[str], where: str, required: Sequence[str] = ()) -> Mapping[str, Any]:
    if not isinstance(item, Mapping):
        raise ValueError(f"{where} must be a mapping with keys {list(known)}; got {item!r}")
    unknown = sorted(set(item) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown keys {unknown}; known: {list(known)}")
    missing = [k for k in required if k not in item]
    if missing:
        raise ValueError(f"{where}: '{missing[0]}' is missing")
    return item


def _list(doc, key: str, name: str) -> list:
    items = doc.get(key) or []
    if not isinstance(items, list):
        raise ValueError(f"map {name!r}: '{key}' must be a list; got {items!r}")
    return items


def _walls(item, i: int, margin: float, height: float) -> List[Wall]:
    where = f"walls[{i}]"
    item = _keys(item, WALL_KEYS, where, ("points",))
    pts = item["points"]
    if not isinstance(pts, list) or len(pts) < 2:
        raise ValueError(f"{where}: points must be a list of >= 2 points [x, y]; got {pts!r}")
    pts = [_point(p, f"{where} point {k}") for k, p in enumerate(pts)]
    closed = item.get("closed", False)
    if not isinstance(closed, bool):
        raise ValueError(f"{where}: closed must be true or false; got {closed!r}")
    m = _number(item.get("margin", margin), f"{where} margin", 0.0)
    hgt = _number(item.get("height", height), f"{where} height", 0.0, strict=True)
    pairs = list(zip(range(len(pts) - 1), range(1, len(pts)))) + ([(len(pts) - 1, 0)] if closed else [])
    out = []
    for a, b in pairs:
        (x1, y1), (x2, y2) = pts[a], pts[b]
        length = math.hypot(x2 - x1, y2 - y1)
        if length < MIN_SEGMENT_LENGTH:
            raise ValueError(f"{where}: points {a} and {b} ({x1}, {y1}) and ({x2}, {y2}) make a zero-length "
                             f"segment ({length:.3g} m < {MIN_SEGMENT_LENGTH} m)")
        out.append(Wall(Segment(x1, y1, x2, y2, margin=m), hgt, f"{where} point {a}-{b}"))
    return out


def _box(item, i: int, margin: float, height: float) -> Box:
    where = f"boxes[{i}]"
    item = _keys(item, BOX_KEYS, where, ("centre", "size"))
    x, y = _point(item["centre"], f"{where} centre")
    size = item["size"]
    if not isinstance(size, (list, tuple)) or len(size) != 2:
        raise ValueError(f"{where}: size must be [length, width] [m]; got {size!r}")
    length = _number(size[0], f"{where} size length", 0.0, strict=True)
    width = _number(size[1], f"{where} size width", 0.0, strict=True)
    yaw = math.radians(_number(item.get("yaw", 0.0), f"{where} yaw"))
    return Box(x, y, length, width, yaw, _number(item.get("margin", margin), f"{where} margin", 0.0),
               _number(item.get("height", height), f"{where} height", 0.0, strict=True), where)


def _disc(item, i: int, margin: float) -> Disc:
    where = f"discs[{i}]"
    item = _keys(item, DISC_KEYS, where, ("x", "y", "radius"))
    num = {k: _number(item[k], f"{where} {k}") for k in ("x", "y", "vx", "vy") if k in item}
    return Disc(radius=_number(item["radius"], f"{where} radius", 0.0, strict=True),
                margin=_number(item.get("margin", margin), f"{where} margin", 0.0),
                height=_number(item.get("height", 1.0), f"{where} height", 0.0, strict=True), source=where, **num)


def parse_map(doc: Mapping[str, Any], name: str = "map", margin: Optional[float] = None) -> Map:
    """A Map from a mapping laid out as the YAML files; ``margin`` overrides the file's default margin."""
    if not isinstance(doc, Mapping):
        raise ValueError(f"map {name!r} must be a mapping with keys {list(TOP_KEYS)}; got {type(doc).__name__}")
    unknown = sorted(set(doc) - set(TOP_KEYS))
    if unknown:
        raise ValueError(f"map {name!r}: unknown keys {unknown}; known: {list(TOP_KEYS)}")
    m = _number(margin if margin is not None else doc.get("margin", 0.45), f"map {name!r} margin", 0.0)
    hgt = _number(doc.get("height", 2.0), f"map {name!r} height", 0.0, strict=True)
    frame = doc.get("frame_id", "global")
    if not isinstance(frame, str) or not frame:
        raise ValueError(f"map {name!r}: frame_id must be a non-empty string; got {frame!r}")
    walls = [w for i, item in enumerate(_list(doc, "walls", name)) for w in _walls(item, i, m, hgt)]
    boxes = [_box(item, i, m, hgt) for i, item in enumerate(_list(doc, "boxes", name))]
    discs = [_disc(item, i, m) for i, item in enumerate(_list(doc, "discs", name))]
    return Map(tuple(walls), tuple(boxes), tuple(discs), frame, name)


def map_path(name_or_path: Union[str, Path]) -> Path:
    """A YAML path as given, or ``config/maps/<name>.yaml`` for a bare map name."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    return MAP_DIR / f"{name_or_path}.yaml"


def bundled_maps() -> List[str]:
    return sorted(p.stem for p in MAP_DIR.glob("*.yaml"))


def load_map(name_or_path: Union[str, Path], margin: Optional[float] = None) -> Map:
    """Read a map YAML (a path, or a name under config/maps/); ValueError naming what is wrong."""
    path = map_path(name_or_path)
    if not path.is_file():
        raise ValueError(f"no map file {path}; bundled maps: {bundled_maps()}")
    with open(path) as fh:
        try:
            doc = yaml.safe_load(fh)
        except yaml.YAMLError as err:
            raise ValueError(f"map {path}: not valid YAML: {err}") from None
    return parse_map(doc or {}, name=path.stem, margin=margin)
