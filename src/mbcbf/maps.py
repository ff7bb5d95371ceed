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

The shapes and their obstacles are mbcbf.map_shapes (Wall, Box, Disc, Map, clearance, walls_as_discs, importable
from here too); this module reads the files.  Bad input is refused at load time with a message that names the
element: unknown keys, NaN or inf,
a zero-length segment (two equal consecutive points), a box with a size <= 0, a negative margin or
a height <= 0.  ``Map.check_free(pose)`` refuses a start pose inside a box or within the margin of
any wall, box edge or disc.
"""
import math
from pathlib import Path
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

from .config import REPO_ROOT, load_yaml
from .map_shapes import Box, Disc, Map, Wall, clearance, segment_distance, walls_as_discs
from .obstacles import MIN_SEGMENT_LENGTH, Segment

__all__ = ["Box", "Disc", "Map", "Wall", "clearance", "segment_distance", "walls_as_discs", "MAP_DIR", "parse_map",
           "map_path", "bundled_maps", "load_map"]

MAP_DIR = Path(REPO_ROOT) / "config" / "maps"
TOP_KEYS = ("frame_id", "margin", "height", "walls", "boxes", "discs")
WALL_KEYS = ("points", "closed", "margin", "height")
BOX_KEYS = ("centre", "size", "yaw", "margin", "height")
DISC_KEYS = ("x", "y", "radius", "vx", "vy", "margin", "height")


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
    try:
        doc = load_yaml(path)
    except ValueError as err:
        raise ValueError(f"map {err}") from None
    return parse_map(doc, name=path.stem, margin=margin)
