"""Filter configuration: one frozen dataclass, validated once.

Every field has its default and its meaning in ``config/default.yaml``.
"""
import math
import os
from dataclasses import dataclass, fields
from typing import Any, Iterable, Mapping, Optional, Tuple

import yaml

from .footprint import POINT, Footprint

# The repository root (src/mbcbf/config.py -> ../..): the one place that knows the layout of the checkout.
REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def repo_path(*parts: str) -> str:
    """A path inside the repository, e.g. repo_path("config", "default.yaml")."""
    return os.path.join(REPO_ROOT, *parts)


def load_yaml(path) -> dict:
    """The mapping at the top of the YAML file ``path`` ({} when the file is empty); ValueError naming the file
    when it is not valid YAML or not a mapping.  Every config file of the repository is read through here."""
    with open(path) as fh:
        try:
            doc = yaml.safe_load(fh)
        except yaml.YAMLError as err:
            raise ValueError(f"{path}: not valid YAML: {err}") from None
    if doc is None:
        return {}
    if not isinstance(doc, Mapping):
        raise ValueError(f"{path}: must be a mapping of sections; got {type(doc).__name__}")
    return dict(doc)


def yaml_section(path, section: str, required: bool = True) -> dict:
    """Section ``section`` of the YAML file ``path`` as a dict: the one section loader.  A missing section is a
    ValueError naming the file when ``required``, else {}; a section that is not a mapping is a ValueError."""
    doc = load_yaml(path)
    if section not in doc:
        if required:
            raise ValueError(f"{path}: no '{section}' section")
        return {}
    value = doc[section]
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"{path}: section '{section}' must be a mapping; got {value!r}")
    return dict(value)


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict:
    """``base`` with ``over``'s keys over it, nested mappings merged key by key (as ``rosparam load`` sets a
    node-keyed YAML's leaves over the parameters already there): {a: {b: 1, c: 2}} + {a: {c: 3}} = {a: {b: 1, c: 3}}."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def overlay_section(path, *keys: str) -> dict:
    """The mapping at ``keys`` (e.g. "safety_filter", "filter") of a node-keyed overlay YAML such as
    config/scene_building.yaml, which launch files load at the root namespace ({} when the overlay does not
    set it); ValueError naming the file and the keys when something on the way is not a mapping."""
    node = load_yaml(path)
    for depth, key in enumerate(keys):
        node = node.get(key) if isinstance(node, Mapping) else None
        if node is None:
            return {}
        if not isinstance(node, Mapping):
            raise ValueError(f"{path}: '{'.'.join(keys[:depth + 1])}' must be a mapping; got {node!r}")
    return dict(node)


DEFAULT_FILTER_CONFIG = repo_path("config", "default.yaml")
OVERLAY_FILTER_KEYS = ("safety_filter", "filter")  # where a node-keyed overlay sets the filter (scene_building.yaml)
# Where the horizon T_g of the driver's intermediate goal x_g is set: the one value the never-block law, the
# intention features and the rviz markers use.  Keys that set it elsewhere before are refused with this text.
GOAL_HORIZON_KEY = "filter.unblock.horizon of config/default.yaml"


def from_mapping(cls, data: Optional[Mapping[str, Any]], ignore: Iterable[str] = (), what: str = "keys"):
    """``cls(**data)`` for a dataclass ``cls``, rejecting keys that are not its fields by name.

    Keys in ``ignore`` are dropped silently (e.g. params that belong to a node, not to the config).
    """
    data = dict(data or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known - set(ignore))
    if unknown:
        raise ValueError(f"unknown {cls.__name__} {what} {unknown}; known: {sorted(known)}")
    return cls(**{k: v for k, v in data.items() if k in known})


class FromDict:
    """``from_dict(mapping)`` for config dataclasses (see ``from_mapping``)."""

    @classmethod
    def from_dict(cls, data: Optional[Mapping[str, Any]]):
        return from_mapping(cls, data)


def check_number(owner: str, name: str, value, low: float = 0.0, strict: bool = False, integer: bool = False):
    """Validate one number of a config dataclass: finite, >= ``low`` (> ``low`` when ``strict``), an int when
    ``integer``; TypeError for a non-number (bools included), ValueError otherwise.  Returns it unchanged."""
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds):
        raise TypeError(f"{owner}.{name} must be {'an integer' if integer else 'a number'}; got {value!r}")
    if not math.isfinite(value) or value < low or (strict and value == low):
        raise ValueError(f"{owner}.{name} must be finite and {'>' if strict else '>='} {low:g}; got {value!r}")
    return value


def check_finite(owner: str, obj, names: Iterable[str]) -> None:
    """ValueError naming the first of ``names`` whose value on ``obj`` is not finite (``owner.name must be finite``):
    the shapes' own check (obstacles, segments, the simulated scene's cylinders and panels)."""
    for name in names:
        value = getattr(obj, name)
        if not math.isfinite(value):
            raise ValueError(f"{owner}.{name} must be finite; got {value!r}")


def check_weight(owner: str, name: str, value) -> Tuple[float, float]:
    """A QP objective weight diag(w_v, w_w): 2 finite numbers > 0, returned as a tuple of floats."""
    try:
        weight = tuple(float(w) for w in value)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} must be 2 numbers [w_v, w_w]; got {value!r}") from None
    if len(weight) != 2 or not all(math.isfinite(w) and w > 0 for w in weight):
        raise ValueError(f"{owner}.{name} must be 2 finite numbers > 0; got {value!r}")
    return weight


def _section(obj, owner: str, name: str, cls) -> None:
    """A nested config section of a frozen dataclass: a YAML mapping becomes ``cls``; anything else but a ``cls`` is a
    TypeError naming ``owner.name``."""
    value = getattr(obj, name)
    if isinstance(value, Mapping):
        object.__setattr__(obj, name, cls.from_dict(value))
    elif not isinstance(value, cls):
        raise TypeError(f"{owner}.{name} must be a mapping of {cls.__name__} fields; got {value!r}")


@dataclass(frozen=True)
class FollowConfig(FromDict):
    """The assist following the driver's way round once the driver keeps undoing it (mbcbf.unblock, "rocking");
    config/default.yaml, filter.unblock.assist.follow."""

    undos: int = 0  # the driver undid the assist this many times within `window`: follow the driver; 0 off
    window: float = 5.0  # ... within this long [s]
    time: float = 10.0  # then the assist takes the driver's way round for this long [s]
    turn: float = 0.75  # a hard turn: |w_des| >= this [rad/s] (an undo, and a driver whose way round is taken)
    crawl: float = 0.1  # an undo is a hard turn in place, |v_des| < this, against the assist's turn of the step before

    def __post_init__(self):
        check_number("follow", "undos", self.undos, integer=True)
        for name in ("window", "time", "turn", "crawl"):
            check_number("follow", name, getattr(self, name), strict=True)


@dataclass(frozen=True)
class AssistConfig(FromDict):
    """The steering assist of the never-block law (mbcbf.unblock); config/default.yaml, filter.unblock.assist."""

    gain: float = 2.5  # steering assist along the obstacle's edge when no backup helps [1/s]; 0 off
    outward: float = 0.1  # the assist steers along the edge plus this much of the outward normal
    clearance: float = 0.05  # the assist's path keeps this far off the edge [m]
    hold: float = 1.0  # the assist stays on (its side too) this long after its last step [s]
    weight: Tuple[float, float] = (1.0, 1.0)  # the assist's QP objective diag(w_v, w_w)
    min_speed: float = 0.0  # the assist steers only a driver asking |v_des| >= this (else: turning in place) [m/s]
    min_progress: float = 0.0  # the assist is taken only if its input makes more than this share of its own target's
    # progress (mbcbf.unblock.NeverBlock.progress_share, heading counted); 0 off (the building profile: 0.1)
    follow: FollowConfig = FollowConfig()  # the driver's way round, once the driver keeps undoing the assist
    through_gap: float = 0.0  # > 0: no assist for a driver whose line passes the nearest obstacle and, on its other
    # side, another within this of contact: aiming through a gap (a door) [m]; 0 off (the building profile: 0.5)

    def __post_init__(self):
        for name in ("gain", "outward", "hold", "min_speed", "min_progress", "through_gap"):
            check_number("assist", name, getattr(self, name))
        check_number("assist", "clearance", self.clearance, strict=True)
        object.__setattr__(self, "weight", check_weight("assist", "weight", self.weight))
        _section(self, "assist", "follow", FollowConfig)


@dataclass(frozen=True)
class BackoffConfig(FromDict):
    """The back-off of the never-block law (mbcbf.unblock): a driver refused a turn in place is backed off
    straight, turning what the rows allow, then given the turn again; config/default.yaml, filter.unblock.backoff."""

    speed: float = 0.0  # the back-off's speed forward or backward [m/s]; 0 off (the building profile: 0.3)
    after: float = 1.0  # it starts when over this long the robot turned less than `progress` of the turn asked [s]
    time: float = 1.0  # and lasts at most this long (while the driver still turns in place the same way) [s]
    v_des_max: float = 0.1  # only for a driver asking |v_des| below this: turning in place, not creeping [m/s]
    creep_max: float = 0.0  # ... or below this, creeping, if the creep was refused too (net) [m/s]; 0 off

    def __post_init__(self):
        check_number("backoff", "speed", self.speed)
        check_number("backoff", "v_des_max", self.v_des_max)
        check_number("backoff", "creep_max", self.creep_max)
        check_number("backoff", "after", self.after, strict=True)
        check_number("backoff", "time", self.time, strict=True)


SIDESTEP_DIRECTIONS = ("ahead", "away")


@dataclass(frozen=True)
class SidestepConfig(FromDict):
    """k_b4 "sidestep" (mbcbf.backups.sidestep; used only when filter.backups lists it); config/default.yaml,
    filter.sidestep."""

    speed: float = 1.0  # v_s / v_max: how fast it steps aside (0.5 is too slow for a person at 0.6 m/s)
    angle: float = 30.0  # beta: the diagonal's angle off the lane [deg]
    target: float = 0.03  # h_t: the standing clearance h_3 it steps aside to [m]
    flatten: float = 0.2  # delta: the diagonal flattens over this much of h_3 below the target [m]
    eps_h: float = 0.05  # its speed falls to 0 over a few of these beyond the target [m]
    eps_c: float = 0.1  # tanh smoothing of the forward/backward choice
    bias: float = 0.05  # the forward/backward choice ("away") leans this much toward backing out
    direction: str = "ahead"  # "ahead": steps aside driving forward; "away": backward, away from an approaching person

    def __post_init__(self):
        if self.direction not in SIDESTEP_DIRECTIONS:
            raise ValueError(f"sidestep.direction must be one of {list(SIDESTEP_DIRECTIONS)}; got {self.direction!r}")
        for name in ("speed", "flatten", "eps_h", "eps_c"):
            check_number("sidestep", name, getattr(self, name), strict=True)
        check_number("sidestep", "target", self.target)
        check_number("sidestep", "bias", self.bias)
        check_number("sidestep", "angle", self.angle, strict=True)
        if self.angle >= 90.0 or self.speed > 1.0:
            raise ValueError(f"sidestep.angle must be < 90 deg and sidestep.speed <= 1 (a share of v_max); got "
                             f"{self.angle!r}, {self.speed!r}")

    def kernel_values(self) -> Tuple[float, ...]:
        """The eight values mbcbf.backups.sidestep reads after the footprint in the kernels' parameters."""
        return (self.speed, math.sin(math.radians(self.angle)), self.target, self.flatten, self.eps_h, self.eps_c,
                self.bias, 1.0 if self.direction == "ahead" else 0.0)


@dataclass(frozen=True)
class UnblockConfig(FromDict):
    """The never-block law (mbcbf.unblock); config/default.yaml, section filter.unblock."""

    enabled: bool = True  # the Supervisor's anti-blocking law
    horizon: float = 1.0  # T_g: the driver's intermediate goal x_g is u_des held for T_g [s]; the one x_g horizon
    #                       (the intention features and the markers read it too: mbcbf.config.goal_horizon)
    v_min: float = 0.3  # the law acts while the driver asks |v_des| >= this [m/s] ...
    w_min: float = 0.5  # ... or |w_des| >= this [rad/s]
    heading_scale: float = 0.5  # pose distance |dp| + scale * |dtheta| of the progress share [m/rad]
    progress: float = 0.5  # a backup blocks when its input makes less than this share of the progress
    margin: float = 0.2  # switch only to a backup whose progress share is larger by this
    hold: float = 1.0  # keep a backup chosen by the law this long against other requests [s]
    nudge: float = 0.0  # a driver refused a turn in place is offered it with this speed forward or back [m/s]; 0 off
    switch_turns: bool = False  # no backup makes `margin` more progress: compare again with the heading counted
    assist: AssistConfig = AssistConfig()
    backoff: BackoffConfig = BackoffConfig()

    def __post_init__(self):
        if not isinstance(self.enabled, bool):
            raise TypeError(f"unblock.enabled must be true or false; got {self.enabled!r}")
        check_number("unblock", "horizon", self.horizon, strict=True)
        for name in ("v_min", "w_min", "heading_scale", "progress", "margin", "hold", "nudge"):
            check_number("unblock", name, getattr(self, name))
        _section(self, "unblock", "assist", AssistConfig)
        if not isinstance(self.switch_turns, bool):
            raise TypeError(f"unblock.switch_turns must be true or false; got {self.switch_turns!r}")
        _section(self, "unblock", "backoff", BackoffConfig)


def _pairs(value):
    """A footprint's circles from YAML ([[offset, radius], ...]), as tuples; Footprint validates them."""
    try:
        return tuple(tuple(c) for c in value)
    except TypeError:
        raise ValueError(f"footprint must be a list of [offset, radius] pairs; got {value!r}") from None


@dataclass(frozen=True)
class FilterConfig(FromDict):
    """Parameters of the BCBF-QP safety filter (paper, "BCBF" and "Backup Controllers")."""

    v_max: float = 1.0  # |v| bound [m/s]
    w_max: float = 1.5  # |w| bound [rad/s]
    eps: float = 0.1  # tanh smoothing of the backup controllers
    horizon: float = 3.0  # T [s], length of the backup flow
    n_samples: int = 60  # N_tau, flow samples tau_i = i T / N_tau, i = 0..N_tau
    alpha: float = 1.0  # alpha(h) = alpha * h for the sampled flow constraints
    alpha_b: float = 1.0  # alpha_b(h_b) = alpha_b * h_b for the terminal constraint
    # > 0: the holding backups' rows let a person's h fall as fast as this times the rate of a zero-clearance pass
    # of the robot standing at the sample, where that exceeds alpha h and the person would pass it
    # (mbcbf.flow.pass_rate); 0: alpha h only (the paper's)
    pass_by: float = 0.0
    # ... and only where a person walking up to pass_heading radians off their predicted line still passes [rad]
    pass_heading: float = 0.0
    membership_tol: float = 1e-4  # x in C_E when min h >= -tol and h_b >= -tol [m]
    # fallback 3 (no QP solved, a backup's own input k_b(x)): each candidate's input is checked held for this long
    # [s] -- the period of the safe command (50 Hz odometry) -- and used only if every h_j stays >= -membership_tol
    # at the hold's middle and end; 0: no check (the first candidate, as before 2026-12-24)
    hold_check: float = 0.02
    # ... and, with hold_reversal, a candidate whose own input at the hold's end drives the other way (its speed
    # changes sign: a straight-away wedged between two obstacles) is passed over too; held, it shakes the robot at
    # full speed every step (lab 20 of seed 0). Off here, on in the building profile (config/scene_building.yaml)
    hold_reversal: bool = False
    # with hold_reversal, fallback 5 (best_flow) too passes over a candidate whose input reverses within its held
    # step, for the next best whose flow keys (depth into obstacles, min h) are each within this of the best's [m]
    reversal_tol: float = 0.05
    # fallback 5 (best_flow) ranks the flows by their terminal set's violation, min(0, h_b(phi_T)), right after their
    # depth into obstacles: of two flows that stay clear, one that ends where its backup set holds wins; false: the
    # terminal set is not read (as before 2026-12-25)
    best_flow_terminal: bool = False
    # fallback 5 also flows k_b4 (sidestep, when the backups list it) with direction "away" (forward or backward,
    # whichever leaves a walking person behind) beside its own direction: a candidate of the fallback only
    best_flow_away: bool = False
    # > 0: a step of fallback 5 (best_flow) while no dwell runs starts one: for this long [s] the supervisor takes
    # fallback 5 where a step would take rule 4 (recover); the two otherwise alternate step by step, each undoing the
    # other's turn (mbcbf.supervisor); 0: off
    best_flow_dwell: float = 0.0
    # > 0: once fallback 3 applied a holding backup's own input (stop, sidestep), the supervisor keeps applying it
    # for this long [s] while x stays in that backup's C_E and the input passes rule 3's held checks
    # (BackupFilter.follow, mbcbf.supervisor); 0: off
    follow_backup: float = 0.0
    osqp_eps: float = 1e-3  # OSQP eps_abs = eps_rel; finds the active set, then an exact polish
    osqp_eps_refine: float = 1e-7  # tolerance of the re-solve when the polish cannot certify
    osqp_max_iter: int = 4000  # OSQP iteration cap
    input_weight: Tuple[float, float] = (1.0, 0.02)  # QP objective (u - u_des)^T diag(w_v, w_w) (u - u_des)
    # the objective's weight while no moving obstacle is within static_weight_radius [m] of the robot (None, or an
    # empty list in YAML, which the ROS parameter server holds where it cannot hold null: always input_weight)
    static_weight: Optional[Tuple[float, float]] = None
    static_weight_radius: float = 3.0
    # > 0: where the stop backup's QP turns the robot against a target turn of at least this [rad/s], it is solved
    # again with the row "turn the target's way or not at all" and that answer is used when it solves (a subset of
    # the same feasible set: every BCBF row still holds); 0: off (mbcbf.filter.BackupFilter.solve)
    keep_turn: float = 0.0
    # > 0: a requested backup is used only while its QP objective is within this of the least intervention's;
    # beyond it the step is least intervention's (mbcbf.supervisor; 0: the request is always tried first)
    request_tolerance: float = 0.0
    unblock: UnblockConfig = UnblockConfig()  # the never-block law (mbcbf.unblock)
    sidestep: SidestepConfig = SidestepConfig()  # k_b4's tunables (when backups lists "sidestep")
    # the backup set by name (mbcbf.backups.BACKUPS), k_b0 first; the paper's three come first, in order
    backups: Tuple[str, ...] = ("turn_away", "straight_away", "turn_toward_reverse", "stop")
    holding_last: bool = True  # holding backups (stop) only where no evasive one works; false: one more backup
    # x in no C_E and outside every obstacle: solve every backup's BCBF-QP anyway (its rows make each h along the
    # flow, and h_b, climb back at rate alpha |h|) and use the solved one with least intervention
    # (Fallback.RECOVER); false: straight to the best flow's backup input (Fallback.BEST_FLOW)
    recovery: bool = True
    # the evasive backups' terminal set: "own" (the paper's h_b) or "stop" (k_b3's h_3: each maneuver for T, then
    # stop -- a set that holds for all time against people at constant velocity, not only along T)
    terminal: str = "own"
    # the robot's footprint: circles (offset along the heading [m], radius [m]); the default is the point robot,
    # whose obstacles' radii carry the robot's size (mbcbf.footprint)
    footprint: Footprint = POINT
    # with two or more circles: a circle other than an obstacle's nearest may close on it no faster than it would
    # reach the nearest circle's h in this time (mbcbf.flow.circle_rows) [s]; smaller is stricter
    circle_lead: float = 0.05

    def __post_init__(self):
        for name in ("v_max", "w_max", "eps", "horizon", "alpha", "alpha_b", "osqp_eps", "osqp_eps_refine",
                     "circle_lead"):
            check_number("FilterConfig", name, getattr(self, name), strict=True)
        for name in ("n_samples", "osqp_max_iter"):
            check_number("FilterConfig", name, getattr(self, name), low=1, integer=True)
        check_number("FilterConfig", "membership_tol", self.membership_tol)
        check_number("FilterConfig", "hold_check", self.hold_check)
        check_number("FilterConfig", "follow_backup", self.follow_backup)
        check_number("FilterConfig", "reversal_tol", self.reversal_tol)
        check_number("FilterConfig", "best_flow_dwell", self.best_flow_dwell)
        check_number("FilterConfig", "pass_by", self.pass_by)
        check_number("FilterConfig", "pass_heading", self.pass_heading)
        for name in ("hold_reversal", "best_flow_terminal", "best_flow_away"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"FilterConfig.{name} must be true or false; got {getattr(self, name)!r}")
        check_number("FilterConfig", "request_tolerance", self.request_tolerance)
        names = self.backups
        if isinstance(names, str) or not isinstance(names, (list, tuple)) or not names \
                or not all(isinstance(n, str) for n in names):
            raise ValueError(f"FilterConfig.backups must be a non-empty list of backup names; got {names!r}")
        object.__setattr__(self, "backups", tuple(names))  # the names are checked by mbcbf.backups.backup_set
        if self.terminal not in ("own", "stop"):
            raise ValueError(f"FilterConfig.terminal must be 'own' or 'stop'; got {self.terminal!r}")
        for name in ("holding_last", "recovery"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"FilterConfig.{name} must be true or false; got {getattr(self, name)!r}")
        object.__setattr__(self, "input_weight", check_weight("FilterConfig", "input_weight", self.input_weight))
        if isinstance(self.static_weight, (list, tuple)) and len(self.static_weight) == 0:
            object.__setattr__(self, "static_weight", None)
        if self.static_weight is not None:
            object.__setattr__(self, "static_weight",
                               check_weight("FilterConfig", "static_weight", self.static_weight))
        check_number("FilterConfig", "static_weight_radius", self.static_weight_radius)
        check_number("FilterConfig", "keep_turn", self.keep_turn)
        _section(self, "FilterConfig", "unblock", UnblockConfig)
        _section(self, "FilterConfig", "sidestep", SidestepConfig)
        if not isinstance(self.footprint, Footprint):  # YAML: a list of [offset, radius] pairs
            object.__setattr__(self, "footprint", Footprint(_pairs(self.footprint)))

    @classmethod
    def from_dict(cls, data: Optional[Mapping[str, Any]]):
        moved = sorted(k for k in (data or {}) if str(k).startswith("unblock_"))
        if moved:  # the flat keys of earlier releases: say where they went
            raise ValueError(f"FilterConfig keys {moved} moved into the nested section filter.unblock "
                             f"(e.g. unblock_hold -> unblock: {{hold: ...}}, unblock_assist_gain -> "
                             f"unblock: {{assist: {{gain: ...}}}}); see config/default.yaml")
        return from_mapping(cls, data)

    @property
    def goal_horizon(self) -> float:
        """T_g [s], the horizon of the driver's intermediate goal x_g (unblock.horizon)."""
        return self.unblock.horizon

    @property
    def dt_flow(self) -> float:
        """RK4 step T / N_tau [s]."""
        return self.horizon / self.n_samples

    @classmethod
    def from_yaml(cls, path: str, section: str = "filter", overlay: Optional[str] = None) -> "FilterConfig":
        """Read ``section`` of a YAML file (``config/default.yaml`` layout); ``overlay``: a node-keyed YAML whose
        ``safety_filter.filter`` section is merged over it key by key, as the launch files load it (the building
        profile: config/scene_building.yaml)."""
        data = yaml_section(path, section)
        if overlay:
            data = deep_merge(data, overlay_section(overlay, *OVERLAY_FILTER_KEYS))
        return cls.from_dict(data)


def goal_horizon(path: Optional[str] = None) -> float:
    """T_g [s] of the driver's intermediate goal x_g as config/default.yaml (or ``path``) sets it
    (filter.unblock.horizon): for the readers that run without the filter's params (training, the markers alone)."""
    return FilterConfig.from_yaml(path or DEFAULT_FILTER_CONFIG).goal_horizon


def moved_goal_horizon(where: str) -> ValueError:
    """The error for a removed key that set x_g's horizon somewhere else (``where``: that key)."""
    return ValueError(f"{where} was removed: the horizon of the driver's intermediate goal x_g is one parameter, "
                      f"{GOAL_HORIZON_KEY} (the filter, the intention features and the markers read it); "
                      f"delete {where} and set that one instead")
