"""Simulated depth cameras and laser: rays cast against the scene's vertical cylinders, walls and the ground.

The rig follows the paper's robot: three depth cameras (about 87 x 58 degrees each, 30 Hz) on the
base, yawed to cover 261 degrees, and optionally a planar laser.  Each sensor has a mount (x, y, z,
yaw) in the robot's base frame.  A camera frame is an optical frame (z forward, x right, y down), as
RealSense drivers publish; the laser frame is x forward, y left.

A ray from origin o in direction d (world frame) hits cylinder (c, r, height) at the smallest s > 0
with |o_xy + s d_xy - c| = r and 0 <= o_z + s d_z <= height; the ground z = 0 at s = -o_z / d_z.
A wall (``Panel``: a vertical rectangle over the segment p1 p2, from the ground to its height; the
walls and box edges of an mbcbf.maps.Map, ``panels_from_map``) is hit at the smallest s > 0 with
o_xy + s d_xy = p1 + a (p2 - p1), 0 <= a <= 1 and 0 <= o_z + s d_z <= height.
Range noise is Gaussian along the ray, std ``noise + noise_quadratic r^2`` (stereo depth error grows
with the square of the range); a ``dropout`` fraction of the returns is lost (NaN in a cloud, inf in
a scan), and so is anything outside [range_min, range_max].
"""
import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..config import FromDict

# Optical frame axes in the sensor's body-like frame (x forward, y left, z up): columns are the
# optical x (right), y (down) and z (forward) axes.
OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Cylinder(FromDict):
    """A vertical cylinder of the scene: centre (x, y) at t = 0 [m], velocity [m/s], radius and height [m]."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    radius: float = 0.15
    height: float = 1.0

    def __post_init__(self):
        for name in ("x", "y", "vx", "vy", "radius", "height"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"Cylinder.{name} must be finite; got {getattr(self, name)!r}")
        if self.radius <= 0 or self.height <= 0:
            raise ValueError(f"Cylinder radius and height must be > 0; got {self.radius!r}, {self.height!r}")

    def centre(self, t: float) -> np.ndarray:
        """Centre at time t [s], shape (2,)."""
        return np.array([self.x + self.vx * t, self.y + self.vy * t])


@dataclass(frozen=True)
class Panel(FromDict):
    """A vertical wall over the segment (x1, y1)-(x2, y2) [m], from the ground to ``height`` [m]; static."""

    x1: float
    y1: float
    x2: float
    y2: float
    height: float = 2.0

    def __post_init__(self):
        for name in ("x1", "y1", "x2", "y2", "height"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"Panel.{name} must be finite; got {getattr(self, name)!r}")
        if self.height <= 0 or math.hypot(self.x2 - self.x1, self.y2 - self.y1) < 1e-3:
            raise ValueError(f"Panel needs a height > 0 and a length >= 1 mm; got {self!r}")


def panels_from_map(the_map) -> List[Panel]:
    """The walls and box edges of an mbcbf.maps.Map as Panels (their heights from the map)."""
    return [Panel(w.segment.x1, w.segment.y1, w.segment.x2, w.segment.y2, w.height) for w in the_map.all_walls()]


def cylinders_from_map(the_map) -> List[Cylinder]:
    """The discs of an mbcbf.maps.Map as Cylinders (physical radius, no margin; positions at t = 0)."""
    return [Cylinder(d.x, d.y, d.vx, d.vy, d.radius, d.height) for d in the_map.discs]


@dataclass(frozen=True)
class CameraConfig(FromDict):
    """One depth camera: its mount on the base and its image (simulated at width x height pixels)."""

    name: str = "cam_front"  # frame "<name>_depth_optical_frame", topic "<name>/depth/points"
    x: float = 0.2  # mount in the base frame [m]
    y: float = 0.0
    z: float = 0.3
    yaw: float = 0.0  # [deg]
    hfov: float = 87.0  # horizontal field of view [deg]
    vfov: float = 58.0  # vertical field of view [deg]
    width: int = 640  # pixels
    height: int = 480
    range_min: float = 0.3  # [m]
    range_max: float = 6.0  # [m]
    noise: float = 0.005  # range noise std at zero range [m]
    noise_quadratic: float = 0.002  # extra range noise std per m^2 of range [1/m]
    dropout: float = 0.05  # fraction of returns lost

    def __post_init__(self):
        _check_sensor(self, ("hfov", "vfov"), 179.0)
        for name in ("width", "height"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ValueError(f"CameraConfig.{name} must be an integer >= 1; got {getattr(self, name)!r}")

    @property
    def frame_id(self) -> str:
        return f"{self.name}_depth_optical_frame"


@dataclass(frozen=True)
class LaserConfig(FromDict):
    """A planar laser: its mount on the base and its beams."""

    name: str = "laser"  # frame "<name>", topic "scan"
    x: float = 0.0
    y: float = 0.0
    z: float = 0.25
    yaw: float = 0.0  # [deg]
    fov: float = 360.0  # [deg]
    beams: int = 720
    range_min: float = 0.1
    range_max: float = 10.0
    noise: float = 0.01
    noise_quadratic: float = 0.0
    dropout: float = 0.02

    def __post_init__(self):
        _check_sensor(self, ("fov",), 360.0)
        if not isinstance(self.beams, int) or self.beams < 1:
            raise ValueError(f"LaserConfig.beams must be an integer >= 1; got {self.beams!r}")

    @property
    def frame_id(self) -> str:
        return self.name

    @property
    def angles(self) -> np.ndarray:
        """Beam angles in the laser frame [rad], shape (beams,), angle_min first."""
        fov = math.radians(self.fov)
        step = fov / self.beams if self.fov >= 360.0 else fov / max(self.beams - 1, 1)
        return -0.5 * fov + step * np.arange(self.beams)


def _check_sensor(cfg, fov_names, fov_max):
    for name in ("x", "y", "z", "yaw", "noise", "noise_quadratic", "dropout", "range_min", "range_max") + fov_names:
        value = getattr(cfg, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{type(cfg).__name__}.{name} must be a finite number; got {value!r}")
    if not 0 <= cfg.dropout < 1 or cfg.noise < 0 or cfg.noise_quadratic < 0:
        raise ValueError(f"{type(cfg).__name__}: dropout in [0, 1), noise >= 0; got {cfg!r}")
    if not 0 < cfg.range_min < cfg.range_max:
        raise ValueError(f"{type(cfg).__name__}: need 0 < range_min < range_max; got {cfg!r}")
    for name in fov_names:
        if not 0 < getattr(cfg, name) <= fov_max:
            raise ValueError(f"{type(cfg).__name__}.{name} must be in (0, {fov_max}] deg; got {getattr(cfg, name)!r}")


def three_cameras(width: int = 640, height: int = 480, **kw) -> List[CameraConfig]:
    """The paper's rig: front, left and right cameras 87 degrees apart."""
    return [CameraConfig(name=n, yaw=yaw, x=0.2 * math.cos(math.radians(yaw)), y=0.2 * math.sin(math.radians(yaw)),
                         width=width, height=height, **kw)
            for n, yaw in (("cam_front", 0.0), ("cam_left", 87.0), ("cam_right", -87.0))]


def mount_rotation(cfg) -> np.ndarray:
    """Rotation base <- sensor frame (3, 3): yaw about z, then the optical axes for a camera."""
    c, s = math.cos(math.radians(cfg.yaw)), math.sin(math.radians(cfg.yaw))
    yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return yaw @ OPTICAL if isinstance(cfg, CameraConfig) else yaw


def quaternion_from_matrix(R) -> Tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i], q[j], q[k], q[3] = 0.25 * s, (R[j, i] + R[i, j]) / s, (R[k, i] + R[i, k]) / s, (R[k, j] - R[j, k]) / s
    return tuple(q)


def camera_rays(cfg: CameraConfig) -> np.ndarray:
    """Unit ray directions of every pixel in the optical frame (pinhole), shape (height, width, 3)."""
    fx = 0.5 * cfg.width / math.tan(0.5 * math.radians(cfg.hfov))
    fy = 0.5 * cfg.height / math.tan(0.5 * math.radians(cfg.vfov))
    u = (np.arange(cfg.width) + 0.5 - 0.5 * cfg.width) / fx
    v = (np.arange(cfg.height) + 0.5 - 0.5 * cfg.height) / fy
    d = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((cfg.height, 1))), axis=-1)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def cast(origin, dirs, centres, radii, heights, ground: bool = True, panels: Sequence[Panel] = ()) -> np.ndarray:
    """Range to the first hit of each ray (inf for none), shape (N,).

    origin (3,) and dirs (N, 3) unit vectors in the world frame; centres (M, 2), radii (M,),
    heights (M,) of the cylinders at the time of the measurement; ``panels`` the walls.
    """
    o = np.asarray(origin, dtype=float)
    d = np.asarray(dirs, dtype=float).reshape(-1, 3)
    best = np.full(d.shape[0], np.inf)
    if ground:
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(d[:, 2] < -1e-12, -o[2] / d[:, 2], np.inf)
        best = np.minimum(best, np.where(s > 0, s, np.inf))
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    for (cx, cy), r, hgt in zip(np.asarray(centres, dtype=float).reshape(-1, 2), radii, heights):
        ox, oy = o[0] - cx, o[1] - cy
        b = d[:, 0] * ox + d[:, 1] * oy
        c0 = ox * ox + oy * oy - r * r
        disc = b * b - a * c0
        hit = (disc >= 0) & (a > 1e-12)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(hit, (-b - np.sqrt(np.where(hit, disc, 0.0))) / np.where(a > 1e-12, a, 1.0), np.inf)
        if c0 < 0:  # origin inside the cylinder: everything is blocked at zero range
            s = np.zeros_like(s)
        with np.errstate(invalid="ignore"):
            z = o[2] + s * d[:, 2]
        s = np.where((s > 0) & (z >= 0) & (z <= hgt), s, np.inf)
        best = np.minimum(best, s)
    for p in panels:
        best = np.minimum(best, _panel_range(o, d, p))
    return best


def _panel_range(o, d, p: Panel) -> np.ndarray:
    """Range along each ray to the panel p (inf for a miss), shape (N,): o_xy + s d_xy = p1 + a e."""
    ex, ey = p.x2 - p.x1, p.y2 - p.y1
    wx, wy = p.x1 - o[0], p.y1 - o[1]
    denom = d[:, 0] * ey - d[:, 1] * ex  # cross(d_xy, e); 0 for rays parallel to the wall (or vertical)
    ok = np.abs(denom) > 1e-12
    safe = np.where(ok, denom, 1.0)
    s = (wx * ey - wy * ex) / safe  # cross(w, e) / cross(d, e)
    a = (wx * d[:, 1] - wy * d[:, 0]) / safe  # cross(w, d) / cross(d, e)
    z = o[2] + s * d[:, 2]
    hit = ok & (s > 0) & (a >= 0) & (a <= 1) & (z >= 0) & (z <= p.height)
    return np.where(hit, s, np.inf)


@dataclass
class SensorRig:
    """The cameras and laser on the base; ``clouds`` and ``scan`` measure a scene from a robot pose."""

    cameras: Sequence[CameraConfig] = field(default_factory=three_cameras)
    laser: Optional[LaserConfig] = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))

    def __post_init__(self):
        self._rays = [camera_rays(c) for c in self.cameras]

    def mounts(self) -> List[Tuple[str, np.ndarray, Tuple[float, float, float, float]]]:
        """(frame_id, translation (3,), quaternion x, y, z, w) of each sensor in the base frame."""
        sensors = list(self.cameras) + ([self.laser] if self.laser is not None else [])
        return [(s.frame_id, np.array([s.x, s.y, s.z]), quaternion_from_matrix(mount_rotation(s))) for s in sensors]

    def _pose(self, state, cfg):
        """World rotation (3, 3) and origin (3,) of a sensor for robot state [x, y, theta]."""
        c, s = math.cos(state[2]), math.sin(state[2])
        Rb = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return Rb @ mount_rotation(cfg), np.array([state[0], state[1], 0.0]) + Rb @ np.array([cfg.x, cfg.y, cfg.z])

    def _noisy(self, r, cfg):
        std = cfg.noise + cfg.noise_quadratic * np.where(np.isfinite(r), r, 0.0) ** 2
        r = r + self.rng.normal(0.0, 1.0, r.shape) * std
        lost = (self.rng.random(r.shape) < cfg.dropout) | ~(r >= cfg.range_min) | ~(r <= cfg.range_max)
        return np.where(lost, np.inf, r)

    def clouds(self, state, t: float, scene: Sequence[Cylinder], panels: Sequence[Panel] = ()) -> List[np.ndarray]:
        """One organized cloud per camera in its optical frame, shape (height, width, 3), NaN where no return."""
        centres, radii, heights = _scene_at(scene, t)
        out = []
        for cfg, rays in zip(self.cameras, self._rays):
            R, o = self._pose(state, cfg)
            near = _within(panels, o, cfg.range_max)
            r = self._noisy(cast(o, rays.reshape(-1, 3) @ R.T, centres, radii, heights, panels=near), cfg)
            pts = rays * r.reshape(rays.shape[:2])[..., None]
            pts[~np.isfinite(r).reshape(rays.shape[:2])] = np.nan
            out.append(pts)
        return out

    def scan(self, state, t: float, scene: Sequence[Cylinder], panels: Sequence[Panel] = ()) -> np.ndarray:
        """Laser ranges (inf where no return), shape (beams,), at ``laser.angles``."""
        cfg = self.laser
        if cfg is None:
            raise ValueError("this rig has no laser")
        centres, radii, heights = _scene_at(scene, t)
        R, o = self._pose(state, cfg)
        a = cfg.angles
        dirs = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1) @ R.T
        near = _within(panels, o, cfg.range_max)
        return self._noisy(cast(o, dirs, centres, radii, heights, ground=False, panels=near), cfg)


def _within(panels: Sequence[Panel], o, reach: float) -> List[Panel]:
    """The panels some point of which lies within ``reach`` of o in the plane: a farther one returns nothing
    the sensor keeps (returns beyond range_max are dropped), so casting against it is skipped."""
    out = []
    for p in panels:
        ex, ey = p.x2 - p.x1, p.y2 - p.y1
        a = min(max(((o[0] - p.x1) * ex + (o[1] - p.y1) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        if math.hypot(o[0] - p.x1 - a * ex, o[1] - p.y1 - a * ey) <= reach:
            out.append(p)
    return out


def _scene_at(scene: Sequence[Cylinder], t: float):
    if not scene:
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0)
    return (np.array([c.centre(t) for c in scene]), np.array([c.radius for c in scene]),
            np.array([c.height for c in scene]))


def true_h(state, scene: Sequence[Cylinder], t: float, buffer: float) -> float:
    """Ground-truth h: min over cylinders of |p - c(t)| - (radius + buffer) [m]; +inf without any."""
    p = np.asarray(state, dtype=float)[:2]
    return min((float(np.hypot(*(p - c.centre(t)))) - c.radius - buffer for c in scene), default=math.inf)
