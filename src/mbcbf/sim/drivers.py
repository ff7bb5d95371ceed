"""Scripted, human-like drivers: ``driver(t, state, scenario) -> (v, w)`` with an intention.

Each intention names the backup controller it wants; that index is the driver's label
(``driver.label(t)``), what a person would press on the ground station:

=============  =====  ==========================================================================
intention      label  what the driver does
=============  =====  ==========================================================================
go-to-goal     0      heads straight for the goal, leaving the obstacles to the filter
pass-left      0      passes every obstacle near its path on the left, then goes to the goal
pass-right     0      the same on the right
go-around      0      passes each obstacle on the side away from its centre (a slalom for two)
stop-near      1      drives up to a point in front of the obstacle and stops there
back-away      2      reverses to a goal behind it, facing the obstacle
change-mind    -      ``first`` until time ``at``, then ``then`` (the label switches at ``at``)
=============  =====  ==========================================================================

Forward intentions steer with a pure-pursuit law, w = k_heading * e (e the heading error to the
current target), |v| = speed * max(cos e, 0), slowed to k_stop * distance near the final target
and (v, w) = 0 within ``arrive`` of it (the driver lets go of the stick there);
back-away does the same with the robot's rear.  With ``steer_at`` > 0 the pass intentions head
for the goal until the robot is within ``steer_at`` of an obstacle's edge (a late steerer).  A
pass point lies ``margin`` beside the obstacle's edge; it counts as passed once the robot is abeam
of the obstacle or within ``capture`` of it.
With ``waypoints`` (a list of [x, y]) the driver first steers through each in turn (a corridor's
middle, a door's middle), then to the goal: a waypoint counts as reached within ``capture`` of it or
once the robot is past it along the leg that leads there; obstacles are passed along the current
leg.  Drivers pass discs only: walls (segments) are left to the filter, and a pass point that
would lie inside a wall's margin is pulled toward the obstacle until it clears the walls (a person
aims for the gap).
The human part: the driver acts on the odometry it saw ``delay`` seconds ago, and adds
Ornstein-Uhlenbeck noise (std noise_v, noise_w, correlation time noise_tau) scaled by how fast it
drives, so that it holds still once stopped.  The noise is seeded by ``reset(seed)``; a driver is a
plain object, so ``copy.deepcopy`` forks it (hindsight labels do).  In change-mind, a
``stop-near`` phase stops in front of the obstacle nearest to the start; the final phase goes to
the scenario's goal.
"""
import math
from collections import deque
from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..geometry import wrap_angle
from ..maps import segment_distance
from ..obstacles import Obstacle, Segment
from .config import DriverParams
from .scenarios import Scenario

LABELS = {"go-to-goal": 0, "pass-left": 0, "pass-right": 0, "go-around": 0, "stop-near": 1, "back-away": 2}
INTENTIONS = tuple(LABELS) + ("change-mind",)
NEAR_PATH = 0.5  # obstacles whose edge lies within margin + this of the path are passed [m]


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 1e-9 else np.array([1.0, 0.0])


class ScriptedDriver:
    """A person with an intention at the pad (see the module docstring)."""

    def __init__(self, intention: str, params: Optional[DriverParams] = None, first: Optional[str] = None,
                 then: Optional[str] = None, at: Optional[float] = None, seed: Optional[int] = None,
                 waypoints: Optional[Sequence[Sequence[float]]] = None,
                 stop_at: Optional[Sequence[float]] = None):
        if intention not in INTENTIONS:
            raise ValueError(f"unknown intention {intention!r}; known: {list(INTENTIONS)}")
        if intention == "change-mind":
            for name, value in (("first", first), ("then", then)):
                if value not in LABELS:
                    raise ValueError(f"change-mind needs '{name}' in {list(LABELS)}; got {value!r}")
            if isinstance(at, bool) or not isinstance(at, (int, float)) or not math.isfinite(at) or at < 0:
                raise ValueError(f"change-mind needs 'at' >= 0 [s]; got {at!r}")
        elif first is not None or then is not None or at is not None:
            raise ValueError(f"first/then/at only apply to change-mind, not {intention!r}")
        self.waypoints = [np.array(_point(w, f"waypoints[{i}]")) for i, w in enumerate(waypoints or [])]
        if stop_at is not None and "stop-near" not in (intention, first, then):
            raise ValueError(f"stop_at only applies to a stop-near driver, not {intention!r}")
        self.stop_at = None if stop_at is None else np.array(_point(stop_at, "stop_at"))
        self.intention = intention
        self.first, self.then, self.at = first, then, at
        self.params = params if params is not None else DriverParams()
        self.reset(seed)

    # ------------------------------------------------------------------ intention and label
    def intention_at(self, t: float) -> str:
        """The intention the driver holds at time t."""
        if self.intention != "change-mind":
            return self.intention
        return self.first if t < self.at else self.then

    def label(self, t: float) -> int:
        """Index of the backup controller the driver's intention wants at time t."""
        return LABELS[self.intention_at(t)]

    def reset(self, seed: Optional[int] = None) -> None:
        """Forget what was seen and restart the noise from ``seed``."""
        self.rng = np.random.default_rng(seed)
        self._seen = deque()  # (t, state, obstacles-at-t) the driver has observed
        self._noise = np.zeros(2)
        self._t_noise = None
        self._passed = set()
        self._steering = set()  # obstacles a late steerer (steer_at > 0) has started to steer round
        self._wp = 0  # index of the next waypoint

    # ------------------------------------------------------------------ the command
    def __call__(self, t: float, state, scenario: Scenario) -> Tuple[float, float]:
        x_seen, t_seen = self._observe(t, np.asarray(state, dtype=float))
        intention = self.intention_at(t)
        first_phase = self.intention == "change-mind" and t < self.at
        target, final = self._target(intention, first_phase, x_seen, t_seen, scenario)
        v, w = self._pursue(x_seen, target, final, reverse=(intention == "back-away"))
        nv, nw = self._noise_step(t) * min(1.0, abs(v) / self.params.speed)
        p = self.params
        return float(np.clip(v + nv, -p.v_max, p.v_max)), float(np.clip(w + nw, -p.w_max, p.w_max))

    def _observe(self, t: float, state: np.ndarray) -> Tuple[np.ndarray, float]:
        """Record (t, state); return what was seen ``delay`` seconds ago (the oldest at the start)."""
        self._seen.append((t, state.copy()))
        while len(self._seen) > 1 and self._seen[1][0] <= t - self.params.delay + 1e-9:
            self._seen.popleft()
        return self._seen[0][1], self._seen[0][0]

    def _noise_step(self, t: float) -> np.ndarray:
        """Ornstein-Uhlenbeck noise on (v, w), stationary std (noise_v, noise_w)."""
        p = self.params
        dt = 0.0 if self._t_noise is None else max(t - self._t_noise, 0.0)
        self._t_noise = t
        a = math.exp(-dt / p.noise_tau)
        sigma = np.array([p.noise_v, p.noise_w])
        if dt == 0.0:
            self._noise = sigma * self.rng.normal(size=2)
        else:
            self._noise = a * self._noise + sigma * math.sqrt(1.0 - a * a) * self.rng.normal(size=2)
        return self._noise

    def _target(self, intention: str, first_phase: bool, x: np.ndarray, t: float,
                sc: Scenario) -> Tuple[np.ndarray, bool]:
        """The point the driver steers at now, and whether it is the final one (slow down there)."""
        all_obstacles = sc.obstacles_at(t)
        walls = [o for o in all_obstacles if isinstance(o, Segment)]
        obstacles = [o if isinstance(o, Obstacle) else None for o in all_obstacles]  # discs keep their index
        discs = [o for o in obstacles if o is not None]
        if intention == "stop-near" and first_phase and (discs or self.stop_at is not None):
            return self._stop_point(sc, discs), True
        start, goal, final = self._leg(x, sc)
        if intention not in ("pass-left", "pass-right", "go-around") or not discs:
            return goal, final
        d = _unit(goal - start)
        perp = np.array([-d[1], d[0]])  # left of the path
        path_len = float(np.dot(goal - start, d))
        order = sorted((j for j, o in enumerate(obstacles) if o is not None),
                       key=lambda j: float(np.dot((obstacles[j].x, obstacles[j].y) - start, d)))
        for j in order:
            o = obstacles[j]
            p_o = np.array([o.x, o.y])
            s, lat = float(np.dot(p_o - start, d)), float(np.dot(p_o - start, perp))
            if j in self._passed or not (0.0 < s < path_len) or abs(lat) > o.radius + self.params.margin + NEAR_PATH:
                continue
            late = self.params.steer_at
            if late > 0 and j not in self._steering:
                if float(np.hypot(*(x[:2] - p_o))) - o.radius > late:
                    return goal, final  # a late steerer heads for the goal until the obstacle is close
                self._steering.add(j)
            side = {"pass-left": 1.0, "pass-right": -1.0}.get(intention, -1.0 if lat > 0 else 1.0)
            point = _clear_of(walls, p_o, side * (o.radius + self.params.margin) * perp)
            if float(np.dot(x[:2] - p_o, d)) > 0.0 or float(np.hypot(*(x[:2] - point))) < self.params.capture:
                self._passed.add(j)  # abeam, beyond, or close enough to the pass point: on to the next
                continue
            return point, False
        return goal, final

    def _leg(self, x: np.ndarray, sc: Scenario) -> Tuple[np.ndarray, np.ndarray, bool]:
        """(start, end, final) of the leg driven now: waypoint to waypoint, the last one to the goal."""
        while self._wp < len(self.waypoints):
            wp = self.waypoints[self._wp]
            prev = self.waypoints[self._wp - 1] if self._wp > 0 else np.array(sc.start[:2])
            beyond = float(np.dot(x[:2] - wp, _unit(wp - prev))) > 0.0
            if not beyond and float(np.hypot(*(x[:2] - wp))) >= self.params.capture:
                return prev, wp, False
            self._wp += 1
        prev = self.waypoints[-1] if self.waypoints else np.array(sc.start[:2])
        return prev, np.array(sc.goal), True

    def stop_point(self, scenario: Scenario, t: float = 0.0) -> Optional[np.ndarray]:
        """Where the stop-near intention means to stop at time t, shape (2,): ``stop_at`` if the spec gives it,
        else in front of the disc nearest the start, as the driver steers (walls are not what it stops at);
        None without either."""
        discs = [o for o in scenario.obstacles_at(t) if isinstance(o, Obstacle)]
        return self._stop_point(scenario, discs) if discs or self.stop_at is not None else None

    def _stop_point(self, sc: Scenario, obstacles) -> np.ndarray:
        """``stop_at``, else in front of the disc nearest the start, ``margin`` from its edge on the start's
        side."""
        if self.stop_at is not None:
            return self.stop_at.copy()
        start = np.array(sc.start[:2])
        o = min(obstacles, key=lambda ob: math.hypot(ob.x - start[0], ob.y - start[1]))
        p_o = np.array([o.x, o.y])
        return p_o + _unit(start - p_o) * (o.radius + self.params.margin)

    def _pursue(self, x: np.ndarray, target: np.ndarray, final: bool, reverse: bool) -> Tuple[float, float]:
        """Pure pursuit of ``target`` with the front (or the rear when reversing)."""
        p = self.params
        delta = target - x[:2]
        dist = float(np.hypot(delta[0], delta[1]))
        heading = x[2] + (math.pi if reverse else 0.0)
        e = wrap_angle(math.atan2(delta[1], delta[0]) - heading)
        if final and dist < p.arrive:
            return 0.0, 0.0  # arrived: hands off the stick (the noise scales with |v|, so it is 0 too)
        speed = p.speed * max(math.cos(e), 0.0)
        if final:
            speed = min(speed, p.k_stop * dist)
        return (-speed if reverse else speed), p.k_heading * e


def _point(value, what: str) -> Tuple[float, float]:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a point [x, y]; got {value!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{what} must be finite; got {value!r}")
    return x, y


def _clear_of(walls, p_o: np.ndarray, offset: np.ndarray, clearance: float = 0.05) -> np.ndarray:
    """p_o + f offset for the largest f in (1, 0.9, ..., 0) whose point keeps ``clearance`` beyond every
    wall's margin; the point with the most room when none does."""
    if not walls:
        return p_o + offset
    best, best_room = p_o + offset, -math.inf
    for f in np.linspace(1.0, 0.0, 11):
        q = p_o + f * offset
        room = min(segment_distance(q, w) - w.margin for w in walls)
        if room >= clearance:
            return q
        if room > best_room:
            best, best_room = q, room
    return best


def make_driver(spec: Optional[Mapping[str, Any]], params: Optional[DriverParams] = None,
                seed: Optional[int] = None) -> ScriptedDriver:
    """A ScriptedDriver from a scenario's ``driver:`` mapping.

    ``spec`` holds ``intention`` (required), ``first``/``then``/``at`` for change-mind, ``waypoints``,
    ``stop_at`` (a stop-near driver's stop point [x, y]; default: in front of the disc nearest the start), ``kind``
    (a family's name for the driver, ignored here), and any
    ``DriverParams`` field, which overrides ``params`` (default: config/sim.yaml's values).
    """
    if not spec or "intention" not in spec:
        raise ValueError(f"a driver spec needs an 'intention' in {list(INTENTIONS)}; got {spec!r}")
    spec = dict(spec)
    intention = spec.pop("intention")
    first, then, at = spec.pop("first", None), spec.pop("then", None), spec.pop("at", None)
    waypoints, stop_at = spec.pop("waypoints", None), spec.pop("stop_at", None)
    spec.pop("kind", None)  # a family's name for this driver (e.g. hold-their-line); for reports only
    base = (params if params is not None else DriverParams()).__dict__
    merged = DriverParams.from_dict({**base, **spec})
    return ScriptedDriver(intention, merged, first=first, then=then, at=at, seed=seed, waypoints=waypoints,
                          stop_at=stop_at)
