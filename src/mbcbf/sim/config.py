"""Simulation settings: frozen dataclasses validated once, read from ``config/sim.yaml``.

Every field's meaning is commented in ``config/sim.yaml``; the defaults here equal that file.
"""
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Tuple

from ..config import REPO_ROOT, FromDict, check_number, load_yaml, overlay_section

ROOT = Path(REPO_ROOT)  # the repository root
CONFIG_DIR = ROOT / "config"
SCENARIO_DIR = CONFIG_DIR / "scenarios"
SIM_YAML = CONFIG_DIR / "sim.yaml"


def _check_number(owner: str, name: str, value, low: float = 0.0, strict: bool = False):
    """mbcbf.config.check_number, whose TypeError for a non-number is a ValueError here (the simulator's settings
    have always raised ValueError for any bad value)."""
    try:
        check_number(owner, name, value, low, strict)
    except TypeError as exc:
        raise ValueError(str(exc)) from None


@dataclass(frozen=True)
class SimConfig(FromDict):
    """Plant and recording options of ``run_episode``."""

    substeps: int = 10
    actuation_lag: float = 0.0
    odom_noise_xy: float = 0.0
    odom_noise_theta: float = 0.0
    stop_at_goal: bool = True
    flow_every: float = 0.5
    walls_as_discs: float = 0.0

    def __post_init__(self):
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or self.substeps < 1:
            raise ValueError(f"SimConfig.substeps must be an integer >= 1; got {self.substeps!r}")
        for name in ("actuation_lag", "odom_noise_xy", "odom_noise_theta", "flow_every", "walls_as_discs"):
            _check_number("SimConfig", name, getattr(self, name))
        if not isinstance(self.stop_at_goal, bool):
            raise ValueError(f"SimConfig.stop_at_goal must be true or false; got {self.stop_at_goal!r}")


@dataclass(frozen=True)
class DriverParams(FromDict):
    """How a scripted driver drives (see ``mbcbf.sim.drivers``)."""

    speed: float = 0.8
    k_heading: float = 2.5
    k_stop: float = 1.0
    margin: float = 0.35
    capture: float = 0.5
    delay: float = 0.2
    noise_v: float = 0.05
    noise_w: float = 0.15
    noise_tau: float = 0.5
    v_max: float = 1.0
    w_max: float = 1.5
    steer_at: float = 0.0
    arrive: float = 0.1

    def __post_init__(self):
        for name in ("speed", "k_heading", "k_stop", "noise_tau", "v_max", "w_max"):
            _check_number("DriverParams", name, getattr(self, name), strict=True)
        for name in ("margin", "capture", "delay", "noise_v", "noise_w", "steer_at", "arrive"):
            _check_number("DriverParams", name, getattr(self, name))


@dataclass(frozen=True)
class LabelConfig(FromDict):
    """Hindsight-label rule (see ``mbcbf.sim.labels``)."""

    horizon: float = 2.0
    every: float = 0.25
    fallback_cost: float = 1.0
    tie_tol: float = 0.02

    def __post_init__(self):
        for name in ("horizon", "every"):
            _check_number("LabelConfig", name, getattr(self, name), strict=True)
        for name in ("fallback_cost", "tie_tol"):
            _check_number("LabelConfig", name, getattr(self, name))


@dataclass(frozen=True)
class BlockedConfig(FromDict):
    """When the filter blocks the driver (see ``mbcbf.sim.blocked.blocked_mask``)."""

    v_des_min: float = 0.3
    speed_max: float = 0.05
    w_des_min: float = 0.5
    yaw_rate_max: float = 0.1
    window: float = 0.2
    net_window: float = 1.0  # a robot dithering in place: net motion over this long [s]; 0 off
    exclude_labels: Tuple = (1,)
    stall_radius: float = 0.25  # the stall (``stalled_longest``): the robot stays this near where it began [m]; 0 off
    stall_heading: float = 0.5  # ... and its heading this close [rad]

    def __post_init__(self):
        for name in ("v_des_min", "speed_max", "w_des_min", "yaw_rate_max", "window"):
            _check_number("BlockedConfig", name, getattr(self, name), strict=True)
        _check_number("BlockedConfig", "net_window", self.net_window)
        _check_number("BlockedConfig", "stall_radius", self.stall_radius)
        _check_number("BlockedConfig", "stall_heading", self.stall_heading, strict=True)
        labels = tuple(self.exclude_labels)
        if any(isinstance(v, bool) or not isinstance(v, int) for v in labels):
            raise ValueError(f"BlockedConfig.exclude_labels must be integers; got {self.exclude_labels!r}")
        object.__setattr__(self, "exclude_labels", labels)


@dataclass(frozen=True)
class EvalConfig(FromDict):
    """``mbcbf eval`` defaults."""

    n: int = 20
    seed: int = 0
    selectors: Tuple = (0, 1, 2, "least-intervention", "oracle")
    duration: float = 25.0

    def __post_init__(self):
        if isinstance(self.n, bool) or not isinstance(self.n, int) or self.n < 1:
            raise ValueError(f"EvalConfig.n must be an integer >= 1; got {self.n!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise ValueError(f"EvalConfig.seed must be an integer; got {self.seed!r}")
        object.__setattr__(self, "selectors", tuple(self.selectors))
        _check_number("EvalConfig", "duration", self.duration, strict=True)


@dataclass(frozen=True)
class DriverMetricsConfig(FromDict):
    """The driver metrics and their intervals (see ``mbcbf.sim.driver_metrics``)."""

    lookahead: float = 1.0
    stride: float = 0.1
    w_turn: float = 0.1
    min_path: float = 0.5
    n_boot: int = 2000
    confidence: float = 0.95
    seed: int = 0

    def __post_init__(self):
        for name in ("lookahead", "stride"):
            _check_number("DriverMetricsConfig", name, getattr(self, name), strict=True)
        for name in ("w_turn", "min_path"):
            _check_number("DriverMetricsConfig", name, getattr(self, name))
        if isinstance(self.n_boot, bool) or not isinstance(self.n_boot, int) or self.n_boot < 1:
            raise ValueError(f"DriverMetricsConfig.n_boot must be an integer >= 1; got {self.n_boot!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise ValueError(f"DriverMetricsConfig.seed must be an integer; got {self.seed!r}")
        _check_number("DriverMetricsConfig", "confidence", self.confidence, strict=True)
        if self.confidence >= 1.0:
            raise ValueError(f"DriverMetricsConfig.confidence must be < 1; got {self.confidence!r}")


@dataclass(frozen=True)
class BuildingConfig(FromDict):
    """The building families (see ``mbcbf.sim.buildings``)."""

    margin: float = 0.45

    def __post_init__(self):
        _check_number("BuildingConfig", "margin", self.margin)


SECTIONS = ("sim", "driver", "labels", "eval", "blocked", "driver_metrics", "buildings")


def _read(path):
    doc = load_yaml(path)
    unknown = sorted(set(doc) - set(SECTIONS))
    if unknown:
        raise ValueError(f"{path}: unknown sections {unknown}; known: {', '.join(SECTIONS)}")
    return doc


def load_blocked(path=SIM_YAML) -> BlockedConfig:
    """The ``blocked`` section of ``config/sim.yaml`` (the blocked-driver metric)."""
    return BlockedConfig.from_dict(_read(path).get("blocked"))


def load_driver_metrics(path=SIM_YAML) -> DriverMetricsConfig:
    """The ``driver_metrics`` section of ``config/sim.yaml`` (what the driver feels, and its intervals)."""
    return DriverMetricsConfig.from_dict(_read(path).get("driver_metrics"))


_BUILDINGS = {}


def load_buildings(path=SIM_YAML, overlay=None) -> BuildingConfig:
    """The ``buildings`` section of ``config/sim.yaml`` (read once per path); ``overlay``: a node-keyed YAML
    (config/scene_building.yaml) whose ``static_obstacles.margin`` -- the clearance the building scene's filter
    keeps from walls, box edges and discs -- is the building families' margin too."""
    key = str(path)
    if key not in _BUILDINGS:
        _BUILDINGS[key] = BuildingConfig.from_dict(_read(path).get("buildings"))
    margin = overlay_section(overlay, "static_obstacles").get("margin") if overlay else None
    return _BUILDINGS[key] if margin is None else dataclasses.replace(_BUILDINGS[key], margin=margin)


def load_sim_yaml(path=SIM_YAML) -> Tuple[SimConfig, DriverParams, LabelConfig, EvalConfig]:
    """The sim, driver, labels and eval sections of ``config/sim.yaml`` (each optional)."""
    doc = _read(path)
    return (SimConfig.from_dict(doc.get("sim")), DriverParams.from_dict(doc.get("driver")),
            LabelConfig.from_dict(doc.get("labels")), EvalConfig.from_dict(doc.get("eval")))
