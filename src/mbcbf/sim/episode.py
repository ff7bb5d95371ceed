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
from typing import Any, Dict, List, Mapping, Optional

import numpy as np

from .. import BackupFilter, FilterConfig, Supervisor
from ..maps import walls_as_discs
from ..obstacles import Segment
from .blocked import blocked_mask, default_blocked, longest_run
from .config import DriverParams, LabelConfig, SimConfig
from .drivers import make_driver
from .labels import hindsight_label
from .record import Episode
from .scenarios import Scenario
from .selectors import SelectorContext, initial_backup, make_selector, selector_name
from .world import World, true_h

__all__ = ["Episode", "blocked_mask", "default_blocked", "longest_run", "episode_seeds", "run_episode", "fork"]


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
                duration: Optional[float] = None, view=None) -> Episode:
    """Simulate one episode.

    scenario: a Scenario; driver: a callable ``driver(t, state, scenario) -> (v, w)``, a driver spec
    mapping, or None for the scenario's own ``driver:``; selector: see ``mbcbf.sim.selectors``;
    seed: seeds the driver's noise (through ``driver.reset(seed)`` when it has one) and the odometry
    noise; filt / filter_config: the filter (default FilterConfig()); sim: plant options (default
    SimConfig()); hindsight: a LabelConfig to also compute hindsight labels (slow: ~3 rollouts per
    label); duration: overrides the scenario's; view: ``view(obstacles, t, true_state, odometry) -> obstacles``,
    what the filter and selector are given (default the truth, or walls as discs; mbcbf.perception.sensed_eval).
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be an mbcbf.sim.Scenario; got {type(scenario).__name__}")
    filt = filt if filt is not None else BackupFilter(filter_config)
    sim = sim if sim is not None else SimConfig()
    driver = _resolve_driver(driver, scenario, driver_params)
    sel, sup, world_seed = _controllers(filt, scenario, driver, selector, selector_options, seed)
    dt = scenario.dt
    world = World(scenario.start, dt, sim, np.random.default_rng(world_seed))
    n_steps, flow_every, label_every = _schedule(scenario, sim, hindsight, duration)
    goal = np.array(scenario.goal)
    base_view, body = _filter_view(scenario, sim.walls_as_discs), filt.config.footprint  # true h: the body's clearance
    rec: Dict[str, List] = {k: [] for k in RECORDED}
    flow_steps, flows = [], []
    last, time_to_goal, hs = None, None, -1
    for k in range(n_steps):
        t = k * dt
        obstacles = scenario.obstacles_at(t)
        z = world.measure()
        u_des = _command(driver, t, z, scenario)
        if label_every and k % label_every == 0:
            hs = hindsight_label(scenario, driver, filt, world, t, sup.active, hindsight, u_des)
        seen = base_view(obstacles) if view is None else view(obstacles, t, world.state, z)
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


RECORDED = ("t", "states", "u", "u_des", "backup", "requested", "h", "intervention", "fallback", "feasible",
            "solve_time", "label", "hindsight", "unblocked")  # run_episode's per-step records


def _controllers(filt, scenario: Scenario, driver, selector, selector_options, seed):
    """The seeded driver, the reset selector and the Supervisor of one episode, and the world's seed (in this
    order, so that a seed gives the same episode)."""
    driver_seed, world_seed = episode_seeds(seed)
    if callable(getattr(driver, "reset", None)):
        driver.reset(driver_seed)
    sel = make_selector(selector, SelectorContext(filt, scenario, driver), **dict(selector_options or {}))
    sel.reset()
    sup = Supervisor(filt, initial=initial_backup(sel, filt.n_backups), unblock=getattr(sel, "unblock", None))
    return sel, sup, world_seed


def _schedule(scenario: Scenario, sim: SimConfig, hindsight: Optional[LabelConfig], duration: Optional[float]):
    """(steps, store the flows every .. steps, a hindsight label every .. steps; 0 = never)."""
    n_steps = max(int(round((duration if duration is not None else scenario.duration) * scenario.rate)), 1)
    flow_every = max(int(round(sim.flow_every * scenario.rate)), 1) if sim.flow_every > 0 else 0
    label_every = max(int(round(hindsight.every * scenario.rate)), 1) if hindsight is not None else 0
    return n_steps, flow_every, label_every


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
                       ("label", label), ("hindsight", hindsight_label), ("unblocked", res.unblocked.value)):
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
        unblocked=arr["unblocked"].astype(str),
    )


def fork(obj):
    """An independent copy of a driver or world (for rollouts)."""
    return copy.deepcopy(obj)
