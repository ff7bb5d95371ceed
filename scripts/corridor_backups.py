"""Issue 18's corridor test, three vs four backups: a straight corridor, walls of discs, a driver down the middle.

Walls: discs of radius ``--disc`` (5 cm) plus the 0.45 m buffer, every ``--spacing`` (0.1 m) along both walls, from
0.5 m behind the start to 0.5 m past the far end; the driver goes for the far end (``--length``, 12 m) on the
centre line (mbcbf.sim's "go-to-goal" driver).  Prints one markdown row per (width, backup set, selector, seed):
whether it reached the end, when, the blocked share and longest blocked stretch (config/sim.yaml's rule) and the
smallest true h.

    bash scripts/with_env.sh python scripts/corridor_backups.py --widths 1.6,1.3 --sets 3,4 \\
        --selectors learned,least-intervention --seeds 0,1
"""
import argparse
import dataclasses
import json
import sys
import time

import numpy as np

from mbcbf import FilterConfig, Obstacle
from mbcbf.backups import PAPER_BACKUPS
from mbcbf.sim.config import CONFIG_DIR, load_sim_yaml
from mbcbf.sim.episode import run_episode
from mbcbf.sim.learned_flags import register_learned
from mbcbf.sim.scenarios import Scenario

BUFFER = 0.45  # [m] half the robot's length, as the stack's default obstacles


def corridor(width: float, length: float = 12.0, disc: float = 0.05, spacing: float = 0.1,
             duration: float = 25.0) -> Scenario:
    xs = np.arange(-0.5, length + 0.5 + 1e-9, spacing)
    walls = [Obstacle(float(x), side * width / 2.0, radius=disc + BUFFER) for side in (1.0, -1.0) for x in xs]
    return Scenario(start=(0.0, 0.0, 0.0), obstacles=walls, goal=(length, 0.0), duration=duration,
                    name=f"corridor-{width:g}", driver={"intention": "go-to-goal"})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--widths", default="1.6,1.3")
    ap.add_argument("--sets", default="3,4", help="3: the paper's three backups; 4: with k_b3 stop; "
                    "4a: with k_b3 stop and holding_last false (stop one more backup)")
    ap.add_argument("--selectors", default="learned,least-intervention")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--length", type=float, default=12.0)
    ap.add_argument("--duration", type=float, default=25.0)
    ap.add_argument("--json", default=None, help="also write the rows as JSON here")
    args = ap.parse_args(argv)
    register_learned()
    sim, drv, _, _ = load_sim_yaml()
    base = FilterConfig.from_yaml(str(CONFIG_DIR / "default.yaml"))
    four = PAPER_BACKUPS + ("stop",)
    sets = {"3": (PAPER_BACKUPS, True), "4": (four, True), "4a": (four, False)}
    rows = []
    print("| width [m] | backups | selector | seed | reached end | time [s] | blocked | longest blocked [s] "
          "| min h [m] | stop share | x at the end [m] | mean step [ms] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for width in (float(w) for w in args.widths.split(",")):
        sc = corridor(width, args.length, duration=args.duration)
        for key in args.sets.split(","):
            names, last = sets[key]
            cfg = dataclasses.replace(base, backups=names, holding_last=last)
            for sel in args.selectors.split(","):
                for seed in (int(s) for s in args.seeds.split(",")):
                    t0 = time.time()
                    ep = run_episode(sc, selector=sel, seed=seed, filter_config=cfg, sim=sim, driver_params=drv)
                    m = ep.metrics()
                    share = m["backup_share"][3] if len(m["backup_share"]) > 3 else 0.0
                    row = {"width": width, "backups": key, "selector": sel, "seed": seed,
                           "reached": m["reached_goal"], "time_to_goal": m["time_to_goal"],
                           "blocked_share": m["blocked_share"], "blocked_longest": m["blocked_longest"],
                           "min_h": m["min_h"], "stop_share": share, "x_end": float(ep.final_state[0]),
                           "mean_solve_ms": m["mean_solve_ms"],
                           "wall_s": time.time() - t0}
                    rows.append(row)
                    ttg = f"{row['time_to_goal']:.1f}" if row["time_to_goal"] is not None else "-"
                    print(f"| {width:g} | {row['backups']} | {sel} | {seed} | {'yes' if row['reached'] else 'no'} "
                          f"| {ttg} | {100 * row['blocked_share']:.1f} % | {row['blocked_longest']:.2f} "
                          f"| {row['min_h']:.3f} | {100 * share:.0f} % | {row['x_end']:.2f} "
                          f"| {row['mean_solve_ms']:.1f} |", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
