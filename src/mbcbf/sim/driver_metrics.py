"""What the driver feels: per-episode driver metrics, seeded bootstrap intervals and the paired comparison.

Each metric is computed from one ``Episode`` (its per-step arrays t, states, u, u_des, backup,
label and final_state; dt = the scenario's control period) and is defined exactly so:

============================  ====================================================================
key                           definition
============================  ====================================================================
``time_to_goal``              first time the robot is within the goal's tolerance [s]; None if never
``path_error``                |L_robot / L_driver - 1|: L_robot is the robot's path length (the
                              chords between its poses at every step and the final pose), L_driver
                              the length of the driver's own path (u_des integrated open loop from
                              the same start: its length is exactly sum |v_des| dt, whatever the
                              turns); 0 when the robot went as far as the driver asked, whether it
                              was held back (ratio < 1) or sent round (> 1).  None when the driver
                              asks for less than ``min_path`` of travel.  The ratio itself is kept
                              per episode as ``path_ratio``
``integrated_intervention``   sum_k |u_k - u_des,k| dt: the intervention integrated over the run
                              (the norm of the (v, w) difference, as Episode.intervention) [s-weighted]
``lateral_deviation``         where the driver steers: from the robot's pose x_k, integrate the
                              driver's next ``lookahead`` seconds of u_des open loop with the plant's
                              ``unicycle_step`` to the pose D; the lateral deviation is the distance
                              of the robot's actual pose x_(k+m) from D across D's heading, the
                              heading deviation |wrap(theta_(k+m) - theta_D)|; both are averaged
                              over the windows that start every ``stride`` seconds and end inside
                              the run [m], [rad]
``heading_deviation``         see above [rad]
``jerk``                      RMS rate of the safe command, normalised by the full scales:
                              sqrt(mean_k ((dv_k / v_max)^2 + (dw_k / w_max)^2)) / dt with
                              dv_k = v_(k+1) - v_k (the jolt the driver feels; the driver's own
                              noise is the same for every selector on a seed) [1/s]
``switches``                  changes of the backup in use per episode
``stop_error``                for a driver whose label at the end is k_b1 (stop near): the distance
                              of the final pose from the driver's stop point
                              (``ScriptedDriver.stop_point``) [m]; None for other drivers
``against_share``             share of all steps on which the safe command turns against the
                              driver's turn: w_des * w < 0 with |w_des| >= ``w_turn`` and
                              |w| >= ``w_turn``
``stalled_longest``           the longest stall: the longest stretch the driver asks to move at
                              every step and the robot stays near where it began
                              (``mbcbf.sim.blocked.stalled_longest``; config/sim.yaml, ``blocked``) [s]
============================  ====================================================================

Per (family, selector) ``summarise_driver`` gives each metric's mean over the episodes that have it
with a percentile bootstrap interval (``n_boot`` resamples of the episodes, ``confidence``, seeded);
``paired_differences`` gives, per family and metric, the mean of (a - b) over the episodes both
selectors ran on the same scenario and seed, with its bootstrap interval: "a better than b by more
than the interval" means the whole interval lies on a's better side.  Parameters:
``DriverMetricsConfig`` (config/sim.yaml, section ``driver_metrics``).
"""
import math
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from ..geometry import wrap_angle
from ..plant import unicycle_step
from .blocked import stalled_longest
from .config import DriverMetricsConfig

# key, display name, unit, which way is better (-1: lower is better)
METRICS: Tuple[Tuple[str, str, str, int], ...] = (
    ("time_to_goal", "time to goal", "s", -1),
    ("path_error", "|path / driver's path - 1|", "-", -1),
    ("integrated_intervention", "integrated intervention", "s", -1),
    ("lateral_deviation", "lateral deviation", "m", -1),
    ("heading_deviation", "heading deviation", "rad", -1),
    ("jerk", "command rate (jerk)", "1/s", -1),
    ("switches", "backup switches / ep.", "-", -1),
    ("stop_error", "stop-near final error", "m", -1),
    ("against_share", "turns against driver", "share", -1),
    ("stalled_longest", "longest stall", "s", -1),
)
METRIC_KEYS = tuple(m[0] for m in METRICS)


def path_length(points) -> float:
    """Sum of the chord lengths between consecutive points, shape (N, >=2) [m]."""
    p = np.asarray(points, dtype=float)[:, :2]
    return float(np.sum(np.hypot(*np.diff(p, axis=0).T))) if len(p) > 1 else 0.0


def driver_path(start, u_des, dt: float) -> np.ndarray:
    """The driver's own path: u_des (N, 2) held for dt each, integrated open loop from ``start`` with the
    plant's unicycle_step; shape (N+1, 3), the start first."""
    x = np.asarray(start, dtype=float)[:3].copy()
    out = [x]
    for u in np.asarray(u_des, dtype=float).reshape(-1, 2):
        x = unicycle_step(x, u, dt)
        out.append(x)
    return np.asarray(out)


def steering_deviation(states, final_state, u_des, dt: float, lookahead: float,
                       stride: float) -> Tuple[Optional[float], Optional[float]]:
    """(mean lateral deviation [m], mean heading deviation [rad]) from where the driver steers (module docstring).

    None, None when the run is shorter than one lookahead window.
    """
    x = np.vstack([np.asarray(states, dtype=float).reshape(-1, 3), np.asarray(final_state, dtype=float)[None, :3]])
    u_des = np.asarray(u_des, dtype=float).reshape(-1, 2)
    m = max(int(round(lookahead / dt)), 1)
    every = max(int(round(stride / dt)), 1)
    lat, head = [], []
    for k in range(0, len(u_des) - m + 1, every):
        d = driver_path(x[k], u_des[k:k + m], dt)[-1]
        r = x[k + m]
        normal = np.array([-math.sin(d[2]), math.cos(d[2])])
        lat.append(abs(float(np.dot(r[:2] - d[:2], normal))))
        head.append(abs(float(wrap_angle(r[2] - d[2]))))
    if not lat:
        return None, None
    return float(np.mean(lat)), float(np.mean(head))


def command_jerk(u, dt: float, v_max: float, w_max: float) -> float:
    """RMS of the normalised safe-command rate sqrt((dv/v_max)^2 + (dw/w_max)^2) / dt [1/s]; 0 for < 2 steps."""
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    if len(u) < 2:
        return 0.0
    du = np.diff(u, axis=0) / np.array([v_max, w_max])
    return float(math.sqrt(np.mean(np.sum(du * du, axis=1)))) / dt


def against_share(u, u_des, w_turn: float) -> float:
    """Share of steps on which the safe turn rate opposes the driver's (both at least ``w_turn`` in size)."""
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    u_des = np.asarray(u_des, dtype=float).reshape(-1, 2)
    if not len(u):
        return 0.0
    w, wd = u[:, 1], u_des[:, 1]
    against = (w * wd < 0.0) & (np.abs(wd) >= w_turn) & (np.abs(w) >= w_turn)
    return float(np.mean(against))


def episode_driver_metrics(ep, stop_point=None, config: Optional[DriverMetricsConfig] = None,
                           blocked=None) -> Dict[str, Any]:
    """The driver metrics of one Episode (module docstring); ``stop_point`` (x, y) is where a stop-near
    driver means to stop (None: no stop_error); ``blocked`` is the stall's rule (a BlockedConfig; default
    config/sim.yaml's)."""
    c = config if config is not None else DriverMetricsConfig()
    dt = ep.scenario.dt
    poses = np.vstack([ep.states, np.asarray(ep.final_state, dtype=float)[None, :]])
    l_driver = float(np.sum(np.abs(ep.u_des[:, 0]))) * dt
    lat, head = steering_deviation(ep.states, ep.final_state, ep.u_des, dt, c.lookahead, c.stride)
    stop_error = None
    if stop_point is not None:
        stop_error = float(np.hypot(*(np.asarray(ep.final_state[:2]) - np.asarray(stop_point, dtype=float))))
    ratio = path_length(poses) / l_driver if l_driver >= c.min_path else None
    return {
        "time_to_goal": ep.time_to_goal,
        "path_ratio": ratio, "path_error": abs(ratio - 1.0) if ratio is not None else None,
        "integrated_intervention": float(np.sum(ep.intervention)) * dt,
        "lateral_deviation": lat, "heading_deviation": head,
        "jerk": command_jerk(ep.u, dt, ep.v_max, ep.w_max),
        "switches": float(ep.switches),
        "stop_error": stop_error,
        "against_share": against_share(ep.u, ep.u_des, c.w_turn),
        "stalled_longest": stalled_longest(ep.t, ep.states, ep.u_des, ep.label, blocked, final_state=ep.final_state,
                                           dt=dt),
    }


def driver_stop_point(ep, driver) -> Optional[Tuple[float, float]]:
    """Where a ScriptedDriver whose label at the episode's end is k_b1 (stop near) means to stop; else None."""
    label = getattr(driver, "label", None)
    point = getattr(driver, "stop_point", None)
    if not callable(label) or not callable(point) or not len(ep.t) or label(float(ep.t[-1])) != 1:
        return None
    p = point(ep.scenario, float(ep.t[-1]))
    return None if p is None else (float(p[0]), float(p[1]))


def bootstrap_mean(values: Sequence[float], n_boot: int, confidence: float,
                   rng: np.random.Generator) -> Tuple[float, float, float]:
    """(mean, low, high): the mean and its percentile bootstrap interval over ``values``; NaNs when empty."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if not len(v):
        return math.nan, math.nan, math.nan
    if len(v) == 1:
        return float(v[0]), float(v[0]), float(v[0])
    idx = rng.integers(0, len(v), size=(n_boot, len(v)))
    means = v[idx].mean(axis=1)
    a = (1.0 - confidence) / 2.0
    return float(v.mean()), float(np.quantile(means, a)), float(np.quantile(means, 1.0 - a))


def _rng(config: DriverMetricsConfig, *tags: str) -> np.random.Generator:
    """A generator seeded by the config's seed and the cell's names, so a cell's interval does not depend on
    which other cells were computed."""
    import zlib

    return np.random.default_rng([config.seed] + [zlib.crc32(t.encode()) for t in tags])


def summarise_driver(rows: Iterable[Dict[str, Any]],
                     config: Optional[DriverMetricsConfig] = None) -> List[Dict[str, Any]]:
    """One row per (family, selector): ``episodes`` and, per metric key, ``key``, ``key_lo``, ``key_hi`` and
    ``key_n`` (the episodes that have that metric)."""
    c = config if config is not None else DriverMetricsConfig()
    by: Dict[Any, List[Dict[str, Any]]] = {}
    for r in rows:
        by.setdefault((r.get("family", "random"), r["selector"]), []).append(r)
    out = []
    for (family, sel), rs in by.items():
        row: Dict[str, Any] = {"family": family, "selector": sel, "episodes": len(rs)}
        for key in METRIC_KEYS:
            vals = [r.get(key) for r in rs]
            mean, lo, hi = bootstrap_mean(vals, c.n_boot, c.confidence, _rng(c, family, sel, key))
            row.update({key: mean, f"{key}_lo": lo, f"{key}_hi": hi,
                        f"{key}_n": sum(v is not None and math.isfinite(v) for v in vals)})
        out.append(row)
    return out


def paired_differences(rows: Iterable[Dict[str, Any]], a: str, b: str,
                       config: Optional[DriverMetricsConfig] = None) -> List[Dict[str, Any]]:
    """Per family and metric: mean of (a - b) over the scenarios both selectors ran (paired by family and
    index, both having the metric), its bootstrap interval, and ``verdict``: "a better" / "b better" when the
    whole interval lies on that side (lower is better for every metric), else "within interval"."""
    c = config if config is not None else DriverMetricsConfig()
    cells: Dict[Tuple[str, str, int], Dict[str, Any]] = {}
    fams: List[str] = []
    for r in rows:
        fam = r.get("family", "random")
        if fam not in fams:
            fams.append(fam)
        cells[(fam, r["selector"], r["index"])] = r
    out = []
    for fam in fams:
        idx = sorted({i for (f, s, i) in cells if f == fam and s == a} & {i for (f, s, i) in cells
                                                                              if f == fam and s == b})
        for key, _, _, _ in METRICS:
            d = []
            for i in idx:
                va, vb = cells[(fam, a, i)].get(key), cells[(fam, b, i)].get(key)
                if va is not None and vb is not None and math.isfinite(va) and math.isfinite(vb):
                    d.append(va - vb)
            mean, lo, hi = bootstrap_mean(d, c.n_boot, c.confidence, _rng(c, fam, a, b, key))
            verdict = "a better" if hi < 0 else "b better" if lo > 0 else "within interval"
            if not d:
                verdict = "n/a"
            out.append({"family": fam, "metric": key, "a": a, "b": b, "pairs": len(d), "diff": mean, "lo": lo,
                        "hi": hi, "verdict": verdict.replace("a better", f"{a} better").replace("b better",
                                                                                                 f"{b} better")})
    return out


def _cell(r: Dict[str, Any], key: str) -> str:
    if not r.get(f"{key}_n"):
        return "-"
    digits = 2 if key in ("time_to_goal", "switches") else 3
    return f"{r[key]:.{digits}f} [{r[key + '_lo']:.{digits}f}, {r[key + '_hi']:.{digits}f}]"


def driver_markdown(summary: Sequence[Dict[str, Any]]) -> str:
    """The driver summary as a markdown table: mean [low, high] per metric (lower is better for all)."""
    head = ("family", "selector", "ep.") + tuple(f"{name} [{unit}]" for _, name, unit, _ in METRICS)
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in summary:
        lines.append(f"| {r['family']} | {r['selector']} | {r['episodes']} | "
                     + " | ".join(_cell(r, k) for k in METRIC_KEYS) + " |")
    return "\n".join(lines) + "\n"


def paired_markdown(diffs: Sequence[Dict[str, Any]]) -> str:
    """The paired differences as a markdown table (one row per family, one column per metric)."""
    if not diffs:
        return ""
    a, b = diffs[0]["a"], diffs[0]["b"]
    fams = list(dict.fromkeys(d["family"] for d in diffs))
    cell = {(d["family"], d["metric"]): d for d in diffs}
    head = ("family",) + tuple(name for _, name, _, _ in METRICS)
    lines = [f"{a} minus {b}: mean [interval]; **bold** where the whole interval is below 0 ({a} better), "
             f"_italic_ where it is above 0 ({b} better)", "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    for f in fams:
        parts = []
        for key in METRIC_KEYS:
            d = cell[(f, key)]
            if not d["pairs"]:
                parts.append("-")
                continue
            text = f"{d['diff']:+.3f} [{d['lo']:+.3f}, {d['hi']:+.3f}]"
            parts.append(f"**{text}**" if d["hi"] < 0 else f"_{text}_" if d["lo"] > 0 else text)
        lines.append(f"| {f} | " + " | ".join(parts) + " |")
    return "\n".join(lines) + "\n"
