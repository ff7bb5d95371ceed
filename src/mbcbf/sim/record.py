"""The record of one simulated (or recorded) run: ``Episode``, its per-step arrays and its metrics.

``mbcbf.sim.episode.run_episode`` makes one in the simulator, ``Episode.from_arrays`` from a recorded ROS run.
"""
import math
from dataclasses import dataclass, field
from typing import Any, Dict, Optional

import numpy as np

from ..footprint import Footprint
from ..reasons import FALLBACKS
from .blocked import blocked_mask, longest_run, stalled_longest
from .config import BlockedConfig
from .scenarios import Scenario
from .world import true_h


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
    # (N,) the never-block law's reason per step (mbcbf.reasons.Unblock values as str, "" where it did not act);
    # None where the run did not record it (a ROS run's log)
    unblocked: Optional[np.ndarray] = None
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
            "stalled_longest": stalled_longest(self.t, self.states, self.u_des, self.label, blocked,
                                               final_state=self.final_state, dt=self.scenario.dt),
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


STEP_COLUMNS = ("t", "x", "y", "theta", "v", "w", "v_des", "w_des", "backup", "requested", "fallback", "unblocked",
                "h", "intervention", "solve_ms", "label")  # steps.csv, one row per control step


def write_steps(ep: Episode, path) -> None:
    """steps.csv: one row per control step of ``ep`` (STEP_COLUMNS): the true pose, the safe and the driver's
    command, the backup used and asked for, the filter's fallback rule and the never-block law's reason (empty where
    neither acted, or where the run did not record the law: a ROS run), the true h, |u - u_des|, the step's solve
    time [ms] and the driver's label (-1: none).  What a trace needs without a script."""
    import csv

    unblocked = ep.unblocked if ep.unblocked is not None else np.full(len(ep.t), "", dtype=object)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(STEP_COLUMNS)
        for k in range(len(ep.t)):
            x, u, d = ep.states[k], ep.u[k], ep.u_des[k]
            w.writerow([f"{ep.t[k]:.4f}", f"{x[0]:.6f}", f"{x[1]:.6f}", f"{x[2]:.6f}", f"{u[0]:.6f}", f"{u[1]:.6f}",
                        f"{d[0]:.6f}", f"{d[1]:.6f}", int(ep.backup[k]), int(ep.requested[k]), ep.fallback[k],
                        unblocked[k], f"{ep.h[k]:.6f}", f"{ep.intervention[k]:.6f}",
                        f"{ep.solve_time[k] * 1e3:.4f}", int(ep.label[k])])


def _count_backups(backup: np.ndarray, requested, flows) -> int:
    """A recorded run's backup count: the flows' second axis, else the largest index used + 1, at least 3."""
    shaped = np.asarray(flows) if flows is not None else None
    if shaped is not None and shaped.ndim == 4 and shaped.shape[0]:
        return int(shaped.shape[1])
    used = [int(backup.max()) + 1] if len(backup) else []
    if requested is not None and len(requested):
        used.append(int(np.max(requested)) + 1)
    return max([3] + used)


def _finite_or_none(x: float) -> Optional[float]:
    return float(x) if math.isfinite(x) else None
