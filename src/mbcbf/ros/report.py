"""`make demo`'s report: a ROS run's bag + its params -> config.yaml, metrics.json and the plots.

metrics.json holds ``Episode.metrics()`` of the run, the blocked-driver metric included
(``blocked_share``, ``blocked_longest`` [s], with the rule of config/sim.yaml's ``blocked`` section
in ``blocked_rule``); safety.png shades the blocked stretches.  A run has no single goal (its
``reached_goal`` is false), so for a run driven by the scripted pad (``scripted_joy/legs`` in the
params) ``legs`` lists each leg of the looped plan with the closest approach to its goal and
whether it came within the scenario tolerance (``mbcbf.sim.Scenario.tolerance``, 0.3 m), and
``legs_reached`` counts the complete legs that did.

Reads the bag with Debian's rosbag (no master needed), lines the filter's SafetyStatus up with the
odometry and the driver's labels, and hands the arrays to the SIM helper's
``Episode.from_arrays`` / ``plots.write_report``.  Usage::

    python -m mbcbf.ros.report --bag OUT/run.bag --params OUT/params.yaml --out OUT
"""
import argparse
import json
from typing import Dict, List, Optional

import numpy as np
import yaml

from . import params as P

STATUS, ODOM, LABEL = "/mbcbf/safety_status", "/mbcbf/odom", "/mbcbf/backup_label"


def effective_config(all_params: Dict) -> Dict:
    """The run's params, with the obstacles as [{x, y, vx, vy, radius}] (discs) and [{x1, y1, x2, y2, margin}]
    (the walls and box edges of the map the static_obstacles or sim_sensors node loaded), v_max, w_max on top."""
    filt = all_params.get("safety_filter", {})
    cfg = P.filter_config(filt)
    obstacles = [o.to_dict() for o in P.obstacles(filt.get("static_obstacles"))]
    static = all_params.get("static_obstacles") or {}
    map_file = static.get("map") or (all_params.get("sim_sensors") or {}).get("map")
    if map_file:
        from ..maps import load_map

        obstacles += [o.to_dict() for o in load_map(map_file, margin=static.get("margin")).obstacles()]
        obstacles += [o.to_dict() for o in P.obstacles(static.get("obstacles"))]
    return {"obstacles": obstacles, "v_max": cfg.v_max, "w_max": cfg.w_max, "params": all_params}


def read_bag(path: str) -> Dict[str, List]:
    """(t, msg) lists of the status, odometry and label topics, by bag record time."""
    import rosbag

    out = {STATUS: [], ODOM: [], LABEL: []}
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages(topics=list(out)):
            out[topic].append((t.to_sec(), msg))
    return out


def _held(times: np.ndarray, values: np.ndarray, at: np.ndarray, default) -> np.ndarray:
    """Zero-order hold of (times, values) sampled at ``at``."""
    idx = np.searchsorted(times, at, side="right") - 1
    out = np.where(idx >= 0, values[np.clip(idx, 0, None)] if len(values) else default, default)
    return out


def episode_arrays(series: Dict[str, List]) -> Dict[str, np.ndarray]:
    """Arrays for Episode.from_arrays from the filtering steps (stops and the warm-up left out)."""
    from ..geometry import yaw_from_quaternion
    from ..reasons import Fallback

    steps = [(t, m) for t, m in series[STATUS] if len(m.in_backup_set) > 0]
    if not steps or not series[ODOM]:
        raise ValueError("the bag has no filtered steps or no odometry: did the run start?")
    t = np.array([s[0] for s in steps])
    odom_t = np.array([s[0] for s in series[ODOM]])
    poses = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, yaw_from_quaternion(m.pose.pose.orientation)]
                      for _, m in series[ODOM]])
    idx = np.clip(np.searchsorted(odom_t, t, side="right") - 1, 0, len(odom_t) - 1)
    label_t = np.array([s[0] for s in series[LABEL]])
    label_v = np.array([s[1].backup for s in series[LABEL]], dtype=int)
    return {
        "t": t, "states": poses[idx],
        "u": np.array([[m.u.linear.x, m.u.angular.z] for _, m in steps]),
        "u_des": np.array([[m.u_des.linear.x, m.u_des.angular.z] for _, m in steps]),
        "backup": np.array([m.active_backup for _, m in steps]), "h": np.array([m.h for _, m in steps]),
        "requested": np.array([m.requested_backup for _, m in steps]),
        "fallback": np.array([Fallback.from_status(m.qp_status).value if m.fallback else "" for _, m in steps]),
        "solve_time": np.array([m.solve_time for _, m in steps]),
        "label": _held(label_t, label_v, t, -1).astype(int),
    }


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


def write(bag: str, params_file: str, out: str) -> Dict[str, str]:
    from ..obstacles import Obstacle, Segment
    from ..sim.episode import Episode
    from ..sim.plots import write_report

    with open(params_file) as fh:
        all_params = yaml.safe_load(fh) or {}
    config = effective_config(all_params)
    with open(f"{out}/config.yaml", "w") as fh:
        yaml.safe_dump(config, fh, sort_keys=False)
    arrays = episode_arrays(read_bag(bag))
    obstacles = [Segment(**o) if "x1" in o else Obstacle(**o) for o in config["obstacles"]]
    ep = Episode.from_arrays(obstacles=obstacles, name="demo", selector="ros",
                             v_max=config["v_max"], w_max=config["w_max"], **arrays)
    paths = write_report(ep, out)
    with open(paths["metrics"]) as fh:
        metrics = json.load(fh)
    series = read_bag(bag)
    status = series[STATUS]
    legs = (all_params.get("scripted_joy") or {}).get("legs")
    if legs and series[LABEL]:
        from ..sim.scenarios import Scenario

        tolerance = Scenario.__dataclass_fields__["tolerance"].default
        metrics["legs"] = leg_report(arrays["t"], arrays["states"], legs, series[LABEL][0][0], tolerance)
        done = [leg for leg in metrics["legs"] if leg["complete"]]
        metrics["legs_reached"] = f"{sum(leg['reached'] for leg in done)} of {len(done)} complete legs"
    metrics["stop_steps"] = sum(1 for _, m in status if len(m.in_backup_set) == 0)
    from dataclasses import asdict

    from ..sim.episode import default_blocked

    metrics["blocked_rule"] = {k: list(v) if isinstance(v, tuple) else v
                               for k, v in asdict(default_blocked()).items()}  # config/sim.yaml's blocked section
    with open(paths["metrics"], "w") as fh:
        json.dump(metrics, fh, indent=2)
    return {"config": f"{out}/config.yaml", **paths}


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bag", required=True)
    ap.add_argument("--params", required=True, help="rosparam dump of the run")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    for name, path in write(args.bag, args.params, args.out).items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
