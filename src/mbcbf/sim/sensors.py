"""Simulated depth cameras and laser: rays cast against the scene's vertical cylinders, walls and the ground.

The rig follows the paper's robot: three depth cameras (about 87 x 58 degrees each, 30 Hz) on the
base, yawed to cover 261 degrees, and optionally a planar laser.  Each sensor has a mount (x, y, z,
yaw) in the robot's base frame.  A camera frame is an optical frame (z forward, x right, y down), as
RealSense drivers publish; the laser frame is x forward, y left.

The scene (cylinders, wall panels) and the ray casting against it are mbcbf.sim.scene (its names are
importable from here too).
Range noise is Gaussian along the ray, std ``noise + noise_quadratic r^2`` (stereo depth error grows
with the square of the range); a ``dropout`` fraction of the returns is lost (NaN in a cloud, inf in
a scan), and so is anything outside [range_min, range_max].
"""
import math
from dataclasses import dataclass, field
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..config import FromDict, check_number
from .scene import Cylinder, Panel, cast, cylinders_from_map, panels_from_map, panels_within, scene_arrays, true_h

__all__ = ["OPTICAL", "CameraConfig", "LaserConfig", "three_cameras", "mount_rotation", "quaternion_from_matrix",
           "camera_rays", "SensorRig", "SimSensorsConfig", "Cylinder", "Panel", "cast", "cylinders_from_map",
           "panels_from_map", "true_h"]

# Optical frame axes in the sensor's body-like frame (x forward, y left, z up): columns are the
# optical x (right), y (down) and z (forward) axes.
OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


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
        centres, radii, heights = scene_arrays(scene, t)
        out = []
        for cfg, rays in zip(self.cameras, self._rays):
            R, o = self._pose(state, cfg)
            near = panels_within(panels, o, cfg.range_max)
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
        centres, radii, heights = scene_arrays(scene, t)
        R, o = self._pose(state, cfg)
        a = cfg.angles
        dirs = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1) @ R.T
        near = panels_within(panels, o, cfg.range_max)
        return self._noisy(cast(o, dirs, centres, radii, heights, ground=False, panels=near), cfg)


def _mappings(name: str, value: Any) -> Tuple[Mapping[str, Any], ...]:
    if value is None:
        return ()
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)) \
            or not all(isinstance(v, Mapping) for v in value):
        raise ValueError(f"sim_sensors.{name} must be a list of mappings; got {value!r}")
    return tuple(value)


@dataclass(frozen=True)
class SimSensorsConfig(FromDict):
    """nodes/sim_sensors' params (config/perception.yaml, section sim_sensors, where each is explained)."""

    rate: float = 30.0  # [Hz] camera frames per second
    scan_rate: float = 10.0  # [Hz] laser scans per second (only with a laser)
    base_frame: str = "base_link"  # the sensors' mounts are in this frame
    seed: int = 0  # noise and dropout seed
    camera_defaults: Optional[Mapping[str, Any]] = None  # CameraConfig keys every camera gets (its own override)
    cameras: Sequence[Mapping[str, Any]] = ()  # CameraConfig mappings
    laser: Optional[Mapping[str, Any]] = None  # a LaserConfig mapping; None or {} = no laser
    scene: Sequence[Mapping[str, Any]] = ()  # Cylinder mappings (positions at the node's start)
    map: str = ""  # a map YAML whose walls, boxes and discs are seen too ("" = none)

    def __post_init__(self):
        check_number("sim_sensors", "rate", self.rate, strict=True)
        check_number("sim_sensors", "scan_rate", self.scan_rate, strict=True)
        check_number("sim_sensors", "seed", self.seed, integer=True)
        for name in ("base_frame", "map"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"sim_sensors.{name} must be a string; got {getattr(self, name)!r}")
        for name in ("camera_defaults", "laser"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), Mapping):
                raise ValueError(f"sim_sensors.{name} must be a mapping; got {getattr(self, name)!r}")
        object.__setattr__(self, "cameras", _mappings("cameras", self.cameras))
        object.__setattr__(self, "scene", _mappings("scene", self.scene))

    def camera_configs(self) -> List["CameraConfig"]:
        """One CameraConfig per camera: camera_defaults, overridden by the camera's own keys."""
        return [CameraConfig.from_dict({**(self.camera_defaults or {}), **cam}) for cam in self.cameras]

    def laser_config(self) -> Optional["LaserConfig"]:
        return LaserConfig.from_dict(self.laser) if self.laser else None
