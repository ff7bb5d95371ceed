"""The safety-filter loop behind nodes/safety_filter, as plain Python (no rospy).

Inputs arrive with their times (seconds on the ROS clock); :meth:`SafetyLoop.step` turns the
latest of them into one safe command through the core :class:`~mbcbf.Supervisor`:

- odometry missing or older than ``odom_timeout`` -> u = 0 and ``stop_reason`` says why
  (:class:`~mbcbf.reasons.StopReason`, with ``stop_detail``); an
  input's time is min(header stamp, receipt time), so a stamp in the future cannot keep it fresh;
- finite but absurd values (beyond :class:`~mbcbf.ros.inputs.InputLimits`) raise ValueError like
  NaN does: the node drops the message and logs it;
- no desired command for ``cmd_timeout`` -> u_des = 0 (the desired command is never passed on
  unfiltered: it always goes through the filter);
- obstacles come from sources (:class:`ObstacleSources`, docs/obstacle-sources.md): the filter keeps
  the latest array of each publisher in ``obstacle_sources`` (the map, the tracker) and uses their
  union, each moved with its velocity from its own stamp to the odometry time; an array from any
  other publisher is refused (:class:`~mbcbf.ros.bridge.Refused`), and no source's array removes
  another's obstacles.  An empty array is a source that sees nothing; silence is staleness: with
  ``obstacles_timeout`` > 0, a source that sent an array and then none for that long, no array
  from any source yet, or none yet from a source in ``required_obstacle_sources`` -> u = 0
  (``StopReason.STALE_OBSTACLES``, the source in ``stop_detail``).  The static obstacles from the params
  are added (``apply_static_obstacles``);
- the requested backup (intention node) older than ``request_timeout`` -> ``request=None``: the
  supervisor keeps the backup it last chose safely (a dead intention node changes nothing);
- with ``label_override`` a driver's label is the request for ``label_hold`` seconds;
- with ``least_intervention`` every step uses the least-intervention selector instead.
"""
import math
from dataclasses import dataclass, field, replace
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from ..config import check_number
from ..filter import BackupFilter, FilterResult
from ..obstacles import Obstacle, Segment, barrier
from ..reasons import StopReason
from ..supervisor import LEAST_INTERVENTION, Supervisor
from .bridge import ANY_SOURCE, source_list
from .inputs import InputLimits, receipt_stamp
from .params import DEFAULT_OBSTACLE_SOURCES
from .sources import ObstacleSources

# The wire's -1 for LEAST_INTERVENTION is converted only in mbcbf.ros.conversions (request_from_wire/_to_wire).


@dataclass(frozen=True)
class LoopConfig:
    """Timing and selection params of the filter node (config/robot.yaml, section safety_filter)."""

    rate: float = 50.0  # control rate [Hz]
    odom_timeout: float = 0.2  # odometry older than this -> stop [s]
    cmd_timeout: float = 0.5  # no desired command for this long -> u_des = 0 [s]
    request_timeout: float = 1.0  # requested backup older than this -> keep the active backup [s]
    label_override: bool = False  # a driver's label overrides the requested backup
    label_hold: float = 3.0  # how long a label overrides the request [s]
    least_intervention: bool = False  # ignore requests; pick the least-intervention backup each step
    initial_backup: int = 0  # backup active at start
    flow_every: int = 1  # publish the backup flows every this many steps
    frame_id: str = "global"  # frame of the odometry, obstacles and flows
    apply_static_obstacles: bool = True  # merge ~static_obstacles here; false when one publisher puts them on the topic
    obstacles_timeout: float = 0.0  # a source silent for this long (or none heard yet) -> stop [s]; 0: off
    obstacle_sources: Tuple[str, ...] = DEFAULT_OBSTACLE_SOURCES  # callerids taken ('*': any)
    required_obstacle_sources: Tuple[str, ...] = ()  # no step drives before each of these has sent an array
    step_burst: float = 2.0  # steps saved for jittered odometry (mbcbf.ros.pacing.StepPacer) [steps]

    def __post_init__(self):
        for name in ("rate", "odom_timeout", "cmd_timeout", "request_timeout", "label_hold"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"LoopConfig.{name} must be a finite number > 0; got {value!r}")
        for name in ("obstacles_timeout",):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
                raise ValueError(f"LoopConfig.{name} must be a finite number >= 0; got {value!r}")
        check_number("LoopConfig", "step_burst", self.step_burst, low=1.0)
        for name in ("initial_backup", "flow_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < (1 if name == "flow_every" else 0):
                raise ValueError(f"LoopConfig.{name} must be an integer >= {int(name == 'flow_every')}; got {value!r}")
        for name in ("label_override", "least_intervention", "apply_static_obstacles"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"LoopConfig.{name} must be true or false; got {getattr(self, name)!r}")
        object.__setattr__(self, "obstacle_sources", source_list("LoopConfig.obstacle_sources",
                                                                 self.obstacle_sources))
        object.__setattr__(self, "required_obstacle_sources", source_list(
            "LoopConfig.required_obstacle_sources", self.required_obstacle_sources, empty=True))
        if ANY_SOURCE in self.required_obstacle_sources:
            raise ValueError("LoopConfig.required_obstacle_sources lists node names; '*' is not one")
        if ANY_SOURCE not in self.obstacle_sources:
            missing = sorted(set(self.required_obstacle_sources) - set(self.obstacle_sources))
            if missing:
                raise ValueError(f"LoopConfig.required_obstacle_sources {missing} are not in obstacle_sources "
                                 f"{list(self.obstacle_sources)}: their arrays would be refused")


@dataclass
class StepOutput:
    """One step: the safe command and what produced it."""

    u: np.ndarray  # safe command [v, w], shape (2,)
    u_des: np.ndarray  # desired command used, shape (2,)
    stamp: float  # odometry time the step refers to (now when stopped without odometry) [s]
    requested: int  # backup requested this step (the active one when none or least-intervention)
    active: int  # backup in use after the step
    h: float  # h(x) at the odometry state (nan without odometry)
    stop_reason: StopReason = StopReason.NONE  # NONE ("") while filtering; else why u = 0
    result: Optional[FilterResult] = None  # the core's result (StopReason.NONE only)
    obstacles: List[Obstacle] = field(default_factory=list)  # obstacles at the odometry time
    stop_detail: str = ""  # what the reason leaves open: the stale source, the exception's text

    @property
    def stop_text(self) -> str:
        """``"<reason>"`` or ``"<reason>: <detail>"`` (SafetyStatus.stop_reason, the logs); "" while filtering."""
        return self.stop_reason.text(self.stop_detail)


def _finite(name: str, values, shape) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be {shape[0]} finite numbers; got {values!r}")
    return arr


class SafetyLoop:
    """Latest inputs + Supervisor -> one safe command per :meth:`step`."""

    def __init__(self, supervisor: Supervisor, config: LoopConfig, static_obstacles: Sequence[Obstacle] = (),
                 limits: InputLimits = InputLimits()):
        supervisor.filter._check_index(config.initial_backup)
        self.limits = limits
        supervisor.active = config.initial_backup
        self.supervisor = supervisor
        self.config = config
        self.obstacles = ObstacleSources(static_obstacles if config.apply_static_obstacles else (),
                                         config.obstacle_sources, config.obstacles_timeout,
                                         config.required_obstacle_sources)
        self.n_backups = supervisor.filter.n_backups
        self._state = None  # (state (3,), stamp)
        self._u_des = None  # (u (2,), time)
        self._request = None  # (index, time)
        self._label = None  # (index, time)

    # ------------------------------------------------------------ inputs (ValueError on bad values)
    def on_odom(self, state, stamp: float, received: Optional[float] = None) -> float:
        """Odometry stamped ``stamp`` that arrived at ``received`` [s]; returns how far the stamp was ahead."""
        x = _finite("state", state, (3,))
        self.limits.check_pose("odometry", x[0], x[1])
        stamp, ahead = receipt_stamp(float(stamp), float(stamp if received is None else received))
        self._state = (x, stamp)
        return ahead

    def on_desired(self, u, t: float):
        u = _finite("u_des", u, (2,))
        self.limits.check_command("desired command", u)
        self._u_des = (u, float(t))

    def on_obstacles(self, obstacles: Sequence, stamp: float, received: Optional[float] = None,
                     source: Optional[str] = None, checked: bool = False) -> float:
        """Obstacles seen at ``stamp`` that arrived at ``received`` [s] from publisher ``source`` (None: this
        process); returns how far the stamp was ahead.  Refused from a publisher not in obstacle_sources.
        ``checked``: decoded by mbcbf.ros.conversions against these same ``limits`` (not checked twice)."""
        self.obstacles.check(source)  # before any work on a stranger's array
        if not checked:
            for i, o in enumerate(obstacles):
                if isinstance(o, Obstacle):
                    self.limits.check_obstacle(f"obstacle {i}", o.x, o.y, o.vx, o.vy, o.radius)
        received = float(stamp if received is None else received)
        stamp, ahead = receipt_stamp(float(stamp), received)
        self.obstacles.update(obstacles, stamp, received, source)
        return ahead

    def on_request(self, index: Union[int, str], t: float):
        """A backup index, or LEAST_INTERVENTION (the core's request) for the least-intervention selector."""
        if index == LEAST_INTERVENTION:
            self._request = (LEAST_INTERVENTION, float(t))
            return
        self._request = (self._index("requested backup", index), float(t))

    def on_label(self, index: int, t: float):
        self._label = (self._index("label", index), float(t))

    def _index(self, what: str, index) -> int:
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < self.n_backups:
            raise ValueError(f"{what} must be a backup index in 0..{self.n_backups - 1}; got {index!r}")
        return int(index)

    # ------------------------------------------------------------ the step
    def desired(self, now: float) -> np.ndarray:
        """The latest desired command, or zero when none came for ``cmd_timeout``, shape (2,)."""
        if self._u_des is None or now - self._u_des[1] > self.config.cmd_timeout:
            return np.zeros(2)
        return self._u_des[0]

    def request(self, now: float) -> Optional[Union[int, str]]:
        """What to ask the supervisor for: a label, a fresh request, least-intervention or None (keep)."""
        c = self.config
        if c.least_intervention:
            return LEAST_INTERVENTION
        if c.label_override and self._label is not None and now - self._label[1] <= c.label_hold:
            return self._label[0]
        if self._request is not None and now - self._request[1] <= c.request_timeout:
            return self._request[0]
        return None

    def step(self, now: float) -> StepOutput:
        """One control step at ROS time ``now`` [s]."""
        u_des, request = self.desired(now), self.request(now)
        if self._state is None:
            return self._stop(StopReason.NO_ODOMETRY, now, u_des, request, math.nan, [])
        state, stamp = self._state
        try:
            obstacles = self.obstacles.at(stamp)
            packed = self.obstacles.packed_at(stamp)  # the same obstacles, packed once per array (issue 20)
            h = barrier(state, packed, footprint=self.supervisor.filter.config.footprint)  # the filter's own h(x)
        except (ValueError, TypeError, ArithmeticError) as exc:
            return self._stop(StopReason.FILTER_ERROR, stamp, u_des, request, math.nan, [], str(exc))
        if now - stamp > self.config.odom_timeout:
            return self._stop(StopReason.STALE_ODOMETRY, stamp, u_des, request, h, obstacles)
        stale = self.obstacles.stale(now)
        if stale:  # a dead or silent source: what it saw last is no longer the world
            return self._stop(StopReason.STALE_OBSTACLES, stamp, u_des, request, h, obstacles, stale)
        try:
            res = self.supervisor.step(state, u_des, packed, request, t=now)  # the law's hold on the ROS clock
        except (ValueError, TypeError, ArithmeticError) as exc:  # defined failure: stop and say why
            return self._stop(StopReason.FILTER_ERROR, stamp, u_des, request, h, obstacles, str(exc))
        return StepOutput(res.u, u_des, stamp, res.requested, res.backup, h, StopReason.NONE, res, obstacles)

    def _stop(self, reason: StopReason, stamp, u_des, request, h, obstacles, detail: str = "") -> StepOutput:
        active = self.supervisor.active
        requested = request if isinstance(request, int) else active
        return StepOutput(np.zeros(2), u_des, stamp, requested, active, h, StopReason(reason), None, obstacles,
                          str(detail))


def warm_up(filt: BackupFilter, config: LoopConfig, static_obstacles: Sequence = (),
            limits: InputLimits = InputLimits()) -> None:
    """Take every compiled path a step can take once, before the node subscribes: numba compiles a kernel on
    its first call (seconds on a cold cache -- a 3.5 s stall was measured on the first 500-obstacle array when
    the warm-up stepped the Supervisor on objects only), so throwaway loops step, with each backup active, on
    the packed arrays the live loop builds: near, far (the pruning) and moving discs beside a wall; a disc the
    driver pushes into (the QP's constraints bind); a disc that contains the robot (the fallbacks); and each
    backup's own input (Fallback.BACKUP_INPUT), also as ``BackupFilter.follow`` keeps it on.  The scenes stand
    off by the footprint's reach, so that with a footprint (the building profile) the pushed-into disc still binds
    the QP instead of overlapping the robot:
    placed for the point robot, it left the QP's polish to the first live step (a 17 s stall, sensed building
    demo, 2026-12-23).
    ``filt`` is the node's filter.  test_ros_warm_up checks that no live step compiles afterwards, for the
    default filter and the building profile."""
    d = filt.config.footprint.reach  # 0 for the point robot: the scenes it was written for
    wall = Segment(-1.0, 3.0 + d, 4.0, 3.0 + d, 0.3)
    scenes = [[Obstacle(3.0 + d, 0.0, radius=0.5), Obstacle(40.0, 30.0, radius=0.5),
               Obstacle(5.0 + d, 2.0, vx=-0.5, vy=-0.2, radius=0.4), wall],
              [Obstacle(0.9 + d, 0.1, radius=0.5), Obstacle(2.0 + d, -1.5 - d, vx=-0.3, radius=0.4), wall],
              [Obstacle(0.0, 0.0, radius=2.0 + d), wall]]
    for backup in range(filt.n_backups):
        loop_config = replace(config, obstacle_sources=(ANY_SOURCE,), required_obstacle_sources=(),
                              obstacles_timeout=0.0, initial_backup=backup, least_intervention=False)
        for scene in scenes:
            loop = SafetyLoop(Supervisor(filt), loop_config, static_obstacles, limits)
            loop.on_obstacles(scene, 0.0, 0.0)
            loop.on_odom([0.0, 0.0, 0.0], 0.0, 0.0)
            loop.on_desired([0.8, 0.4], 0.0)
            loop.step(0.0)
            filt.backup_input([0.0, 0.0, 0.0], scene, backup)  # the backup-input fallback
            filt.follow([0.0, 0.0, 0.0], [0.8, 0.4], scene, backup)  # ... kept on (filter.follow_backup)
