"""ROS-free closed-loop simulation of the safety filter, scripted drivers and evaluation.

    from mbcbf import Obstacle
    from mbcbf.sim import Scenario, run_episode, load_scenario
    ep = run_episode(Scenario(start=(0, 0, 0), obstacles=[Obstacle(4, 0)], goal=(8, 0), duration=25.0,
                              driver={"intention": "pass-left"}), selector=0, seed=1)
    ep.reached_goal, ep.time_to_goal, ep.min_h
    ep.t, ep.states, ep.u, ep.u_des, ep.backup, ep.h, ep.label   # per-step arrays

Modules: world (plant), scenarios, drivers, selectors (the hook for "learned"), episode, labels
(hindsight labels), evaluation, plots, cli, bench.
"""
from .config import DriverParams, EvalConfig, LabelConfig, SimConfig, load_sim_yaml
from .drivers import INTENTIONS, LABELS, ScriptedDriver, make_driver
from .episode import Episode, run_episode
from .scenarios import Scenario, bundled_scenarios, load_scenario, random_scenario
from .selectors import SelectorContext, make_selector, register_selector
from .world import World

__all__ = [
    "INTENTIONS", "LABELS", "DriverParams", "Episode", "EvalConfig", "LabelConfig", "Scenario", "ScriptedDriver",
    "SelectorContext", "SimConfig", "World", "bundled_scenarios", "load_scenario", "load_sim_yaml", "make_driver",
    "make_selector", "random_scenario", "register_selector", "run_episode",
]
