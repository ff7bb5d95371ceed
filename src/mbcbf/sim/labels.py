"""Hindsight labels: which backup lets the driver's maneuver go on with the least intervention.

The rule (``hindsight_label``), evaluated at time t from the true state:

1. For each evasive backup i (the paper's k_b0-k_b2; a holding one such as k_b3 stop costs inf: the
   labels are the intention model's outputs), fork the driver and the plant and roll the closed loop out for ``horizon``
   seconds with the Supervisor (started from the active backup) asked for i at every step.
2. cost_i = mean over the rollout of |u - u_des| + ``fallback_cost`` * (seconds in which the
   filter could not use i: a fallback, or another backup in use) / horizon.
3. The candidates are the backups whose cost lies within ``tie_tol`` of the smallest.  The label is
   the driver's own label (its intention) when it is a candidate, else the active backup when it
   is one, else the cheapest.  Far from any obstacle nothing intervenes, every backup ties and the
   label is the driver's intention.

The rollouts see no odometry noise and do not advance the episode's random streams.
"""
import copy
from dataclasses import replace
from typing import Optional

import numpy as np

from .. import BackupFilter, Supervisor
from ..reasons import FALLBACKS
from .config import LabelConfig
from .scenarios import Scenario
from .world import World


def rollout_costs(scenario: Scenario, driver, filt: BackupFilter, world: World, t: float, active: int,
                  config: LabelConfig, u_des: Optional[np.ndarray] = None) -> np.ndarray:
    """cost_i of each backup from (world.state, t), shape (n_backups,); see the module docstring.

    ``u_des`` is the driver's command already taken at t (so the fork does not call it twice).
    """
    n_steps = max(int(round(config.horizon * scenario.rate)), 1)
    costs = np.full(filt.n_backups, np.inf)  # a holding backup (k_b3 stop) is no label: the model never outputs it
    for i in (i for i in range(filt.n_backups) if i not in filt.holding):
        drv, plant = copy.deepcopy(driver), copy.deepcopy(world)
        plant.config = replace(plant.config, odom_noise_xy=0.0, odom_noise_theta=0.0)
        sup = Supervisor(filt, initial=active, unblock=False)  # each backup on its own
        intervention, missed = 0.0, 0
        for k in range(n_steps):
            tk = t + k * scenario.dt
            cmd = u_des if (k == 0 and u_des is not None) else np.asarray(drv(tk, plant.state.copy(), scenario), float)
            res = sup.step(plant.state, cmd, scenario.obstacles_at(tk), i, t=tk)
            intervention += res.intervention
            missed += int(res.backup != i or res.fallback in FALLBACKS)
            plant.step(res.u)
        costs[i] = intervention / n_steps + config.fallback_cost * missed / n_steps
    return costs


def choose_label(costs: np.ndarray, own_label: int, active: int, tie_tol: float) -> int:
    """Among the backups within tie_tol of the cheapest: own_label, else active, else the cheapest."""
    costs = np.asarray(costs, dtype=float)
    candidates = set(np.flatnonzero(costs <= costs.min() + tie_tol).tolist())
    for preferred in (own_label, active):
        if preferred in candidates:
            return int(preferred)
    return int(np.argmin(costs))


def hindsight_label(scenario: Scenario, driver, filt: BackupFilter, world: World, t: float, active: int,
                    config: LabelConfig, u_des: Optional[np.ndarray] = None) -> int:
    """The hindsight label at t (see the module docstring)."""
    label_fn = getattr(driver, "label", None)
    own = int(label_fn(t)) if callable(label_fn) else -1
    costs = rollout_costs(scenario, driver, filt, world, t, active, config, u_des)
    return choose_label(costs, own, active, config.tie_tol)


class HindsightSelector:
    """Requests the hindsight label, recomputed every ``config.every`` seconds (selector "hindsight").

    An upper-bound reference for an intention estimator: it looks ahead with a copy of the driver,
    which no estimator can.  Slow (about 3 * horizon * rate filter steps per label).
    """

    name = "hindsight"

    def __init__(self, context, config: Optional[LabelConfig] = None):
        if context.scenario is None or context.driver is None:
            raise ValueError("the 'hindsight' selector needs the episode's scenario and driver")
        self.context = context
        self.config = config if config is not None else LabelConfig()
        label_fn = getattr(context.driver, "label", None)
        self.initial = int(label_fn(0.0)) if callable(label_fn) else 0
        self.reset()

    def reset(self) -> None:
        self._label, self._t_next = self.initial, 0.0

    def choose(self, t, state, u_des, obstacles, last):
        if t + 1e-9 >= self._t_next:
            ctx = self.context
            active = last.backup if last is not None else self.initial
            world = World(state, ctx.scenario.dt)
            self._label = hindsight_label(ctx.scenario, ctx.driver, ctx.filter, world, t, active, self.config,
                                          np.asarray(u_des, dtype=float))
            self._t_next = t + self.config.every
        return self._label
