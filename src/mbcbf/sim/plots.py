"""Figures in the spirit of the paper's, and ``write_report`` (metrics.json + the figures).

- ``plot_trajectory``: (a) the path coloured by the backup in use, with direction arrows, then one
  panel per backup k_bi with the path segments that used it and k_bi's flows at sampled points
  (paper, Fig. "result");
- ``plot_safety``: h(t), v and w (applied solid, desired dotted) with the bounds dashed grey
  (paper, Fig. "safety");
- ``plot_backups``: the backup in use over time, with the request and the driver's label.

The figures of many runs (per selector and family) are mbcbf.sim.summary_plots.

All take an ``Episode`` (``mbcbf.sim.Episode``; build one from recorded arrays with
``Episode.from_arrays``) and return a matplotlib Figure; nothing here needs a display (Agg).
"""
import json
import math
from pathlib import Path
from typing import Dict, Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from ..obstacles import Segment  # noqa: E402

# k_b0 orange, k_b1 green, k_b2 violet, k_b3 (stop) red: the same as the rviz flows (config/ground.yaml,
# markers.flow_colors)
BACKUP_COLORS = ("#ff8000", "#33cc33", "#b34dff", "#e62626", "tab:pink")
BOUND_STYLE = {"color": "0.5", "linestyle": "--", "linewidth": 1.0}


def backup_color(i: int) -> str:
    return BACKUP_COLORS[int(i) % len(BACKUP_COLORS)]


def _path(ep) -> np.ndarray:
    """Positions at every step and after the last, shape (N+1, 2)."""
    return np.vstack([ep.states[:, :2], np.asarray(ep.final_state, dtype=float)[None, :2]])


def _draw_walls(ax, segments):
    """Walls and box edges (Segment): the wall itself black, its margin as a translucent band."""
    for s in segments:
        if s.margin > 0:  # the band within the margin: a rectangle with a half disc at each end
            n = np.array([s.y1 - s.y2, s.x2 - s.x1]) / s.length * s.margin
            a, b = np.array([s.x1, s.y1]), np.array([s.x2, s.y2])
            ax.add_patch(Polygon([a + n, b + n, b - n, a - n], closed=True, color="0.5", alpha=0.15, lw=0, zorder=1))
            for c in (a, b):
                ax.add_patch(Circle(c, s.margin, color="0.5", alpha=0.15, lw=0, zorder=1))
        ax.plot([s.x1, s.x2], [s.y1, s.y2], color="k", lw=1.6, solid_capstyle="butt", zorder=2)


def _draw_world(ax, ep, t_marks: Sequence[float] = ()):
    """Walls (segments, with their margin), obstacles (at t = 0; moving ones also faded at t_marks, with a
    velocity arrow), start and goal."""
    sc = ep.scenario
    _draw_walls(ax, [o for o in sc.obstacles if isinstance(o, Segment)])
    for o in sc.obstacles:
        if isinstance(o, Segment):
            continue
        moving = o.vx != 0.0 or o.vy != 0.0
        for t in (t_marks if moving else ()):
            q = o.at(t)
            ax.add_patch(Circle((q.x, q.y), q.radius, color="0.6", alpha=0.15, lw=0))
        if moving and len(t_marks):
            end = o.at(t_marks[-1])
            ax.plot([o.x, end.x], [o.y, end.y], color="0.5", lw=0.8, linestyle="-.", zorder=1)
        ax.add_patch(Circle((o.x, o.y), o.radius, facecolor="0.75", edgecolor="0.3", lw=1.0, zorder=1))
        ax.plot(o.x, o.y, "+", color="0.3", ms=6, zorder=2)
        if moving:
            ax.annotate("", xy=(o.x + o.vx * 2, o.y + o.vy * 2), xytext=(o.x, o.y),
                        arrowprops={"arrowstyle": "->", "color": "0.3"}, zorder=2)
    if getattr(ep, "extra", {}).get("has_goal", True):
        ax.add_patch(Circle(sc.goal, sc.tolerance, fill=False, edgecolor="k", linestyle=":", lw=1.0))
        ax.plot(*sc.goal, "k*", ms=10, zorder=5, label="goal")
    start = ep.states[0] if len(ep.states) else np.asarray(sc.start)
    ax.plot(start[0], start[1], "ko", ms=5, zorder=5, label="start")


def _coloured_path(ax, ep, mask: Optional[np.ndarray] = None, lw: float = 2.5):
    """Path segments coloured by the backup used on each step (only where ``mask``)."""
    p = _path(ep)
    segs = np.stack([p[:-1], p[1:]], axis=1)
    colors = [backup_color(b) for b in ep.backup]
    if mask is not None:
        segs, colors = segs[mask], [c for c, m in zip(colors, mask) if m]
    ax.add_collection(LineCollection(segs, colors=colors, linewidths=lw, zorder=3))


def _arrows(ax, ep, every_s: float = 1.0):
    """Direction of travel every ``every_s`` seconds."""
    if len(ep.t) < 2:
        return
    step = max(int(round(every_s / max(ep.t[1] - ep.t[0], 1e-9))), 1)
    for k in range(0, len(ep.t), step):
        x, y, th = ep.states[k]
        back = ep.u[k, 0] < 0
        ax.annotate("", xy=(x + 0.3 * math.cos(th) * (-1 if back else 1), y + 0.3 * math.sin(th) * (-1 if back else 1)),
                    xytext=(x, y), arrowprops={"arrowstyle": "-|>", "color": backup_color(ep.backup[k]), "lw": 1.2},
                    zorder=4)


def _extent(ep, pad: float = 1.0):
    """(lo, hi) corners, shape (2,) each, of everything a trajectory panel draws."""
    pts = [_path(ep)]
    if len(ep.flows):
        pts.append(ep.flows[..., :2].reshape(-1, 2))
    for o in ep.scenario.obstacles:
        if isinstance(o, Segment):
            pts.append(np.array([[o.x1, o.y1], [o.x2, o.y2]]))
        else:
            pts.append(np.array([[o.x - o.radius, o.y - o.radius], [o.x + o.radius, o.y + o.radius]]))
    if getattr(ep, "extra", {}).get("has_goal", True):
        pts.append(np.array([ep.scenario.goal]))
    allp = np.vstack(pts)
    return allp.min(axis=0) - pad, allp.max(axis=0) + pad


def _limits(ax, ep):
    lo, hi = _extent(ep)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)


def plot_trajectory(ep, max_flows: int = 8):
    """(a) the path coloured by backup; (b..) per backup: its segments and its flows at sampled points."""
    n_b = int(ep.n_backups)
    lo, hi = _extent(ep)
    aspect = float(np.clip((hi[1] - lo[1]) / max(hi[0] - lo[0], 1e-9), 0.3, 2.5))
    cols = n_b + 1 if aspect >= 0.6 or n_b + 1 < 4 else 2  # wide scenes read better two by two
    rows = -(-(n_b + 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, (5.0 * aspect + 0.9) * rows), constrained_layout=True,
                             squeeze=False)
    for ax in axes.flat[n_b + 1:]:
        ax.set_visible(False)
    axes = axes.flat
    duration = ep.t[-1] if len(ep.t) else 0.0
    marks = np.linspace(0.0, duration, 5)
    ax = axes[0]
    _draw_world(ax, ep, marks)
    _coloured_path(ax, ep)
    _arrows(ax, ep)
    for i in range(n_b):
        ax.plot([], [], color=backup_color(i), lw=2.5, label=f"$k_{{b{i}}}$")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"(a) {ep.scenario.name}, selector {ep.selector}")
    _limits(ax, ep)
    for i in range(n_b):
        ax = axes[i + 1]
        _draw_world(ax, ep, marks)
        ax.plot(*_path(ep).T, color="0.8", lw=1.0, zorder=2)
        _coloured_path(ax, ep, mask=ep.backup == i)
        steps = [j for j, k in enumerate(ep.flow_steps) if ep.backup[k] == i]
        if len(steps) > max_flows:
            steps = [steps[int(round(s))] for s in np.linspace(0, len(steps) - 1, max_flows)]
        for j in steps:
            flow = ep.flows[j, i]
            ax.plot(flow[:, 0], flow[:, 1], color=backup_color(i), lw=1.0, alpha=0.8, linestyle="--", zorder=3)
            ax.plot(flow[-1, 0], flow[-1, 1], "x", color=backup_color(i), ms=4, zorder=3)
            ax.plot(flow[0, 0], flow[0, 1], "o", color=backup_color(i), ms=3, zorder=4)
        share = float(np.mean(ep.backup == i)) if len(ep.backup) else 0.0
        ax.set_title(f"({chr(ord('b') + i)}) $k_{{b{i}}}$: {100 * share:.0f}% of steps, flows dashed")
        _limits(ax, ep)
    return fig


def _shade_backups(ax, ep):
    """Background bands coloured by the backup in use."""
    if len(ep.t) < 2:
        return
    dt = ep.t[1] - ep.t[0]
    change = np.flatnonzero(np.diff(ep.backup)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(ep.t)]])
    for s, e in zip(starts, ends):
        ax.axvspan(ep.t[s], ep.t[e - 1] + dt, color=backup_color(ep.backup[s]), alpha=0.08, lw=0)


def plot_safety(ep, blocked_rule=None):
    """h(t) >= 0 and the inputs within their bounds (bounds and h = 0 dashed grey); the driver's blocked stretches
    by ``blocked_rule`` (a BlockedConfig; default config/sim.yaml's)."""
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.plot(ep.t, ep.h, color="k", lw=1.5, label="$h(x)$")
    ax.axhline(0.0, **BOUND_STYLE)
    ax.set_ylabel("h [m]")
    finite = ep.h[np.isfinite(ep.h)]
    ax.set_title(f"{ep.scenario.name}, selector {ep.selector}: min h = "
                 f"{(float(finite.min()) if len(finite) else math.inf):.3f} m")
    for ax, j, name, bound, unit in ((axes[1], 0, "v", ep.v_max, "m/s"), (axes[2], 1, r"\omega", ep.w_max, "rad/s")):
        ax.plot(ep.t, ep.u_des[:, j], color="tab:red", lw=1.0, linestyle=":", label=f"${name}_{{des}}$ (driver)",
                zorder=3)
        ax.plot(ep.t, ep.u[:, j], color="k", lw=1.5, label=f"${name}$ (safe)")
        ax.axhline(bound, **BOUND_STYLE)
        ax.axhline(-bound, **BOUND_STYLE)
        ax.set_ylim(-1.15 * bound, 1.15 * bound)
        ax.set_ylabel(f"${name}$ [{unit}]")
    blocked = ep.blocked(blocked_rule) if hasattr(ep, "blocked") else np.zeros(len(ep.t), dtype=bool)
    if blocked.any():  # the blocked-driver metric: stretches where the driver asks to move and the robot does not
        dt = float(np.median(np.diff(ep.t))) if len(ep.t) > 1 else ep.scenario.dt
        edges = np.diff(np.concatenate([[0], blocked.astype(int), [0]]))
        for k, (s, e) in enumerate(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))):
            axes[1].axvspan(ep.t[s], ep.t[e - 1] + dt, color="tab:red", alpha=0.25, lw=0,
                            label="driver blocked" if k == 0 else None)
    m = ep.metrics(blocked_rule)
    axes[1].set_title(f"driver blocked {100 * m['blocked_share']:.1f}% of the run, "
                      f"longest {m['blocked_longest']:.1f} s; longest stall {m['stalled_longest']:.1f} s", fontsize=9)
    for ax in axes:
        _shade_backups(ax, ep)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    return fig


def plot_backups(ep):
    """The backup in use over time, the request, and the driver's (and hindsight) label."""
    fig, ax = plt.subplots(figsize=(8, 2.8), constrained_layout=True)
    ax.step(ep.t, ep.backup, where="post", color="k", lw=2.0, label="in use")
    req = getattr(ep, "requested", None)
    if req is not None and len(req):
        ax.step(ep.t, req, where="post", color="tab:red", lw=1.0, linestyle="--", label="requested")
    label = getattr(ep, "label", None)
    if label is not None and len(label) and np.all(label >= 0):
        ax.step(ep.t, np.asarray(label) + 0.06, where="post", color="tab:blue", lw=1.0, linestyle=":",
                label="driver's label")
    hs = getattr(ep, "hindsight", None)
    if hs is not None and len(hs):
        ax.step(ep.t, np.asarray(hs) - 0.06, where="post", color="tab:cyan", lw=1.0, linestyle="-.",
                label="hindsight label")
    _shade_backups(ax, ep)
    n_b = int(ep.n_backups)
    ax.set_yticks(range(n_b))
    ax.set_yticklabels([f"$k_{{b{i}}}$" for i in range(n_b)])
    ax.set_ylim(-0.4, n_b - 0.6)
    ax.set_xlabel("t [s]")
    ax.set_title(f"backup controller over time ({ep.switches} switches)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    return fig


def save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_report(ep, out_dir, prefix: str = "", blocked_rule=None) -> Dict[str, str]:
    """Write metrics.json, steps.csv (``mbcbf.sim.record.write_steps``), trajectory.png, safety.png and backup.png
    for one episode into out_dir (the blocked-driver figures by ``blocked_rule``, default config/sim.yaml's).

    Returns {"metrics": path, "steps": path, "trajectory": path, "safety": path, "backup": path}.
    """
    from .record import write_steps

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"metrics": out / f"{prefix}metrics.json", "steps": out / f"{prefix}steps.csv"}
    with open(paths["metrics"], "w") as fh:
        json.dump(ep.metrics(blocked_rule), fh, indent=2)
    write_steps(ep, paths["steps"])
    paths["trajectory"] = save(plot_trajectory(ep), out / f"{prefix}trajectory.png")
    paths["safety"] = save(plot_safety(ep, blocked_rule), out / f"{prefix}safety.png")
    paths["backup"] = save(plot_backups(ep), out / f"{prefix}backup.png")
    return {k: str(v) for k, v in paths.items()}
