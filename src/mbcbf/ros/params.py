"""Param-server values -> config dataclasses and obstacles (no rospy here).

A node reads its private namespace once (``rospy.get_param("~")``, a dict) and hands the dict
to these functions, which reject unknown keys and bad values by name.
"""
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Type, TypeVar

from ..config import (
    FilterConfig,
    FromDict,
    check_number,
    from_mapping,
    goal_horizon,
    load_yaml,
    moved_goal_horizon,
    repo_path,
)
from ..obstacles import Obstacle
from .bridge import source_list
from .frames import BaseInImu

T = TypeVar("T")
OBSTACLE_KEYS = ("x", "y", "vx", "vy", "radius")
BASE_IN_IMU = "/base_in_imu"  # the one place of the odometry-child-frame -> base_link pose (config/robot.yaml)
FILTER_OBSTACLE_SOURCES = "/safety_filter/obstacle_sources"  # the filter's sources; its readers draw/learn the same
FILTER_CONFIG = "/safety_filter/filter"  # the running filter's FilterConfig (config/default.yaml's filter section)
DEFAULT_OBSTACLE_SOURCES = ("/static_obstacles", "/obstacle_tracker")  # mbcbf.ros.safety.LoopConfig's default


def obstacle_sources(own: Any, filters: Any, where: str) -> Tuple[str, ...]:
    """A node's obstacle_sources: its own param if set, else the filter's (FILTER_OBSTACLE_SOURCES), else the
    default; ValueError naming ``where`` on a bad list."""
    value = own if own is not None else filters if filters is not None else DEFAULT_OBSTACLE_SOURCES
    return source_list(f"{where} obstacle_sources", value)


def base_in_imu(value: Optional[Mapping[str, Any]]) -> BaseInImu:
    """The BaseInImu of the global param BASE_IN_IMU (identity when absent): every node reads it."""
    if value is not None and not isinstance(value, Mapping):
        raise ValueError(f"param '{BASE_IN_IMU}' must be a mapping {{xyz, quaternion}}; got {value!r}")
    return BaseInImu.from_dict(dict(value or {}))


def section(params: Mapping[str, Any], name: str) -> dict:
    """``params[name]`` as a dict ({} when absent); ValueError when it is not a mapping."""
    value = params.get(name, {})
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"param '{name}' must be a mapping; got {value!r}")
    return dict(value)


def dataclass_from(cls: Type[T], params: Mapping[str, Any], ignore: Sequence[str] = ()) -> T:
    """Build the dataclass ``cls`` from the matching keys of ``params``.

    Keys of ``params`` that are neither fields of ``cls`` nor listed in ``ignore`` raise ValueError
    (a typo in a YAML must not silently fall back to a default).
    """
    return from_mapping(cls, params, ignore=ignore, what="params")


def filter_config(params: Mapping[str, Any]) -> FilterConfig:
    """The FilterConfig in the ``filter`` section (loaded from config/default.yaml)."""
    return FilterConfig.from_dict(section(params, "filter"))


def filter_goal_horizon(filters: Optional[Mapping[str, Any]]) -> float:
    """T_g [s] of the driver's intermediate goal x_g: filter.unblock.horizon of the running filter's params
    (the param FILTER_CONFIG, passed in as ``filters``), else of config/default.yaml (``filters`` None)."""
    if filters is None:
        return goal_horizon()
    if not isinstance(filters, Mapping):
        raise ValueError(f"param '{FILTER_CONFIG}' must be a mapping; got {filters!r}")
    return FilterConfig.from_dict(filters).goal_horizon


def refuse_goal_horizon(node_params: Mapping[str, Any], node: str) -> None:
    """ValueError naming where it moved when a node's params still set ``goal_horizon`` (config/ground.yaml's
    markers section did): x_g's horizon is the filter's filter.unblock.horizon only."""
    if "goal_horizon" in node_params:
        raise moved_goal_horizon(f"param ~goal_horizon of {node} (config/ground.yaml, section {node})")


def obstacle(item: Mapping[str, Any], where: str = "obstacle") -> Obstacle:
    """One obstacle from {x, y[, vx, vy, radius]}."""
    if not isinstance(item, Mapping):
        raise ValueError(f"{where} must be a mapping with keys {OBSTACLE_KEYS}; got {item!r}")
    unknown = sorted(set(item) - set(OBSTACLE_KEYS))
    if unknown or "x" not in item or "y" not in item:
        raise ValueError(f"{where} needs x, y and optionally vx, vy, radius; got {dict(item)!r}")
    try:
        return Obstacle(**{k: float(v) for k, v in item.items()})
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from exc


def obstacles(items: Optional[Sequence[Mapping[str, Any]]], where: str = "static_obstacles") -> List[Obstacle]:
    """A list of obstacles from a YAML list of {x, y, vx, vy, radius}."""
    if items is None:
        return []
    if isinstance(items, Mapping) or isinstance(items, str):
        raise ValueError(f"{where} must be a list of {{x, y, vx, vy, radius}}; got {items!r}")
    return [obstacle(item, f"{where}[{i}]") for i, item in enumerate(items)]


@dataclass(frozen=True)
class StaticObstaclesConfig(FromDict):
    """nodes/static_obstacles' params (config/perception.yaml, section static_obstacles; launch/robot.launch)."""

    rate: float = 5.0  # [Hz] publish rate of the (latched) array
    frame_id: str = "global"  # the filter's frame; a map in another frame is refused
    obstacles: Optional[Sequence[Mapping[str, Any]]] = None  # [{x, y, vx, vy, radius}]; empty: obstacles_from
    obstacles_from: str = "/safety_filter/static_obstacles"  # the param whose list is published ("" = none)
    map: str = ""  # a map YAML (a path or a name under config/maps/; "" = none)
    margin: Optional[float] = None  # [m] overrides the map's margin (None: the map's)
    walls_as_discs: float = 0.0  # [m] > 0: every segment as discs this far apart (0 = segments)

    def __post_init__(self):
        check_number("static_obstacles", "rate", self.rate, strict=True)
        check_number("static_obstacles", "walls_as_discs", self.walls_as_discs)
        if self.margin is not None:
            check_number("static_obstacles", "margin", self.margin)
        for name in ("frame_id", "obstacles_from", "map"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(f"static_obstacles.{name} must be a string; got {getattr(self, name)!r}")


INTENTION_YAML = repo_path("config", "intention.yaml")  # launch/robot.launch loads it whole into ~ (for ~predictor)
ON_MISSING_MODEL = ("least-intervention", "hold")


@dataclass(frozen=True)
class IntentionNodeConfig(FromDict):
    """nodes/intention_node's params (config/robot.yaml, section intention_node; ~predictor from
    config/intention.yaml, whose other sections are in its namespace too and are ignored: ``intention_node``)."""

    model_path: str = ""  # the trained intention model file (set by the launch files)
    cmd_timeout: float = 0.5  # [s] no desired command for this long -> u_des = 0 in the features
    on_missing_model: str = "least-intervention"  # no usable model: request least-intervention (-1), or "hold"
    obstacle_sources: Optional[Sequence[str]] = None  # None: the filter's (/safety_filter/obstacle_sources)
    predictor: Optional[Mapping[str, Any]] = None  # the switching law (intention.config.PredictorConfig); {} if absent

    def __post_init__(self):
        if not isinstance(self.model_path, str):
            raise TypeError(f"intention_node.model_path must be a path; got {self.model_path!r}")
        check_number("intention_node", "cmd_timeout", self.cmd_timeout, strict=True)
        object.__setattr__(self, "predictor", section({"predictor": self.predictor}, "predictor"))  # a mapping
        if self.on_missing_model not in ON_MISSING_MODEL:
            raise ValueError(f"intention_node: on_missing_model must be one of {ON_MISSING_MODEL}; "
                             f"got {self.on_missing_model!r}")


def intention_node(node_params: Mapping[str, Any], intention_yaml: str = INTENTION_YAML) -> IntentionNodeConfig:
    """IntentionNodeConfig from the node's namespace: its own keys, plus the sections of ``intention_yaml``
    (ignored, but for predictor); any other key raises ValueError naming it."""
    return dataclass_from(IntentionNodeConfig, node_params, ignore=tuple(load_yaml(intention_yaml)))
