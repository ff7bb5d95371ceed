"""Scenarios: a start, obstacles, a goal with its tolerance, a duration, a rate and a driver.

A scenario file (``config/scenarios/*.yaml``) reads::

    name: pass-left
    start: [0.0, 0.0, 0.0]          # x [m], y [m], theta [rad]
    obstacles:                       # mbcbf.Obstacle fields; vx, vy default 0, radius 0.6
      - {x: 4.0, y: 0.0, radius: 0.6}
      - {x: 9.0, y: 0.5, vx: -0.5, radius: 0.7, until: 6.0}  # a person who walks 6 s, then stands (Walker)
      - {x1: 0.0, y1: 1.0, x2: 8.0, y2: 1.0, margin: 0.45}   # or a static mbcbf.obstacles.Segment (a wall)
    map: building                    # optional: a map (mbcbf.maps, config/maps/<name>.yaml) adds its obstacles
    goal: [8.0, 0.0]                 # x, y [m]
    tolerance: 0.3                   # goal reached when |p - goal| <= tolerance [m]
    duration: 25.0                   # [s]
    rate: 50.0                       # control rate [Hz]
    driver: {intention: pass-left}   # mbcbf.sim.drivers.make_driver spec (optional)

``random_scenario(rng)`` draws one of the same kinds with jittered geometry, for ``mbcbf eval``.
"""
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..config import load_yaml
from ..maps import clearance, load_map, segment_distance
from ..obstacles import Obstacle, Segment
from .config import SCENARIO_DIR

KNOWN_KEYS = ("name", "start", "obstacles", "map", "goal", "tolerance", "duration", "rate", "driver")
SEGMENT_KEYS = ("x1", "y1", "x2", "y2", "margin")


def _floats(value, n: int, what: str) -> Tuple[float, ...]:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be {n} numbers; got {value!r}") from None
    if len(out) != n or not all(math.isfinite(v) for v in out):
        raise ValueError(f"{what} must be {n} finite numbers; got {value!r}")
    return out


@dataclass(frozen=True)
class Walker(Obstacle):
    """A person: a disc that moves at constant velocity until time ``until`` [s], then stands (a person stops at
    a wall instead of walking through it).  ``at(t)`` gives the plain Obstacle the filter sees at t (velocity 0
    once it stands); the filter's own prediction stays constant velocity."""

    until: float = math.inf

    def __post_init__(self):
        super().__post_init__()
        if not (self.until >= 0.0):  # NaN too
            raise ValueError(f"Walker.until must be >= 0 [s] (inf: never stops); got {self.until!r}")

    def at(self, t: float) -> Obstacle:
        if t < self.until:
            return Obstacle(self.x + self.vx * t, self.y + self.vy * t, self.vx, self.vy, self.radius)
        return Obstacle(self.x + self.vx * self.until, self.y + self.vy * self.until, 0.0, 0.0, self.radius)

    def to_dict(self) -> dict:
        d = super().to_dict()
        if math.isfinite(self.until):
            d["until"] = self.until
        return d


WALL_STEP = 0.02  # [s]: time step of the search for when a walking person reaches a wall
WALL_GAP = 0.02  # [m]: a person stops with this much between their body and the wall


def walk_until(x: float, y: float, vx: float, vy: float, radius: float, walls: Sequence[Segment],
               duration: float, discs: Sequence[Tuple[float, float, float]] = ()) -> float:
    """When a person at (x, y) walking at (vx, vy) stops because their body (``radius``: physical, not the
    filter's margin) comes within WALL_GAP of a wall or box edge, or of a standing disc's body (``discs``: (x, y,
    physical radius) of stools, table legs, people who stand) [s]: inf when that does not happen within
    ``duration`` or they stand."""
    if vx == 0.0 and vy == 0.0:
        return math.inf
    for t in np.arange(0.0, duration + WALL_STEP, WALL_STEP):
        p = (x + vx * t, y + vy * t)
        if any(segment_distance(p, w) <= radius + WALL_GAP for w in walls) \
                or any(math.hypot(p[0] - cx, p[1] - cy) <= radius + r + WALL_GAP for cx, cy, r in discs):
            return float(max(t - WALL_STEP, 0.0))
    return math.inf


@dataclass(frozen=True)
class Scenario:
    """One simulated task; obstacles (discs and static segments) are given at t = 0; discs move at constant
    velocity.  ``map`` is the mbcbf.maps.Map the walls came from, if any (for the simulated sensors and the plots)."""

    start: Tuple[float, float, float]
    obstacles: Sequence[Obstacle]
    goal: Tuple[float, float]
    tolerance: float = 0.3
    duration: float = 25.0
    rate: float = 50.0
    name: str = "scenario"
    driver: Optional[Mapping[str, Any]] = field(default=None, compare=False)
    check_start: bool = field(default=True, compare=False, repr=False)  # False only for recorded runs
    map: Any = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "start", _floats(self.start, 3, "start"))
        object.__setattr__(self, "goal", _floats(self.goal, 2, "goal"))
        obstacles = tuple(self.obstacles)
        for i, o in enumerate(obstacles):
            if not isinstance(o, (Obstacle, Segment)):
                raise TypeError(f"obstacles[{i}] must be an mbcbf.Obstacle or Segment; got {type(o).__name__}")
        object.__setattr__(self, "obstacles", obstacles)
        for name in ("tolerance", "duration", "rate"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"scenario {self.name!r}: {name} must be finite and > 0; got {value!r}")
        if self.check_start and self.map is not None:
            self.map.check_free(self.start, f"scenario {self.name!r}: the start")
        if self.check_start and clearance(self.start, obstacles) <= 0.0:
            raise ValueError(f"scenario {self.name!r}: the start {self.start} lies inside an obstacle")
        if self.driver is not None and not isinstance(self.driver, Mapping):
            raise ValueError(f"scenario {self.name!r}: driver must be a mapping; got {self.driver!r}")

    @property
    def dt(self) -> float:
        """Control period 1 / rate [s]."""
        return 1.0 / self.rate

    @property
    def n_steps(self) -> int:
        return int(round(self.duration * self.rate))

    def obstacles_at(self, t: float) -> List[Union[Obstacle, Segment]]:
        """The obstacles at time t (constant-velocity motion; segments do not move)."""
        return [o.at(t) for o in self.obstacles]

    def to_dict(self) -> Dict[str, Any]:
        d = {"name": self.name, "start": list(self.start), "obstacles": [o.to_dict() for o in self.obstacles],
             "goal": list(self.goal), "tolerance": self.tolerance, "duration": self.duration, "rate": self.rate}
        if self.driver is not None:
            d["driver"] = dict(self.driver)
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], name: str = "scenario") -> "Scenario":
        """Build from a mapping laid out as the YAML files; unknown keys are rejected by name."""
        if not isinstance(data, Mapping):
            raise ValueError(f"a scenario must be a mapping; got {type(data).__name__}")
        unknown = sorted(set(data) - set(KNOWN_KEYS))
        if unknown:
            raise ValueError(f"scenario {name!r}: unknown keys {unknown}; known: {list(KNOWN_KEYS)}")
        for key in ("start", "goal"):
            if key not in data:
                raise ValueError(f"scenario {name!r}: '{key}' is missing")
        obstacles: List[Union[Obstacle, Segment]] = []
        for i, o in enumerate(data.get("obstacles") or []):
            if not isinstance(o, Mapping):
                raise ValueError(f"scenario {name!r}: obstacles[{i}] must be a mapping of x, y, vx, vy, radius "
                                 f"(a disc) or x1, y1, x2, y2, margin (a segment)")
            kind = Segment if set(o) & set(SEGMENT_KEYS[:4]) else Walker if "until" in o else Obstacle
            try:
                obstacles.append(kind(**{k: float(v) for k, v in o.items()}))
            except (TypeError, ValueError) as err:
                raise ValueError(f"scenario {name!r}: obstacles[{i}]: {err}") from None
        kwargs = {k: data[k] for k in ("tolerance", "duration", "rate", "driver") if k in data}
        the_map = load_map(data["map"]) if data.get("map") is not None else None
        if the_map is not None:
            obstacles += the_map.obstacles()
        return cls(start=data["start"], obstacles=obstacles, goal=data["goal"], name=str(data.get("name", name)),
                   map=the_map, **kwargs)


def scenario_path(name_or_path: Union[str, Path]) -> Path:
    """A YAML path as given, or ``config/scenarios/<name>.yaml`` for a bare scenario name."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    return SCENARIO_DIR / f"{name_or_path}.yaml"


def load_scenario(name_or_path: Union[str, Path]) -> Scenario:
    """Read a scenario YAML (a path, or a name under config/scenarios/)."""
    path = scenario_path(name_or_path)
    if not path.is_file():
        known = sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))
        raise ValueError(f"no scenario file {path}; bundled scenarios: {known}")
    return Scenario.from_dict(load_yaml(path), name=path.stem)


def bundled_scenarios() -> List[str]:
    """Names of the scenarios under config/scenarios/."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


# ------------------------------------------------------------------------- random scenarios
RANDOM_KINDS = ("pass-left", "pass-right", "go-around", "approach-and-stop", "reverse-away", "moving-obstacle",
                "change-mind")


def random_scenario(rng: np.random.Generator, duration: float = 25.0, kind: Optional[str] = None,
                    radius: Tuple[float, float] = (0.5, 0.8)) -> Scenario:
    """A scenario of a random kind (or ``kind``) with jittered geometry, in the frame of the start.

    The robot starts at the origin heading along +x (heading jitter +-0.15 rad); obstacles have radius
    ``radius`` (default 0.5..0.8 m) and lie 3..5 m ahead.  The driver's seed is not part of the scenario.
    """
    kind = kind if kind is not None else RANDOM_KINDS[int(rng.integers(len(RANDOM_KINDS)))]
    if kind not in RANDOM_KINDS:
        raise ValueError(f"unknown random scenario kind {kind!r}; known: {list(RANDOM_KINDS)}")
    u = rng.uniform
    start = (0.0, 0.0, u(-0.15, 0.15))
    d, r, off = u(3.0, 5.0), u(*radius), u(-0.3, 0.3)
    obstacle = Obstacle(d, off, radius=r)
    goal = (2.0 * d + u(-0.5, 0.5), u(-0.5, 0.5))
    driver: Dict[str, Any] = {"intention": kind}
    obstacles = [obstacle]
    if kind == "go-around":
        second = Obstacle(d + u(2.5, 3.5), -math.copysign(u(0.3, 0.8), off), radius=u(*radius))
        obstacles = [obstacle, second]
        goal = (second.x + u(2.5, 4.0), u(-0.5, 0.5))
    elif kind == "approach-and-stop":
        obstacle = Obstacle(d, u(-0.1, 0.1), radius=r)
        obstacles = [obstacle]
        goal = (d - r - u(0.3, 0.6), 0.0)
        driver = {"intention": "stop-near"}
    elif kind == "reverse-away":
        gap = u(0.25, 0.5)
        obstacle = Obstacle(r + gap, u(-0.1, 0.1), radius=r)
        obstacles = [obstacle]
        goal = (-u(2.0, 3.5), u(-1.0, 1.0))
        driver = {"intention": "back-away"}
    elif kind == "moving-obstacle":
        speed = u(0.2, 0.5)
        t_cross = d / 0.8
        side = 1.0 if rng.random() < 0.5 else -1.0
        obstacles = [Obstacle(d, -side * speed * t_cross + off, vy=side * speed, radius=r)]
        driver = {"intention": "go-to-goal"}
    elif kind == "change-mind":
        first, then = ("stop-near", "pass-left") if rng.random() < 0.5 else ("pass-left", "pass-right")
        driver = {"intention": "change-mind", "first": first, "then": then, "at": float(u(1.5, 3.5))}
    return Scenario(start=start, obstacles=obstacles, goal=goal, duration=duration, name=f"random-{kind}",
                    driver=driver)
