"""`make demo`'s run log: a ROS run's bag + its params -> config.yaml and run.npz (no simulator code).

config.yaml holds the run's params with the obstacles as [{x, y, vx, vy, radius}] (discs) and
[{x1, y1, x2, y2, margin}] (the walls and box edges of the map the static_obstacles or sim_sensors
node loaded) and v_max, w_max on top.  run.npz holds the filtering steps (stops and the warm-up
left out) lined up with the odometry and the driver's labels: t, states, u, u_des, backup, h,
requested, fallback, solve_time, label (the arrays of ``mbcbf.sim.Episode.from_arrays``), plus
``label_t0`` (bag time of the first label press, NaN without one) and ``stop_steps`` (statuses
that stopped).  mbcbf.sim.run_report turns the two files into metrics.json and the plots.

Reads the bag with Debian's rosbag (no master needed).  Usage::

    python -m mbcbf.ros.run_log --bag OUT/run.bag --params OUT/params.yaml --out OUT
"""
import argparse
import os
from typing import Dict, List, Optional

import numpy as np
import yaml

from ..config import load_yaml
from . import params as P

STATUS, ODOM, LABEL = "/mbcbf/safety_status", "/mbcbf/odom", "/mbcbf/backup_label"
CONFIG, ARRAYS = "config.yaml", "run.npz"  # the file names mbcbf.sim.run_report reads


def effective_config(all_params: Dict) -> Dict:
    """The run's params, with the obstacles as [{x, y, vx, vy, radius}] (discs) and [{x1, y1, x2, y2, margin}]
    (the walls and box edges of the map the static_obstacles or sim_sensors node loaded), v_max, w_max and the
    filter's backup names on top."""
    filt = all_params.get("safety_filter", {})
    cfg = P.filter_config(filt)
    obstacles = [o.to_dict() for o in P.obstacles(filt.get("static_obstacles"))]
    static = all_params.get("static_obstacles") or {}
    map_file = static.get("map") or (all_params.get("sim_sensors") or {}).get("map")
    if map_file:
        from ..maps import load_map

        obstacles += [o.to_dict() for o in load_map(map_file, margin=static.get("margin")).obstacles()]
        obstacles += [o.to_dict() for o in P.obstacles(static.get("obstacles"))]
    return {"obstacles": obstacles, "v_max": cfg.v_max, "w_max": cfg.w_max, "backups": list(cfg.backups),
            "params": all_params}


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


def write(bag: str, params_file: str, out: str) -> Dict[str, str]:
    """OUT/config.yaml and OUT/run.npz of the run (module docstring); returns their paths."""
    all_params = load_yaml(params_file)
    config = effective_config(all_params)
    paths = {"config": os.path.join(out, CONFIG), "arrays": os.path.join(out, ARRAYS)}
    with open(paths["config"], "w") as fh:
        yaml.safe_dump(config, fh, sort_keys=False)
    series = read_bag(bag)
    arrays = episode_arrays(series)
    arrays["label_t0"] = np.array(series[LABEL][0][0] if series[LABEL] else np.nan)
    arrays["stop_steps"] = np.array(sum(1 for _, m in series[STATUS] if len(m.in_backup_set) == 0))
    np.savez(paths["arrays"], **arrays)
    return paths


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
