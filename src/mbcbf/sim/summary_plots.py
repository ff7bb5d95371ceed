"""Figures of an evaluation's summary rows (mbcbf.sim.evaluation): goal reach per selector, reach and blocked
share per family, and what the driver feels.  Nothing here needs a display (Agg, set by mbcbf.sim.plots).
"""
import math
from typing import Dict, Sequence

import numpy as np

from .plots import backup_color, plt


def plot_reach(summary: Sequence[Dict], title: str = "goal reached per selector"):
    """Bar chart of the goal-reach rate per selector (rows of ``evaluation.summarise``)."""
    fig, ax = plt.subplots(figsize=(1.3 * len(summary) + 2.5, 3.6), constrained_layout=True)
    names = [r["selector"] for r in summary]
    rates = [100.0 * r["reach_rate"] for r in summary]
    colors = [backup_color(int(n[3:])) if n.startswith("k_b") and n[3:].isdigit() else "0.4" for n in names]
    bars = ax.bar(names, rates, color=colors)
    for bar, r, row in zip(bars, rates, summary):
        ax.text(bar.get_x() + bar.get_width() / 2, r + 1.5, f"{r:.0f}%\n(min h {row['min_h']:.2f})",
                ha="center", va="bottom", fontsize=8)
    ax.set_ylim(0, 125)
    ax.set_ylabel("goal reached [%]")
    ax.set_title(title)
    ax.grid(True, axis="y", alpha=0.3)
    return fig


def _selector_color(name: str, k: int):
    if name.startswith("k_b") and name[3:].isdigit():
        return backup_color(int(name[3:]))
    return ("0.25", "0.55", "tab:blue", "tab:red", "0.75")[k % 5]


def plot_families(summary: Sequence[Dict], title: str = "goal reach and blocked share per family and selector"):
    """Grouped bars per family (x) and selector (bars): goal reached [%] and blocked share of the run [%]."""
    fams = list(dict.fromkeys(r["family"] for r in summary))
    sels = list(dict.fromkeys(r["selector"] for r in summary))
    cell = {(r["family"], r["selector"]): r for r in summary}
    fig, axes = plt.subplots(2, 1, figsize=(max(6.0, 1.1 * len(fams) * max(len(sels), 3) / 3 + 2.5), 6.4),
                             sharex=True, constrained_layout=True)
    width = 0.8 / max(len(sels), 1)
    x = np.arange(len(fams))
    for k, sel in enumerate(sels):
        reach = [100.0 * cell[(f, sel)]["reach_rate"] if (f, sel) in cell else np.nan for f in fams]
        blocked = [100.0 * cell[(f, sel)]["blocked_share"] if (f, sel) in cell else np.nan for f in fams]
        pos = x - 0.4 + width * (k + 0.5)
        color = _selector_color(sel, k)
        axes[0].bar(pos, reach, width, color=color, label=sel)
        axes[1].bar(pos, blocked, width, color=color)
    axes[0].set_ylabel("goal reached [%]")
    axes[0].set_ylim(0, 105)
    axes[0].legend(ncol=min(len(sels), 6), fontsize=8, loc="lower left")
    axes[0].set_title(title)
    axes[1].set_ylabel("blocked share of the run [%]")
    axes[1].axhline(5.0, color="k", lw=0.8, ls="--")
    axes[1].set_xticks(x)
    axes[1].set_xticklabels(fams, rotation=20, ha="right")
    for ax in axes:
        ax.grid(True, axis="y", alpha=0.3)
    return fig


def plot_driver_metrics(summary: Sequence[Dict], title: str = "what the driver feels (mean, 95 % bootstrap interval)"):
    """One panel per driver metric (``mbcbf.sim.driver_metrics.METRICS``): families on x, selectors side by
    side, each bar with its bootstrap interval (``summarise_driver`` rows)."""
    from .driver_metrics import METRICS

    fams = list(dict.fromkeys(r["family"] for r in summary))
    sels = list(dict.fromkeys(r["selector"] for r in summary))
    cell = {(r["family"], r["selector"]): r for r in summary}
    cols = 3
    rows = int(math.ceil(len(METRICS) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(max(11.0, 0.5 * len(fams) * len(sels) + 4.0), 3.0 * rows),
                             constrained_layout=True, squeeze=False)
    width = 0.8 / max(len(sels), 1)
    x = np.arange(len(fams))
    for ax, (key, name, unit, _) in zip(axes.flat, METRICS):
        for k, sel in enumerate(sels):
            mean, lo, hi = (np.array([cell[(f, sel)][key + s] if (f, sel) in cell else np.nan for f in fams],
                                     dtype=float) for s in ("", "_lo", "_hi"))
            err = np.vstack([np.clip(mean - lo, 0, None), np.clip(hi - mean, 0, None)])
            ax.bar(x - 0.4 + width * (k + 0.5), mean, width, yerr=np.nan_to_num(err), capsize=2,
                   color=_selector_color(sel, k), label=sel, error_kw={"lw": 0.8})
        ax.set_title(f"{name} [{unit}]", fontsize=9)
        ax.set_xticks(x)
        ax.set_xticklabels(fams, rotation=30, ha="right", fontsize=7)
        ax.grid(True, axis="y", alpha=0.3)
    for ax in list(axes.flat)[len(METRICS):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7, ncol=min(len(sels), 3))
    fig.suptitle(title)
    return fig
