"""visualization_msgs builders for the rviz display (message classes only; no rospy).

Each function returns a list of Marker in ``frame`` with ids unique within its namespace; ``nodes/markers``
stamps, numbers nothing itself and publishes them as one MarkerArray.
"""
import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from geometry_msgs.msg import Point, Quaternion, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker

from .markers import RGBA, arc_points, dial_angle, dial_color, sector_triangles

GREY: RGBA = (0.55, 0.55, 0.55, 0.6)
WHITE: RGBA = (1.0, 1.0, 1.0, 1.0)
WALL: RGBA = (0.95, 0.85, 0.4, 1.0)  # sand: apart from the flows, dials, text and obstacles


def marker(frame: str, ns: str, ident: int, kind: int, color: RGBA, scale=(1.0, 1.0, 1.0), lifetime=0.5) -> Marker:
    m = Marker(type=kind, action=Marker.ADD, ns=ns, id=ident)
    m.header.frame_id = frame
    m.pose.orientation = Quaternion(0.0, 0.0, 0.0, 1.0)
    m.scale = Vector3(*scale)
    m.color = ColorRGBA(*color)
    m.lifetime.secs, m.lifetime.nsecs = int(lifetime), int((lifetime % 1.0) * 1e9)
    return m


def _points(xyz: np.ndarray) -> List[Point]:
    return [Point(float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0) for p in xyz]


def _yaw(theta: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(0.5 * theta), math.cos(0.5 * theta))


def text(frame: str, ns: str, ident: int, xyz: Sequence[float], label: str, height: float,
         color: RGBA = WHITE, lifetime: float = 0.5) -> Marker:
    m = marker(frame, ns, ident, Marker.TEXT_VIEW_FACING, color, (0.0, 0.0, height), lifetime)
    m.pose.position = Point(*[float(c) for c in xyz])
    m.text = label
    return m


def robot(frame: str, pose: Sequence[float], length: float, width: float, lifetime: float) -> List[Marker]:
    """The robot's footprint (CUBE) and heading (ARROW); pose (x, y, theta)."""
    x, y, theta = pose
    body = marker(frame, "robot", 0, Marker.CUBE, (0.2, 0.45, 0.9, 0.9), (length, width, 0.2), lifetime)
    body.pose.position, body.pose.orientation = Point(x, y, 0.1), _yaw(theta)
    arrow = marker(frame, "robot", 1, Marker.ARROW, (1.0, 1.0, 1.0, 1.0), (0.8 * length, 0.08, 0.08), lifetime)
    arrow.pose.position, arrow.pose.orientation = Point(x, y, 0.25), _yaw(theta)
    return [body, arrow]


def obstacles(frame: str, obs: Sequence[Tuple[float, float, float, float, float]], buffer: float,
              lifetime: float) -> List[Marker]:
    """Per obstacle (x, y, vx, vy, radius R_o incl. the buffer): a translucent cylinder of radius R_o, a solid
    one of radius R_o - buffer (the obstacle itself), and an arrow for its velocity when it moves."""
    out = []
    for i, (x, y, vx, vy, radius) in enumerate(obs):
        zone = marker(frame, "obstacle_buffer", i, Marker.CYLINDER, (1.0, 0.3, 0.2, 0.35),
                      (2 * radius, 2 * radius, 0.05), lifetime)
        zone.pose.position = Point(x, y, 0.025)
        core_r = max(0.05, radius - buffer)
        core = marker(frame, "obstacle", i, Marker.CYLINDER, (0.85, 0.1, 0.1, 1.0), (2 * core_r, 2 * core_r, 0.5),
                      lifetime)
        core.pose.position = Point(x, y, 0.25)
        out += [zone, core]
        if math.hypot(vx, vy) > 1e-3:
            vel = marker(frame, "obstacle_velocity", i, Marker.ARROW, (1.0, 0.6, 0.1, 1.0), (0.06, 0.12, 0.12),
                         lifetime)
            vel.points = [Point(x, y, 0.55), Point(x + vx, y + vy, 0.55)]
            out.append(vel)
    return out


def walls(frame: str, segments: Sequence[Tuple[float, float, float, float, float]], lifetime: float,
          height: float = 0.5) -> List[Marker]:
    """Walls and box edges (x1, y1, x2, y2, margin): one LINE_LIST of every segment at ``height`` / 2 (the wall)
    and one translucent TRIANGLE_LIST of the band within each segment's margin on the ground."""
    if not segments:
        return []
    line = marker(frame, "walls", 0, Marker.LINE_LIST, WALL, (0.05, 0, 0), lifetime)
    band = marker(frame, "wall_margin", 0, Marker.TRIANGLE_LIST, (1.0, 0.3, 0.2, 0.25), lifetime=lifetime)
    z = 0.5 * height
    for x1, y1, x2, y2, margin in segments:
        line.points += [Point(x1, y1, z), Point(x2, y2, z)]
        length = math.hypot(x2 - x1, y2 - y1)
        nx, ny = ((y1 - y2) / length * margin, (x2 - x1) / length * margin) if length > 0 else (0.0, 0.0)
        a, b, c, d = (x1 + nx, y1 + ny), (x2 + nx, y2 + ny), (x2 - nx, y2 - ny), (x1 - nx, y1 - ny)
        band.points += [Point(*p, 0.02) for p in (a, c, b, a, d, c)]  # counter-clockwise: lit from above
    return [line, band]


def dial(frame: str, ns: str, center: Sequence[float], radius: float, value: float, label: str,
         lifetime: float, highlight: bool = False, n: int = 32) -> List[Marker]:
    """A tanh(h)-style gauge: grey half annulus (TRIANGLE_LIST), a coloured sector up to ``value``, an arc
    outline (LINE_STRIP; thicker and white when highlighted), a needle and a TEXT_VIEW_FACING label."""
    r_in = 0.6 * radius
    value = float(np.clip(value, -1.0, 1.0)) if not math.isnan(value) else -1.0
    a_val = dial_angle(value)
    back = marker(frame, ns, 0, Marker.TRIANGLE_LIST, GREY, lifetime=lifetime)
    back.points = _points(sector_triangles(center, r_in, radius, a_val, 0.0, n))
    fill = marker(frame, ns, 1, Marker.TRIANGLE_LIST, dial_color(value), lifetime=lifetime)
    fill.points = _points(sector_triangles(center, r_in, radius, math.pi, a_val, n) if a_val < math.pi
                          else np.repeat([center], 3, 0))
    edge_color = WHITE if highlight else (0.8, 0.8, 0.8, 0.8)
    edge = marker(frame, ns, 2, Marker.LINE_STRIP, edge_color, (0.05 if highlight else 0.02, 0, 0), lifetime)
    edge.points = _points(arc_points(center, radius, math.pi, 0.0, n))
    needle = marker(frame, ns, 3, Marker.LINE_LIST, WHITE, (0.04, 0, 0), lifetime)
    c = np.asarray(center, float)
    needle.points = _points(np.array([c, c + 1.05 * radius * np.array([math.cos(a_val), math.sin(a_val), 0.0])]))
    label_m = text(frame, ns, 4, c + np.array([0.0, -0.3 * radius, 0.0]), f"{label} {value:+.2f}",
                   0.45 * radius, lifetime=lifetime)
    return [back, fill, edge, needle, label_m]


def flows(frame: str, paths: Dict[int, np.ndarray], active: int, colors: Sequence[RGBA], width: float,
          lifetime: float) -> List[Marker]:
    """Backup flows phi_i (points, shape (N+1, 2 or 3)) as LINE_STRIPs coloured per controller; the active one
    is opaque and three times as wide, the others translucent, plus a sphere at each flow's end."""
    out = []
    for i, pts in sorted(paths.items()):
        if len(pts) < 2:
            continue
        r, g, b, _ = colors[i % len(colors)]
        on = i == active
        line = marker(frame, "backup_flow", i, Marker.LINE_STRIP, (r, g, b, 1.0 if on else 0.45),
                      (3 * width if on else width, 0, 0), lifetime)
        xyz = np.column_stack([pts[:, 0], pts[:, 1], np.full(len(pts), 0.02)])
        line.points = _points(xyz)
        end = marker(frame, "backup_flow_end", i, Marker.SPHERE, (r, g, b, 1.0 if on else 0.45),
                     (0.15, 0.15, 0.15), lifetime)
        end.pose.position = _points(xyz[-1:])[0]
        out += [line, end]
    return out


def goal(frame: str, path: np.ndarray, lifetime: float) -> List[Marker]:
    """The driver's intermediate goal x_g (last row of path, shape (M, 3)) with the path that leads there."""
    line = marker(frame, "goal", 0, Marker.LINE_STRIP, (0.3, 1.0, 1.0, 0.8), (0.03, 0, 0), lifetime)
    line.points = _points(np.column_stack([path[:, 0], path[:, 1], np.full(len(path), 0.04)]))
    x, y, theta = path[-1]
    head = marker(frame, "goal", 1, Marker.ARROW, (0.3, 1.0, 1.0, 1.0), (0.4, 0.1, 0.1), lifetime)
    head.pose.position, head.pose.orientation = Point(float(x), float(y), 0.05), _yaw(float(theta))
    return [line, head, text(frame, "goal", 2, (x, y + 0.3, 0.4), "x_g", 0.25, (0.3, 1.0, 1.0, 1.0), lifetime)]


def rewards(frame: str, anchor: Sequence[float], values: Sequence[float], chosen: Optional[int],
            colors: Sequence[RGBA], size: float, lifetime: float) -> List[Marker]:
    """The intention rewards R_i in [0, 1] as bars (CUBE, length proportional to R_i) with a label each;
    the chosen backup's label is marked with '*'."""
    out = []
    x0, y0, z0 = anchor
    for i, value in enumerate(values):
        v = float(np.clip(value, 0.0, 1.0))
        y = y0 - i * 0.5 * size
        r, g, b, _ = colors[i % len(colors)]
        bar = marker(frame, "rewards", i, Marker.CUBE, (r, g, b, 1.0 if i == chosen else 0.6),
                     (max(0.01, v * 2.0 * size), 0.3 * size, 0.05), lifetime)
        bar.pose.position = Point(x0 + v * size, y, z0)
        star = "*" if i == chosen else " "
        out += [bar, text(frame, "rewards_text", i, (x0 - 0.7 * size, y, z0 + 0.1), f"{star}R{i} {v:.2f}",
                          0.25 * size, lifetime=lifetime)]
    return out
