"""Benchmark: simulated closed-loop steps per second (driver + selector + filter + plant).

    bash scripts/with_env.sh python -m mbcbf.sim.bench [--repeat 3]

Prints, per bundled scenario and selector, the steps per second (best of ``repeat`` runs) and the
real-time factor at the scenario's rate.  The first filter per process compiles the numba kernels;
that warm-up is excluded.
"""
import argparse
import time
from typing import List, Optional

from .. import BackupFilter
from .episode import run_episode
from .scenarios import load_scenario

SCENARIOS = ("pass-left", "approach-and-stop", "two-obstacles", "moving-obstacle")
SELECTORS = (0, "least-intervention")


def bench(scenarios=SCENARIOS, selectors=SELECTORS, repeat: int = 3) -> List[dict]:
    filt = BackupFilter()
    run_episode(load_scenario("pass-left"), selector=0, seed=0, filt=filt, duration=0.5)  # compile / warm up
    rows = []
    for name in scenarios:
        sc = load_scenario(name)
        for sel in selectors:
            best, steps = float("inf"), 0
            for _ in range(repeat):
                t0 = time.perf_counter()
                ep = run_episode(sc, selector=sel, seed=0, filt=filt)
                best = min(best, time.perf_counter() - t0)
                steps = len(ep.t)
            rows.append({"scenario": name, "selector": str(sel), "steps": steps, "steps_per_s": steps / best,
                         "realtime_factor": steps / best / sc.rate})
    return rows


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m mbcbf.sim.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per case; the best counts")
    args = ap.parse_args(argv)
    print(f"{'scenario':20s} {'selector':20s} {'steps':>6s} {'steps/s':>9s} {'x realtime':>10s}")
    for r in bench(repeat=args.repeat):
        print(f"{r['scenario']:20s} {r['selector']:20s} {r['steps']:6d} {r['steps_per_s']:9.0f} "
              f"{r['realtime_factor']:10.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
