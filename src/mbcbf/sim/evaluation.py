"""``mbcbf eval``: N seeded scenarios x selectors, summarised per selector (and per family).

Random mode: scenario i is ``random_scenario(np.random.default_rng(seed + i))``.  Family mode
(``run_eval(..., families=[...])``, ``mbcbf eval --families all``): n scenarios of each named
family of ``mbcbf.sim.families``.  Each scenario's episodes all use the same episode seed, so every
selector meets the same scenario and the same driver noise.  Per selector (and family) the summary
holds the goal-reach rate, the mean time to goal (over the episodes that reached it), the smallest
min h over all episodes, the mean intervention |u - u_des|, the mean number of fallback steps per
episode, the mean share of the run the driver was blocked, the longest blocked stretch and the number of
episodes whose true h went below 0 (``unsafe``).
"""
import csv
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np

from .. import BackupFilter, FilterConfig
from .config import DriverMetricsConfig, DriverParams, SimConfig
from .driver_metrics import METRIC_KEYS as DRIVER_METRIC_KEYS
from .drivers import make_driver
from .episode import run_episode
from .scenarios import random_scenario
from .selectors import selector_name

COLUMNS = ("family", "selector", "episodes", "reach_rate", "time_to_goal", "min_h", "mean_intervention", "fallbacks",
           "switches", "blocked_share", "blocked_longest", "stalled_longest", "unsafe")


DRIVER_COLUMNS = DRIVER_METRIC_KEYS + ("path_ratio", "request_accuracy")


def run_eval(n: int, selectors: Sequence, seed: int = 0, duration: float = 25.0,
             filter_config: Optional[FilterConfig] = None, sim: Optional[SimConfig] = None,
             driver_params: Optional[DriverParams] = None, progress: bool = True,
             selector_options: Optional[Dict[str, Any]] = None,
             families: Optional[Sequence[str]] = None,
             metrics_config: Optional[DriverMetricsConfig] = None, buildings=None, view=None,
             blocked=None) -> List[Dict[str, Any]]:
    """Per-episode metrics rows (Episode.metrics(), the driver metrics of ``mbcbf.sim.driver_metrics``
    and ``request_accuracy``, plus ``kind``, ``family``, ``driver`` and ``index``).

    n random scenarios x selectors, or with ``families`` n scenarios of each family x selectors;
    ``buildings`` (a BuildingConfig) sets the building families' margin (default config/sim.yaml's);
    ``view(scenario, seed)`` makes each episode's run_episode ``view`` (what the filter is given; default the truth);
    ``blocked`` (a BlockedConfig) is the blocked-driver rule of the metrics (default config/sim.yaml's).
    """
    from .families import family_scenarios

    if n < 1:
        raise ValueError(f"n must be >= 1; got {n}")
    if not selectors:
        raise ValueError("at least one selector is needed")
    if families:
        scenarios = [(f, i, sc) for f in families
                     for i, sc in enumerate(family_scenarios(f, n, seed, duration, buildings))]
    else:
        scenarios = [("random", i, random_scenario(np.random.default_rng(seed + i), duration=duration))
                     for i in range(n)]
    jobs = [(f, i, sc, s) for f, i, sc in scenarios for s in selectors]
    bar = _progress(len(jobs), progress)
    rows = []
    for family, i, sc, spec in jobs:
        # a fresh filter per episode: its OSQP workspaces are warm-started, so a shared one made an episode's
        # outcome depend on the episodes run before it (the same family gave 80 % or 83 % by grouping)
        ep = run_episode(sc, selector=spec, seed=seed + i, filt=BackupFilter(filter_config), sim=sim,
                         driver_params=driver_params,
                         selector_options=selector_options if spec == "learned" else None,
                         view=view(sc, seed + i) if view is not None else None)
        row = ep.metrics(blocked)
        drv = sc.driver or {}
        row.update(index=i, kind=sc.name, family=family, driver=drv.get("kind", drv.get("intention")))
        row.update(_driver_row(ep, sc, driver_params, metrics_config, blocked))
        rows.append(row)
        bar.set_postfix_str(f"{sc.name} {selector_name(spec)}", refresh=False)
        bar.update(1)
    bar.close()
    return rows


def _driver_row(ep, scenario, driver_params, config, blocked=None) -> Dict[str, Any]:
    """The driver metrics of one episode, and ``request_accuracy``: the share of steps on which the
    selector requested the driver's own label (None when the driver has no label)."""
    from .driver_metrics import driver_stop_point, episode_driver_metrics

    stop = None
    if scenario.driver is not None:
        stop = driver_stop_point(ep, make_driver(scenario.driver, driver_params))
    row = episode_driver_metrics(ep, stop, config, blocked)
    has_label = len(ep.label) and np.all(ep.label >= 0)
    row["request_accuracy"] = float(np.mean(ep.requested == ep.label)) if has_label else None
    return row


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="mbcbf eval", unit="episode", disable=not enabled)


def summarise(rows: Iterable[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """One row per (family, selector) (in first-seen order) with the COLUMNS."""
    by: Dict[Any, List[Dict[str, Any]]] = {}
    for r in rows:
        by.setdefault((r.get("family", "random"), r["selector"]), []).append(r)
    out = []
    for (family, name), rs in by.items():
        ttg = [r["time_to_goal"] for r in rs if r["reached_goal"]]
        min_h = [r["min_h"] for r in rs if r["min_h"] is not None]
        out.append({
            "family": family, "selector": name, "episodes": len(rs),
            "reach_rate": float(np.mean([r["reached_goal"] for r in rs])),
            "time_to_goal": float(np.mean(ttg)) if ttg else float("nan"),
            "min_h": float(min(min_h)) if min_h else float("inf"),
            "mean_intervention": float(np.mean([r["mean_intervention"] for r in rs])),
            "fallbacks": float(np.mean([r["fallbacks"] for r in rs])),
            "switches": float(np.mean([r["switches"] for r in rs])),
            "blocked_share": float(np.mean([r["blocked_share"] for r in rs])),
            "blocked_longest": float(max(r["blocked_longest"] for r in rs)),
            "stalled_longest": float(max(r.get("stalled_longest", 0.0) for r in rs)),
            "unsafe": int(sum(1 for h in min_h if h < 0.0)),
        })
    return out


def markdown_table(summary: Sequence[Dict[str, Any]]) -> str:
    """The summary as a markdown table (mean intervention = mean over steps of the norm of u - u_des;
    blocked = mean share of the run the driver was blocked, longest = the longest blocked stretch, longest stall =
    the longest stretch the driver pushed and the robot stayed within config/sim.yaml's stall radius,
    ``stalled_longest``)."""
    head = ("family", "selector", "episodes", "goal reached", "time to goal [s]", "min h [m]", "mean intervention",
            "fallback steps / ep.", "switches / ep.", "blocked", "longest blocked [s]", "longest stall [s]",
            "h < 0 ep.")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in summary:
        lines.append(f"| {r['family']} | {r['selector']} | {r['episodes']} | {100 * r['reach_rate']:.0f}% | "
                     f"{r['time_to_goal']:.2f} | {r['min_h']:.3f} | {r['mean_intervention']:.3f} | "
                     f"{r['fallbacks']:.1f} | {r['switches']:.1f} | {100 * r['blocked_share']:.1f}% | "
                     f"{r['blocked_longest']:.2f} | {r.get('stalled_longest', 0.0):.2f} | {r.get('unsafe', 0)} |")
    return "\n".join(lines) + "\n"


def write_tables(rows: Sequence[Dict[str, Any]], out_dir,
                 metrics_config: Optional[DriverMetricsConfig] = None) -> Dict[str, str]:
    """summary.md, summary.csv, episodes.csv, reach.png, families.png and the driver tables
    (``write_driver_tables``) under out_dir; returns their paths."""
    from .plots import save
    from .summary_plots import plot_families, plot_reach

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = summarise(rows)
    paths = {"markdown": out / "summary.md", "csv": out / "summary.csv", "episodes": out / "episodes.csv",
             "reach": out / "reach.png"}
    fams = list(dict.fromkeys(r["family"] for r in summary))
    what = "random scenarios" if fams == ["random"] else f"scenarios per family ({', '.join(fams)})"
    paths["markdown"].write_text(f"# mbcbf eval: {summary[0]['episodes']} {what} per selector\n\n"
                                 + markdown_table(summary))
    _write_csv(paths["csv"], summary, COLUMNS)
    ep_cols = ("family", "index", "kind", "driver", "selector", "seed", "reached_goal", "time_to_goal", "min_h",
               "mean_intervention", "fallbacks", "switches", "steps", "label_agreement", "mean_solve_ms",
               "blocked_share", "blocked_longest", "stalled_longest")
    _write_csv(paths["episodes"], rows, ep_cols + DRIVER_COLUMNS)
    if fams == ["random"]:
        save(plot_reach(summary), paths["reach"])
    else:
        del paths["reach"]
    paths["families"] = out / "families.png"
    save(plot_families(summary), paths["families"])
    paths.update(write_driver_tables(rows, out, metrics_config))
    with open(paths["markdown"], "a") as fh:  # the driver metrics belong to the summary too
        fh.write("\n" + paths["driver"].read_text().replace("# What the driver feels", "## What the driver feels", 1))
    return {k: str(v) for k, v in paths.items()}


PAIRS = (("learned", "least-intervention"), ("oracle", "least-intervention"))  # paired comparisons, when both ran


def write_driver_tables(rows: Sequence[Dict[str, Any]], out_dir,
                        config: Optional[DriverMetricsConfig] = None) -> Dict[str, Path]:
    """driver.md (per family and selector: each driver metric's mean and bootstrap interval, then the paired
    differences of PAIRS), driver.csv and driver.png under out_dir; returns their paths."""
    from .driver_metrics import driver_markdown, paired_differences, paired_markdown, summarise_driver
    from .plots import save
    from .summary_plots import plot_driver_metrics

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dsum = summarise_driver(rows, config)
    sels = {r["selector"] for r in rows}
    text = "# What the driver feels: mean [95 % bootstrap interval] over episodes (lower is better)\n\n"
    text += driver_markdown(dsum)
    for a, b in PAIRS:
        if a in sels and b in sels:
            text += f"\n## Paired: {a} - {b}, per family\n\n" + paired_markdown(paired_differences(rows, a, b, config))
    paths = {"driver": out / "driver.md", "driver_csv": out / "driver.csv", "driver_plot": out / "driver.png"}
    paths["driver"].write_text(text)
    cols = ("family", "selector", "episodes") + tuple(f"{k}{s}" for k in DRIVER_METRIC_KEYS
                                                      for s in ("", "_lo", "_hi", "_n"))
    _write_csv(paths["driver_csv"], dsum, cols)
    save(plot_driver_metrics(dsum), paths["driver_plot"])
    return paths


def read_episodes(path) -> List[Dict[str, Any]]:
    """The rows of an episodes.csv that write_tables wrote (numbers as floats, empty cells as None), to
    summarise again (``mbcbf eval --from-episodes``).  A row with a ``path_ratio`` but no ``path_error``
    (written before that metric) gets path_error = |path_ratio - 1|."""
    rows = []
    with open(path, newline="") as fh:
        for raw in csv.DictReader(fh):
            row: Dict[str, Any] = {}
            for k, v in raw.items():
                if k in ("family", "kind", "selector", "driver"):
                    row[k] = v
                elif v in ("", "None"):
                    row[k] = None
                elif v in ("True", "False"):
                    row[k] = v == "True"
                else:
                    row[k] = float(v)
            row["index"] = int(row["index"])
            if row.get("path_error") is None and row.get("path_ratio") is not None:
                row["path_error"] = abs(row["path_ratio"] - 1.0)
            rows.append(row)
    return rows


def _write_csv(path: Path, rows: Sequence[Dict[str, Any]], columns: Sequence[str]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in columns})
