"""Closed-loop episodes: driver -> selector -> Supervisor (BCBF filter) -> simulated robot.

Each control step k at t_k = k / rate:

1. the obstacles move to their positions at t_k; the odometry z_k is the true state (plus noise);
2. the driver commands u_des = driver(t_k, z_k, scenario);
3. the selector picks a request; the Supervisor filters u_des and switches only when it is safe;
4. the World holds the safe u over [t_k, t_k+1) and the goal is checked at t_k+1.

``run_episode`` returns an ``Episode`` of per-step arrays (the state is the one at t_k, the input the
one held after it) and the metrics.  The same seed gives the same episode.
"""
import copy
import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional

import numpy as np

from .. import BackupFilter, FilterConfig, Supervisor
from ..footprint import Footprint
from ..geometry import wrap_angle
from ..maps import walls_as_discs
from ..obstacles import Segment
from ..reasons import FALLBACKS
from .config import BlockedConfig, DriverParams, LabelConfig, SimConfig
from .drivers import make_driver
from .labels import hindsight_label
from .scenarios import Scenario
from .selectors import SelectorContext, initial_backup, make_selector, selector_name
from .world import World, true_h


@dataclass
class Episode:
    """One simulated run; arrays have one row per control step (N steps).

    t (N,) [s]; states (N, 3) true [x, y, theta] at t; u, u_des (N, 2) safe and desired [v, w];
    backup (N,) backup used; requested (N,) backup the filter was asked for; h (N,) true h(x) [m];
    intervention (N,) |u - u_des|; fallback (N,) FilterResult.fallback values (mbcbf.reasons.Fallback)
    as str; feasible (N,); solve_time (N,) [s]; label (N,) the driver's intended backup (-1 when the driver has none);
    hindsight (N,) hindsight labels or None; flow_steps (K,) steps at which flows (K, n_backups,
    N_tau+1, 3) of every backup were stored; final_state (3,) the state after the last step.
    """

    scenario: Scenario
    selector: str
    seed: Optional[int]
    t: np.ndarray
    states: np.ndarray
    u: np.ndarray
    u_des: np.ndarray
    backup: np.ndarray
    requested: np.ndarray
    h: np.ndarray
    intervention: np.ndarray
    fallback: np.ndarray
    feasible: np.ndarray
    solve_time: np.ndarray
    label: np.ndarray
    flow_steps: np.ndarray
    flows: np.ndarray
    final_state: np.ndarray
    reached_goal: bool
    time_to_goal: Optional[float]
    v_max: float
    w_max: float
    n_backups: int = 3
    hindsight: Optional[np.ndarray] = None
    footprint: Optional[Footprint] = None  # the robot's body, for the true h (None: its centre)
    extra: Dict[str, Any] = field(default_factory=dict)

    @property
    def min_h(self) -> float:
        """Smallest true h over the episode, the final state included [m]."""
        if not len(self.t):
            return math.inf
        h_end = true_h(self.final_state, self.scenario.obstacles_at(self.t[-1] + self.scenario.dt), 0.0,
                       self.footprint)
        return float(min(np.min(self.h, initial=math.inf), h_end))

    @property
    def n_fallbacks(self) -> int:
        """Steps on which the filter used a fallback (another backup, a backup input, the best flow)."""
        return int(np.isin(self.fallback, [f.value for f in FALLBACKS]).sum())

    def blocked(self, config: Optional[BlockedConfig] = None) -> np.ndarray:
        """(N,) bool: the driver was blocked at each step (see ``blocked_mask``)."""
        return blocked_mask(self.t, self.states, self.u_des, self.label, config, final_state=self.final_state,
                            dt=self.scenario.dt)

    @property
    def switches(self) -> int:
        return int(np.count_nonzero(np.diff(self.backup))) if len(self.backup) > 1 else 0

    def metrics(self, blocked: Optional[BlockedConfig] = None) -> Dict[str, Any]:
        """Summary numbers, JSON-ready; ``blocked`` is the blocked-driver rule (default config/sim.yaml's)."""
        share = [float(np.mean(self.backup == i)) if len(self.backup) else 0.0 for i in range(self.n_backups)]
        has_label = len(self.label) and np.all(self.label >= 0)
        mask = self.blocked(blocked)
        dt = float(np.median(np.diff(self.t))) if len(self.t) > 1 else self.scenario.dt
        return {
            "scenario": self.scenario.name, "selector": self.selector, "seed": self.seed,
            "reached_goal": bool(self.reached_goal), "time_to_goal": self.time_to_goal,
            "min_h": _finite_or_none(self.min_h), "mean_intervention": float(np.mean(self.intervention)),
            "max_intervention": float(np.max(self.intervention, initial=0.0)),
            "fallbacks": self.n_fallbacks, "infeasible_steps": int(np.count_nonzero(~self.feasible)),
            "switches": self.switches, "steps": int(len(self.t)), "duration": float(len(self.t) * self.scenario.dt),
            "backup_share": share,
            "label_agreement": float(np.mean(self.backup == self.label)) if has_label else None,
            "mean_solve_ms": float(np.mean(self.solve_time) * 1e3),
            "max_solve_ms": float(np.max(self.solve_time) * 1e3),
            "v_max": self.v_max, "w_max": self.w_max,
            "blocked_share": float(np.mean(mask)) if len(mask) else 0.0,
            "blocked_longest": longest_run(mask) * dt,
        }

    def obstacles_at(self, t: float):
        return self.scenario.obstacles_at(t)

    @classmethod
    def from_arrays(cls, t, states, u, u_des, backup, h, obstacles=(), goal=None, tolerance: float = 0.3,
                    name: str = "recorded", selector: str = "recorded", requested=None, label=None,
                    fallback=None, feasible=None, solve_time=None, flow_steps=None, flows=None,
                    v_max: float = 1.0, w_max: float = 1.5, n_backups: Optional[int] = None) -> "Episode":
        """An Episode from recorded arrays (e.g. a ROS run), for ``plots.write_report``.

        t (N,), states (N, 3), u and u_des (N, 2), backup (N,), h (N,); obstacles: mbcbf.Obstacle
        list at t[0] (moving at constant velocity); goal (x, y) or None (then reached_goal is False);
        flows (K, n_backups, N_tau+1, 3) at steps flow_steps (K,).  Missing optional arrays default to
        "unknown" values (requested = backup, label = -1, fallback = "", feasible = True, 0 s).
        ``n_backups`` None: the flows' second axis, else the largest backup index used + 1, at least the
        paper's three (a run that used k_b3 shows it in the plots and the shares).
        """
        t = np.asarray(t, dtype=float) - (float(t[0]) if len(t) else 0.0)
        states = np.asarray(states, dtype=float).reshape(-1, 3)
        n = len(t)
        if n == 0 or states.shape[0] != n:
            raise ValueError(f"need N >= 1 steps with states (N, 3); got {n} times and {states.shape[0]} states")
        rate = 1.0 / float(np.median(np.diff(t))) if n > 1 else 50.0
        goal_xy = tuple(goal) if goal is not None else tuple(states[-1, :2])
        scenario = Scenario(start=tuple(states[0]), obstacles=list(obstacles), goal=goal_xy, tolerance=tolerance,
                            duration=max(float(t[-1]), 1.0 / rate), rate=rate, name=name, check_start=False)
        backup = np.asarray(backup, dtype=int)
        n_backups = _count_backups(backup, requested, flows) if n_backups is None else n_backups
        time_to_goal = None
        if goal is not None:
            dist = np.hypot(states[:, 0] - goal_xy[0], states[:, 1] - goal_xy[1])
            hit = np.flatnonzero(dist <= tolerance)
            time_to_goal = float(t[hit[0]]) if len(hit) else None
        def _or(a, default, dtype):
            return np.asarray(a, dtype=dtype) if a is not None else np.full(n, default, dtype=dtype)
        return cls(
            scenario=scenario, selector=selector, seed=None, t=t, states=states,
            u=np.asarray(u, dtype=float).reshape(-1, 2), u_des=np.asarray(u_des, dtype=float).reshape(-1, 2),
            backup=backup, requested=np.asarray(requested, dtype=int) if requested is not None else backup.copy(),
            h=np.asarray(h, dtype=float), intervention=np.linalg.norm(np.asarray(u, float) - np.asarray(u_des, float),
                                                                       axis=1),
            fallback=_or(fallback, "", object).astype(str), feasible=_or(feasible, True, bool),
            solve_time=_or(solve_time, 0.0, float), label=_or(label, -1, int),
            flow_steps=np.asarray(flow_steps if flow_steps is not None else [], dtype=int),
            flows=np.asarray(flows, dtype=float) if flows is not None else np.zeros((0, n_backups, 1, 3)),
            final_state=states[-1].copy(), reached_goal=time_to_goal is not None, time_to_goal=time_to_goal,
            v_max=float(v_max), w_max=float(w_max), n_backups=int(n_backups), extra={"has_goal": goal is not None},
        )


def _count_backups(backup: np.ndarray, requested, flows) -> int:
    """A recorded run's backup count: the flows' second axis, else the largest index used + 1, at least 3."""
    shaped = np.asarray(flows) if flows is not None else None
    if shaped is not None and shaped.ndim == 4 and shaped.shape[0]:
        return int(shaped.shape[1])
    used = [int(backup.max()) + 1] if len(backup) else []
    if requested is not None and len(requested):
        used.append(int(np.max(requested)) + 1)
    return max([3] + used)


_DEFAULT_BLOCKED: List[BlockedConfig] = []


def default_blocked() -> BlockedConfig:
    """The ``blocked`` section of config/sim.yaml (read once)."""
    if not _DEFAULT_BLOCKED:
        from .config import load_blocked

        _DEFAULT_BLOCKED.append(load_blocked())
    return _DEFAULT_BLOCKED[0]


def blocked_mask(t, states, u_des, label=None, config: Optional[BlockedConfig] = None, final_state=None,
                 dt: Optional[float] = None) -> np.ndarray:
    """(N,) bool: the driver asks to move and the robot does not (the blocked-driver metric).

    The odometry speed and yaw rate at step k come from the poses over [t_k, t_k + ``window``]
    (``final_state`` closes the last step; near the end the window shrinks).  Step k is blocked
    when the robot moves slower than ``speed_max`` while the driver asks |v_des| >= ``v_des_min``,
    or asks |w_des| >= ``w_des_min`` and the robot turns slower than ``yaw_rate_max`` -- unless the
    driver's label at k is one of ``exclude_labels`` (stopping near is meant to stop).
    """
    c = config if config is not None else default_blocked()
    t = np.asarray(t, dtype=float)
    x = np.asarray(states, dtype=float).reshape(-1, 3)
    n = len(t)
    if n == 0:
        return np.zeros(0, dtype=bool)
    step = float(np.median(np.diff(t))) if n > 1 else (dt if dt is not None else 0.02)
    last = np.asarray(final_state, dtype=float).reshape(1, 3) if final_state is not None else x[-1:]
    xs = np.vstack([x, last])
    ts = np.append(t, t[-1] + (dt if dt is not None else step))
    if final_state is None and n > 1:
        xs, ts = xs[:-1], ts[:-1]  # no pose after the last step
    m = max(int(round(c.window / step)), 1)  # rates over [t_k, t_k+m] (noisy odometry), clipped at the end
    j = np.minimum(np.arange(n) + m, len(ts) - 1)
    i = np.minimum(np.arange(n), j - 1) if len(ts) > 1 else np.arange(n)
    span = np.maximum(ts[j] - ts[i], 1e-9)
    speed = np.hypot(xs[j, 0] - xs[i, 0], xs[j, 1] - xs[i, 1]) / span
    yaw_rate = np.abs(wrap_angle(xs[j, 2] - xs[i, 2])) / span
    u_des = np.asarray(u_des, dtype=float).reshape(-1, 2)
    still = speed < c.speed_max
    mask = still & ((np.abs(u_des[:, 0]) >= c.v_des_min) | ((np.abs(u_des[:, 1]) >= c.w_des_min)
                                                           & (yaw_rate < c.yaw_rate_max)))
    if label is not None and c.exclude_labels:
        mask &= ~np.isin(np.asarray(label, dtype=int), c.exclude_labels)
    return mask


def longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of True in a bool array."""
    best = run = 0
    for m in np.asarray(mask, dtype=bool):
        run = run + 1 if m else 0
        best = max(best, run)
    return best


def _finite_or_none(x: float) -> Optional[float]:
    return float(x) if math.isfinite(x) else None


def episode_seeds(seed: Optional[int]):
    """(driver seed, world seed) derived from one episode seed."""
    a, b = np.random.SeedSequence(seed).generate_state(2)
    return int(a), int(b)


def _resolve_driver(driver, scenario: Scenario, params: Optional[DriverParams]):
    if driver is None:
        if scenario.driver is None:
            raise ValueError(f"scenario {scenario.name!r} has no driver: pass driver= or add a 'driver:' section")
        return make_driver(scenario.driver, params)
    if isinstance(driver, Mapping):
        return make_driver(driver, params)
    if not callable(driver):
        raise TypeError(f"driver must be callable driver(t, state, scenario) -> (v, w); got {type(driver).__name__}")
    return driver


def _label_of(driver, t: float) -> int:
    fn = getattr(driver, "label", None)
    return int(fn(t)) if callable(fn) else -1


def _command(driver, t: float, z: np.ndarray, scenario: Scenario) -> np.ndarray:
    """The driver's command as a checked (2,) array; a bad command is an error, never passed on."""
    try:
        u = np.asarray(driver(t, z.copy(), scenario), dtype=float)
    except (TypeError, ValueError) as err:
        raise ValueError(f"driver returned an unusable command at t={t:.3f}: {err}") from None
    if u.shape != (2,) or not np.all(np.isfinite(u)):
        raise ValueError(f"driver must return 2 finite numbers (v, w); got {u!r} at t={t:.3f}")
    return u


def run_episode(scenario: Scenario, driver=None, selector=0, seed: Optional[int] = 0,
                filter_config: Optional[FilterConfig] = None, filt: Optional[BackupFilter] = None,
                sim: Optional[SimConfig] = None, driver_params: Optional[DriverParams] = None,
                hindsight: Optional[LabelConfig] = None, selector_options: Optional[Mapping[str, Any]] = None,
                duration: Optional[float] = None) -> Episode:
    """Simulate one episode.

    scenario: a Scenario; driver: a callable ``driver(t, state, scenario) -> (v, w)``, a driver spec
    mapping, or None for the scenario's own ``driver:``; selector: see ``mbcbf.sim.selectors``;
    seed: seeds the driver's noise (through ``driver.reset(seed)`` when it has one) and the odometry
    noise; filt / filter_config: the filter (default FilterConfig()); sim: plant options (default
    SimConfig()); hindsight: a LabelConfig to also compute hindsight labels (slow: ~3 rollouts per
    label); duration: overrides the scenario's.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be an mbcbf.sim.Scenario; got {type(scenario).__name__}")
    filt = filt if filt is not None else BackupFilter(filter_config)
    sim = sim if sim is not None else SimConfig()
    driver = _resolve_driver(driver, scenario, driver_params)
    driver_seed, world_seed = episode_seeds(seed)
    if callable(getattr(driver, "reset", None)):
        driver.reset(driver_seed)
    sel = make_selector(selector, SelectorContext(filt, scenario, driver), **dict(selector_options or {}))
    sel.reset()
    sup = Supervisor(filt, initial=initial_backup(sel, filt.n_backups), unblock=getattr(sel, "unblock", None))
    dt = scenario.dt
    world = World(scenario.start, dt, sim, np.random.default_rng(world_seed))
    n_steps = max(int(round((duration if duration is not None else scenario.duration) * scenario.rate)), 1)
    flow_every = max(int(round(sim.flow_every * scenario.rate)), 1) if sim.flow_every > 0 else 0
    label_every = max(int(round(hindsight.every * scenario.rate)), 1) if hindsight is not None else 0
    goal = np.array(scenario.goal)
    view = _filter_view(scenario, sim.walls_as_discs)
    body = filt.config.footprint  # the true h is the robot body's clearance
    rec: Dict[str, List] = {k: [] for k in ("t", "states", "u", "u_des", "backup", "requested", "h", "intervention",
                                            "fallback", "feasible", "solve_time", "label", "hindsight")}
    flow_steps, flows = [], []
    last, time_to_goal, hs = None, None, -1
    for k in range(n_steps):
        t = k * dt
        obstacles = scenario.obstacles_at(t)
        z = world.measure()
        u_des = _command(driver, t, z, scenario)
        if label_every and k % label_every == 0:
            hs = hindsight_label(scenario, driver, filt, world, t, sup.active, hindsight, u_des)
        seen = view(obstacles)
        res = sup.step(z, u_des, seen, sel.choose(t, z, u_des, seen, last), t=t)
        _record(rec, t, world.state, res, true_h(world.state, obstacles, 0.0, body), _label_of(driver, t), hs)
        if flow_every and k % flow_every == 0 and res.backups:
            flow_steps.append(k)
            flows.append(np.stack([d.flow for d in res.backups]))
        last = res
        world.step(res.u)
        if float(np.hypot(*(world.state[:2] - goal))) <= scenario.tolerance:
            time_to_goal = time_to_goal if time_to_goal is not None else (k + 1) * dt
            if sim.stop_at_goal:
                break
    return _episode(scenario, sel, selector, seed, rec, flow_steps, flows, world.state.copy(), time_to_goal, filt,
                    hindsight is not None)


def _filter_view(scenario: Scenario, spacing: float):
    """obstacles -> what the filter and the selector are given: the obstacles themselves, or with
    ``spacing`` > 0 every segment as static discs (mbcbf.maps.walls_as_discs, converted once)."""
    if spacing <= 0 or not any(isinstance(o, Segment) for o in scenario.obstacles):
        return lambda obstacles: obstacles
    discs = walls_as_discs([o for o in scenario.obstacles if isinstance(o, Segment)], spacing)
    return lambda obstacles: discs + [o for o in obstacles if not isinstance(o, Segment)]


def _record(rec, t, state, res, h, label, hindsight_label):
    for key, value in (("t", t), ("states", state.copy()), ("u", res.u), ("u_des", res.u_des), ("backup", res.backup),
                       ("requested", res.requested), ("h", h), ("intervention", res.intervention),
                       ("fallback", res.fallback), ("feasible", res.feasible), ("solve_time", res.solve_time),
                       ("label", label), ("hindsight", hindsight_label)):
        rec[key].append(value)


def _episode(scenario, sel, spec, seed, rec, flow_steps, flows, final_state, time_to_goal, filt, with_hindsight):
    n_tau = filt.config.n_samples
    arr = {k: np.asarray(v) for k, v in rec.items()}
    return Episode(
        scenario=scenario, selector=selector_name(spec if not hasattr(spec, "choose") else sel), seed=seed,
        t=arr["t"].astype(float), states=arr["states"].reshape(-1, 3), u=arr["u"].reshape(-1, 2),
        u_des=arr["u_des"].reshape(-1, 2), backup=arr["backup"].astype(int), requested=arr["requested"].astype(int),
        h=arr["h"].astype(float), intervention=arr["intervention"].astype(float),
        fallback=arr["fallback"].astype(str), feasible=arr["feasible"].astype(bool),
        solve_time=arr["solve_time"].astype(float), label=arr["label"].astype(int),
        flow_steps=np.asarray(flow_steps, dtype=int),
        flows=np.stack(flows) if flows else np.zeros((0, filt.n_backups, n_tau + 1, 3)),
        final_state=final_state, reached_goal=time_to_goal is not None, time_to_goal=time_to_goal,
        v_max=filt.config.v_max, w_max=filt.config.w_max, n_backups=filt.n_backups,
        hindsight=arr["hindsight"].astype(int) if with_hindsight else None, footprint=filt.config.footprint,
    )


def fork(obj):
    """An independent copy of a driver or world (for rollouts)."""
    return copy.deepcopy(obj)
