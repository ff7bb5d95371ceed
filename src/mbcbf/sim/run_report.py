"""`make demo`'s report: a ROS run's log (mbcbf.ros.run_log's config.yaml + run.npz) -> metrics.json and plots.

metrics.json holds ``Episode.metrics()`` of the run, the blocked-driver metric included
(``blocked_share``, ``blocked_longest`` [s], with the rule of config/sim.yaml's ``blocked`` section
in ``blocked_rule``); safety.png shades the blocked stretches.  A run has no single goal (its
``reached_goal`` is false), so for a run driven by the scripted pad (``scripted_joy/legs`` in the
params) ``legs`` lists each leg of the looped plan with the closest approach to its goal and
whether it came within the scenario tolerance (``mbcbf.sim.Scenario.tolerance``, 0.3 m), and
``legs_reached`` counts the complete legs that did.  ``stop_steps`` counts the statuses that stopped.

Reads only the two files (no ROS): the log's arrays go to ``Episode.from_arrays`` and
``plots.write_report``.  Usage::

    python -m mbcbf.sim.run_report --run OUT
"""
import argparse
import json
import math
import os
from dataclasses import asdict
from typing import Dict, List, Optional

import numpy as np

from ..config import load_yaml
from ..obstacles import Obstacle, Segment

CONFIG, ARRAYS = "config.yaml", "run.npz"  # written by mbcbf.ros.run_log
EPISODE_ARRAYS = ("t", "states", "u", "u_des", "backup", "h", "requested", "fallback", "solve_time", "label")


def leg_report(t: np.ndarray, states: np.ndarray, legs: List[Dict], t0: float, tolerance: float) -> List[Dict]:
    """Per leg of the looped plan, started at t0 (the first label press): its window, the closest approach
    to its goal [m] and whether that is within ``tolerance``; ``complete`` is False for the leg cut by the end."""
    out, start, i = [], float(t0), 0
    while legs and start < t[-1]:
        leg = legs[i % len(legs)]
        end = start + float(leg["duration"])
        sel = (t >= start) & (t < end)
        if sel.any():
            d = np.hypot(states[sel, 0] - leg["goal"][0], states[sel, 1] - leg["goal"][1])
            out.append({"leg": i, "intention": leg["intention"], "goal": [float(g) for g in leg["goal"]],
                        "start": round(start - float(t[0]), 2), "closest": float(d.min()),
                        "reached": bool(d.min() <= tolerance), "complete": bool(end <= t[-1])})
        start, i = end, i + 1
    return out


def write(run: str, out: Optional[str] = None) -> Dict[str, str]:
    """metrics.json and the plots of the run logged in directory ``run`` (into ``out``, default ``run``)."""
    from .episode import Episode, default_blocked
    from .plots import write_report
    from .scenarios import Scenario

    out = out or run
    config = load_yaml(os.path.join(run, CONFIG))
    with np.load(os.path.join(run, ARRAYS)) as data:
        arrays = {k: data[k] for k in EPISODE_ARRAYS}
        label_t0, stop_steps = float(data["label_t0"]), int(data["stop_steps"])
    obstacles = [Segment(**o) if "x1" in o else Obstacle(**o) for o in config.get("obstacles") or []]
    backups = config.get("backups")  # the filter's backup set (a log without it: the backups the run used)
    ep = Episode.from_arrays(obstacles=obstacles, name="demo", selector="ros", v_max=config["v_max"],
                             w_max=config["w_max"], n_backups=len(backups) if backups else None, **arrays)
    paths = write_report(ep, out)
    with open(paths["metrics"]) as fh:
        metrics = json.load(fh)
    legs = ((config.get("params") or {}).get("scripted_joy") or {}).get("legs")
    if legs and math.isfinite(label_t0):
        tolerance = Scenario.__dataclass_fields__["tolerance"].default
        metrics["legs"] = leg_report(arrays["t"], arrays["states"], legs, label_t0, tolerance)
        done = [leg for leg in metrics["legs"] if leg["complete"]]
        metrics["legs_reached"] = f"{sum(leg['reached'] for leg in done)} of {len(done)} complete legs"
    metrics["stop_steps"] = stop_steps
    metrics["blocked_rule"] = {k: list(v) if isinstance(v, tuple) else v
                               for k, v in asdict(default_blocked()).items()}  # config/sim.yaml's blocked section
    with open(paths["metrics"], "w") as fh:
        json.dump(metrics, fh, indent=2)
    return paths


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="directory with mbcbf.ros.run_log's config.yaml and run.npz")
    ap.add_argument("--out", help="where to write (default: --run)")
    args = ap.parse_args(argv)
    for name, path in write(args.run, args.out).items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
