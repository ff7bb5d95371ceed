"""Calibration of the intention model and the rule that picks its deferral threshold.

The model's probability of backup i for a window is softmax(logits)_i (training minimises the
softmax cross-entropy on the logits; the run-time rewards R = sigmoid(logits) have the same
argmax).  Its *confidence* is the top probability max_i p_i, and it is *correct* when the argmax
is the label.

Expected calibration error, equal-width confidence bins: the confidences are put in ``n_bins``
bins of width 1 / n_bins, bin b holding (b / n_bins, (b + 1) / n_bins] (bin 0 also holds 0), and

    ECE = sum_b (n_b / N) |accuracy_b - mean confidence_b|

over the non-empty bins (n_b windows in bin b of N).  0 is perfect calibration: among the windows
the model gives 0.8, 80 % are right.  The reliability diagram draws accuracy_b against the bin.

Deferral (``PredictorConfig.defer_below``): when the confidence is below the threshold the learned
selector requests least intervention instead of its argmax.  ``choose_threshold`` picks it on
validation windows by the rule documented there.
"""
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np


def softmax(logits: np.ndarray) -> np.ndarray:
    """Row-wise softmax of logits (N, K) (or (K,)), computed stably."""
    z = np.asarray(logits, dtype=float)
    z = z - z.max(axis=-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def probabilities_from_rewards(rewards: np.ndarray) -> np.ndarray:
    """softmax(logits) from the run-time rewards R = sigmoid(logits): p_i = odds_i / sum_j odds_j with
    odds = R / (1 - R) (R is clipped to [1e-12, 1 - 1e-12] so that a saturated reward stays finite)."""
    r = np.clip(np.asarray(rewards, dtype=float), 1e-12, 1.0 - 1e-12)
    return softmax(np.log(r) - np.log1p(-r))


def top_probability(rewards) -> float:
    """max_i softmax(logits)_i from the run-time rewards R (m_k,): max odds / sum odds, in plain floats (a few
    microseconds per feature step, against ~40 us for the numpy path on the 2-core machine)."""
    odds = [min(max(float(r), 1e-12), 1.0 - 1e-12) for r in rewards]
    odds = [r / (1.0 - r) for r in odds]
    return max(odds) / sum(odds)


@dataclass(frozen=True)
class Reliability:
    """Per-bin counts of a reliability diagram (equal-width bins over [0, 1])."""

    edges: np.ndarray  # (n_bins + 1,)
    count: np.ndarray  # (n_bins,) windows per bin
    confidence: np.ndarray  # (n_bins,) mean confidence per bin (nan where empty)
    accuracy: np.ndarray  # (n_bins,) share correct per bin (nan where empty)

    @property
    def ece(self) -> float:
        n = self.count.sum()
        if n == 0:
            return float("nan")
        full = self.count > 0
        return float(np.sum(self.count[full] / n * np.abs(self.accuracy[full] - self.confidence[full])))


def _check(probs: np.ndarray, labels: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    probs, labels = np.asarray(probs, dtype=float), np.asarray(labels)
    if probs.ndim != 2 or labels.shape != (len(probs),):
        raise ValueError(f"probs must be (N, K) and labels (N,); got {probs.shape} and {labels.shape}")
    if not np.all(np.isfinite(probs)) or np.any(probs < 0) or not np.allclose(probs.sum(axis=1), 1.0, atol=1e-6):
        raise ValueError("probs must be finite, >= 0, and each row must sum to 1")
    if len(labels) and (labels.min() < 0 or labels.max() >= probs.shape[1]):
        raise ValueError(f"labels must be in 0..{probs.shape[1] - 1}")
    return probs, labels.astype(np.int64)


def reliability(probs: np.ndarray, labels: np.ndarray, n_bins: int = 10) -> Reliability:
    """The reliability table of probabilities probs (N, K) against labels (N,), n_bins equal-width bins."""
    if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
        raise ValueError(f"n_bins must be an integer >= 1; got {n_bins!r}")
    probs, labels = _check(probs, labels)
    conf = probs.max(axis=1) if len(probs) else np.zeros(0)
    correct = (probs.argmax(axis=1) == labels) if len(probs) else np.zeros(0, bool)
    edges = np.linspace(0.0, 1.0, n_bins + 1)
    b = np.clip(np.ceil(conf * n_bins).astype(np.int64) - 1, 0, n_bins - 1)  # (b/n, (b+1)/n] -> b; 0 -> 0
    count = np.bincount(b, minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_conf = np.bincount(b, weights=conf, minlength=n_bins) / count
        acc = np.bincount(b, weights=correct.astype(float), minlength=n_bins) / count
    return Reliability(edges, count, mean_conf, acc)


def expected_calibration_error(probs: np.ndarray, labels: np.ndarray, n_bins: int = 10) -> float:
    """ECE with n_bins equal-width confidence bins (see the module docstring)."""
    return reliability(probs, labels, n_bins).ece


def calibration_text(table: Reliability) -> str:
    """The reliability table as markdown, with the ECE."""
    rows = [f"ECE ({len(table.count)} equal-width confidence bins): **{table.ece * 100:.2f} %** over "
            f"{int(table.count.sum())} windows", "", "| confidence bin | windows | mean confidence | accuracy |",
            "|---|---|---|---|"]
    for b in np.flatnonzero(table.count):
        rows.append(f"| {table.edges[b]:.1f}-{table.edges[b + 1]:.1f} | {int(table.count[b])} | "
                    f"{table.confidence[b] * 100:.1f} % | {table.accuracy[b] * 100:.1f} % |")
    return "\n".join(rows)


def plot_reliability(tables: Sequence[Tuple[str, Reliability]], path: str, title: str = "Reliability") -> None:
    """Reliability diagram: accuracy per confidence bin against the diagonal, one line per (name, table),
    with each bin's share of the windows below."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, figsize=(5, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    a.plot([0, 1], [0, 1], color="0.6", ls=":", label="perfectly calibrated")
    for name, t in tables:
        full = t.count > 0
        a.plot(t.confidence[full], t.accuracy[full], "o-", label=f"{name} (ECE {t.ece * 100:.1f} %)")
        mid = (t.edges[:-1] + t.edges[1:]) / 2
        b.plot(mid[full], t.count[full] / t.count.sum(), "o-")
    a.set_ylabel("accuracy in bin")
    a.set_xlim(0, 1)
    a.set_ylim(0, 1.02)
    a.legend(loc="upper left", fontsize=8)
    a.set_title(title)
    b.set_yscale("log")
    b.set_xlabel("confidence (top softmax probability)")
    b.set_ylabel("share of windows")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


@dataclass(frozen=True)
class Threshold:
    """The chosen deferral threshold and what it does on the data it was chosen on."""

    threshold: float
    deferred: float  # share of windows deferred
    deferred_accuracy: float  # accuracy of the model on the deferred windows (nan if none)
    kept_accuracy: float  # accuracy on the windows it still decides


def choose_threshold(probs: np.ndarray, labels: np.ndarray, candidates: Optional[Sequence[float]] = None,
                     max_deferred_accuracy: float = 0.5, max_deferred: float = 0.2) -> Threshold:
    """The deferral threshold, chosen on validation windows.

    Rule: the highest candidate threshold t (default 0.34, 0.35, ..., 0.99) such that the windows with
    confidence < t -- the ones that would be deferred -- are *mostly wrong*: the model's accuracy on them
    is at most ``max_deferred_accuracy`` (0.5), and at most ``max_deferred`` (20 %) of the windows are
    deferred.  Deferring a window the model gets right throws away a right request; deferring one it gets
    wrong replaces a wrong request with least intervention, which is not worse than a wrong backup.  So a
    threshold is only worth it while the windows it gives up are more often wrong than right.  0 (never
    defer) when no candidate qualifies, or none defers any window.
    """
    probs, labels = _check(probs, labels)
    if not 0 <= max_deferred_accuracy <= 1 or not 0 <= max_deferred <= 1:
        raise ValueError(f"max_deferred_accuracy and max_deferred must be in [0, 1]; got {max_deferred_accuracy}, "
                         f"{max_deferred}")
    cands = np.round(np.arange(0.34, 0.995, 0.01), 2) if candidates is None else np.asarray(candidates, float)
    conf = probs.max(axis=1)
    correct = probs.argmax(axis=1) == labels
    best = Threshold(0.0, 0.0, float("nan"), float(correct.mean()) if len(correct) else float("nan"))
    for t in sorted(cands):
        low = conf < t
        if not low.any() or low.mean() > max_deferred:
            continue
        acc_low = float(correct[low].mean())
        if acc_low <= max_deferred_accuracy:
            kept = float(correct[~low].mean()) if (~low).any() else float("nan")
            best = Threshold(float(t), float(low.mean()), acc_low, kept)
    return best


def model_probabilities(model, X: np.ndarray, batch: int = 4096) -> np.ndarray:
    """softmax(logits) of an IntentModel for raw windows X (N, H+1, F), in batches."""
    if len(X) == 0:
        return np.zeros((0, model.n_backups))
    return np.concatenate([softmax(model.logits(X[i:i + batch])) for i in range(0, len(X), batch)])


def calibration_report(model, ws, n_bins: int = 10, threshold: bool = False,
                       defer_below: Optional[float] = None) -> Tuple[str, Reliability, Optional[Threshold]]:
    """(markdown, reliability table, chosen threshold or None) of a model on a WindowSet: the ECE table;
    with ``threshold`` the deferral threshold choose_threshold picks on these windows (validation data only);
    with ``defer_below`` what that threshold defers here."""
    probs = model_probabilities(model, ws.X)
    table = reliability(probs, ws.y, n_bins)
    text = [calibration_text(table)]
    chosen = choose_threshold(probs, ws.y) if threshold else None
    if chosen is not None:
        text.append(f"\nDeferral threshold chosen on these windows (calibration.choose_threshold: the highest "
                    f"threshold whose deferred windows are mostly wrong, at most 20 % deferred): "
                    f"**{chosen.threshold:.2f}**; it defers {chosen.deferred * 100:.1f} % of the windows, of which "
                    f"the model got {chosen.deferred_accuracy * 100:.1f} % right; accuracy on the rest "
                    f"{chosen.kept_accuracy * 100:.2f} %.")
    if defer_below:
        conf, ok = probs.max(axis=1), probs.argmax(axis=1) == ws.y
        low = conf < defer_below
        acc_low = f"{ok[low].mean() * 100:.1f} %" if low.any() else "-"
        text.append(f"\nWith predictor.defer_below = {defer_below:g}: {low.mean() * 100:.1f} % of these windows are "
                    f"deferred to least intervention (the model's accuracy on them {acc_low}).")
    return "\n".join(text), table, chosen
