"""Training of the LSTM-DNN: softmax cross-entropy on the logits, Adam, stepped LR, seeded.

``train(train_set, val_set, ...)`` normalises with the training set's statistics, runs up to
``epochs`` epochs of shuffled mini-batches (tqdm bar), evaluates the validation set after each
epoch, keeps the weights of the epoch with the lowest validation loss (the best checkpoint, not
the last) and stops early after ``patience`` epochs without improvement.  With ``mirror`` each
training window is flipped in y (mbcbf.intention.features.mirror, an exact symmetry of the labels)
with probability 1/2 per epoch; ``input_noise`` adds Gaussian noise of that std to every normalised
training feature (tried for noisier drivers: it did not help, so it is 0 by default); with
``time_stretch`` K > 1 half the training windows (drawn anew each epoch) are replayed in slow motion
by a factor k ~ U(1, K) (``_Stretch``: the window's last 1.4 / k s spread over its 15 steps, every speed
and command divided by k), as a slower driver in a slower world would give them.  It returns
the ``IntentModel`` and a ``History`` (per-epoch loss and accuracy, train against validation, and
the best epoch; ``plot_history`` draws it like the paper's training figure).  Without validation
windows the last epoch is kept, and a warning says so.
"""
import copy
import time
import warnings
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np
import torch
from torch import nn

from ..config import DatasetConfig, FeatureConfig, ModelConfig, TrainConfig
from ..features import MIRROR_SIGN
from ..model import IntentModel, LstmDnn
from .dataset import WindowSet, class_counts, normalisation
from .fingerprint import fingerprints

CURVES = ("train_loss", "train_acc", "val_loss", "val_acc", "lr")  # History's per-epoch lists


@dataclass
class History:
    """Per-epoch curves; train_* are averages over the epoch's batches (dropout on)."""

    train_loss: List[float] = field(default_factory=list)
    train_acc: List[float] = field(default_factory=list)
    val_loss: List[float] = field(default_factory=list)
    val_acc: List[float] = field(default_factory=list)
    lr: List[float] = field(default_factory=list)
    seconds: float = 0.0
    best_epoch: int = 0  # 1-based epoch whose weights were kept
    stopped_early: bool = False

    def to_dict(self) -> Dict[str, object]:
        return dict(self.__dict__)


def evaluate(net: nn.Module, X: torch.Tensor, y: torch.Tensor, batch: int = 2048):
    """(mean cross-entropy, accuracy, predictions (N,)) of net on normalised X (N, H+1, F), eval mode."""
    net.eval()
    if len(y) == 0:
        return float("nan"), float("nan"), np.zeros(0, np.int64)
    loss, preds = 0.0, []
    with torch.no_grad():
        for i in range(0, len(y), batch):
            logits = net(X[i:i + batch])
            loss += float(nn.functional.cross_entropy(logits, y[i:i + batch], reduction="sum"))
            preds.append(logits.argmax(dim=1))
    pred = torch.cat(preds)
    return loss / len(y), float((pred == y).float().mean()), pred.numpy()


class _Mirror:
    """The scene mirrored in y, in normalised units: x' = (s x - mean) / std = s xn + (s - 1) mean / std."""

    def __init__(self, mean, std):
        self.sign = torch.from_numpy(MIRROR_SIGN.astype(np.float32))
        self.shift = torch.from_numpy(((MIRROR_SIGN - 1.0) * mean / std).astype(np.float32))

    def __call__(self, xb, flip):
        return torch.where(flip[:, None, None], xb * self.sign + self.shift, xb)


SPEEDS = (2, 4, 5, 6, 7, 8, 9)  # gamma's slots that are rates: z (command history's v_hold), xdot, ydot, zdot,
# thetadot, v_des, w_des; the others are positions, the bearing (3) and gaps (10: h(x), 11: h(x_g))


class _Stretch:
    """A window replayed in slow motion by k >= 1, in normalised units (features ``frame: robot`` with
    ``obstacle_point: edge``).

    Step j of the new window lies (H - j) / k steps before the window's end: its features are the
    original ones interpolated there (the bearing, slot 3, along the shorter arc) and its rates
    (``SPEEDS``) divided by k.  h(x_g), the gap after u_des is held for the goal horizon T, becomes the
    gap after the original u_des is held for T / k (the slowed command, held for T, goes as far): the
    nearest obstacle is taken as the disc through its nearest edge point e (x, y) whose gap from the
    original x_g is h(x_g), R = (|q|^2 - h_g^2) / (2 (q . u + h_g)) with q = x_g - e and u = e / |e|
    (a wall, as R -> inf: the tangent line at e, where no such disc exists).  Exact for the robot's
    pose and for the scene's motion, which a uniformly slower world traces alike; h(x_g) is exact for a
    still disc that stays the nearest obstacle.  What the filter and the driver would have done at the
    slower speed is not simulated: it is an augmentation, measured on held-out drivers
    (docs/intention.md)."""

    def __init__(self, mean, std, horizon: float = 1.0, h_clip: float = 10.0):
        self.horizon, self.h_clip = horizon, h_clip
        finite = np.isfinite(std)
        self.mean = torch.from_numpy(np.where(finite, mean, 0.0).astype(np.float32))
        self.std = torch.from_numpy(np.where(finite, std, 1.0).astype(np.float32))
        self.live = torch.from_numpy(finite)

    def raw(self, xn):
        return torch.where(self.live, xn * self.std + self.mean, torch.zeros_like(xn))

    def norm(self, x):
        return torch.where(self.live, (x - self.mean) / self.std, torch.zeros_like(x))

    def __call__(self, xb, k):
        """xb (B, H+1, F) normalised, k (B,) >= 1: the stretched windows (B, H+1, F), normalised."""
        x = self.raw(xb)
        n = x.shape[1] - 1
        pos = n - (n - torch.arange(n + 1, dtype=x.dtype))[None, :] / k[:, None]  # (B, H+1) fractional steps
        lo = pos.floor().long().clamp(0, n)
        hi = (lo + 1).clamp(max=n)
        f = (pos - lo.to(x.dtype))[..., None]
        a = torch.gather(x, 1, lo[..., None].expand(-1, -1, x.shape[2]))
        b = torch.gather(x, 1, hi[..., None].expand(-1, -1, x.shape[2]))
        out = a + f * (b - a)
        d = torch.atan2(torch.sin(b[..., 3] - a[..., 3]), torch.cos(b[..., 3] - a[..., 3]))
        th = a[..., 3] + f[..., 0] * d
        out[..., 3] = torch.atan2(torch.sin(th), torch.cos(th))
        inv = (1.0 / k)[:, None]
        out[..., 11] = self._goal_gap(out, inv)
        out[..., list(SPEEDS)] = out[..., list(SPEEDS)] * inv[..., None]
        return self.norm(out)

    def _arc(self, v, w, t):
        """Where holding (v, w) for t takes the robot from the origin heading +x (plant.unicycle_step)."""
        dth = w * t
        small = dth.abs() < 1e-6
        r = v / torch.where(small, torch.ones_like(w), w)
        x = torch.where(small, v * t * torch.cos(0.5 * dth), r * torch.sin(dth))
        y = torch.where(small, v * t * torch.sin(0.5 * dth), r * (1.0 - torch.cos(dth)))
        return x, y

    def _goal_gap(self, out, inv):
        """h(x_g) of the slowed steps (see the class docstring), from the interpolated raw features."""
        ex, ey, hg, v, w = out[..., 0], out[..., 1], out[..., 11], out[..., 8], out[..., 9]
        n = torch.sqrt(ex * ex + ey * ey).clamp(min=1e-6)
        ux, uy = ex / n, ey / n
        px, py = self._arc(v, w, self.horizon)
        sx, sy = self._arc(v, w, self.horizon * inv)
        qx, qy = px - ex, py - ey
        den = 2.0 * (qx * ux + qy * uy + hg)
        radius = (qx * qx + qy * qy - hg * hg) / torch.where(den.abs() > 1e-9, den, torch.ones_like(den))
        disc = (den > 1e-9) & (radius >= 0.0) & (radius + hg >= 0.0)
        radius = torch.where(disc, radius, torch.zeros_like(radius))
        cx, cy = ex + radius * ux, ey + radius * uy
        on_disc = torch.sqrt((sx - cx) ** 2 + (sy - cy) ** 2) - radius
        on_line = hg + (px - sx) * ux + (py - sy) * uy
        gap = torch.where(disc, on_disc, on_line)
        far = (hg >= self.h_clip) | (n >= self.h_clip - 1e-6)  # nothing near (clipped): it stays as it was
        return torch.where(far, hg, gap.clamp(max=self.h_clip))


def _epoch(net, opt, loss_fn, Xtr, ytr, training: TrainConfig, gen, mirror: _Mirror, stretch: _Stretch):
    """One pass over the shuffled training windows (each mirrored with probability 1/2 when
    ``training.mirror``, each slowed with probability 1/2 when ``training.time_stretch`` > 1, plus input
    noise); returns (mean loss, accuracy)."""
    net.train()
    perm = torch.randperm(len(ytr), generator=gen)
    flip = torch.rand(len(ytr), generator=gen) < 0.5 if training.mirror else None
    slow = None
    if training.time_stretch > 1.0:
        draw = torch.rand(len(ytr), generator=gen)
        k = 1.0 + (training.time_stretch - 1.0) * torch.rand(len(ytr), generator=gen)
        slow = torch.where(draw < 0.5, k, torch.ones_like(k))
    tot_loss, tot_ok = 0.0, 0
    for i in range(0, len(perm), training.batch_size):
        idx = perm[i:i + training.batch_size]
        xb = Xtr[idx]
        if flip is not None:
            xb = mirror(xb, flip[i:i + training.batch_size])
        if slow is not None:
            xb = stretch(xb, slow[i:i + training.batch_size])
        if training.input_noise > 0:
            xb = xb + training.input_noise * torch.randn(xb.shape, generator=gen)
        logits = net(xb)
        loss = loss_fn(logits, ytr[idx])
        opt.zero_grad()
        loss.backward()
        opt.step()
        tot_loss += loss.item() * len(idx)
        tot_ok += int((logits.detach().argmax(dim=1) == ytr[idx]).sum())
    return tot_loss / len(ytr), tot_ok / len(ytr)


def _check_windows(train_set: WindowSet, model: ModelConfig, dataset: DatasetConfig):
    if len(train_set) == 0:
        raise ValueError("the training set is empty")
    if train_set.X.shape[1:] != (dataset.window, model.n_features):
        raise ValueError(f"windows have shape {train_set.X.shape[1:]}; the config says "
                         f"({dataset.window}, {model.n_features})")


def _run_info(meta, train_set, val_set, model: ModelConfig, training: TrainConfig, hist: History) -> dict:
    """What the model's metadata records of its training run."""
    info = dict(meta or {})
    info.update(n_train=len(train_set), n_val=len(val_set), val_accuracy=hist.val_acc[hist.best_epoch - 1],
                train_counts=class_counts(train_set.y, model.n_backups).tolist(),
                val_counts=class_counts(val_set.y, model.n_backups).tolist(),
                train_episodes=len(np.unique(train_set.episode)),
                val_episodes=sorted({val_set.episodes[k] for k in np.unique(val_set.episode)}),
                seed=training.seed, epochs=training.epochs, epochs_run=len(hist.val_loss),
                best_epoch=hist.best_epoch, stopped_early=hist.stopped_early, mirror=training.mirror,
                input_noise=training.input_noise, time_stretch=training.time_stretch,
                train_seconds=round(hist.seconds, 1),
                # the per-epoch curves: a retrain's first epochs are checked against them (test_intent_reproduce)
                history={k: list(getattr(hist, k)) for k in CURVES},
                # one per episode: a regenerated episode is checked against it (mbcbf.intention.training.fingerprint)
                episode_fingerprints={**fingerprints(train_set), **fingerprints(val_set)})
    return info


def train(train_set: WindowSet, val_set: WindowSet, model: ModelConfig = ModelConfig(),
          training: TrainConfig = TrainConfig(), dataset: DatasetConfig = DatasetConfig(),
          feat: FeatureConfig = FeatureConfig(), progress: bool = True, meta: Optional[dict] = None):
    """Train on train_set, validate on val_set; returns (IntentModel, History).  The epoch with the
    lowest validation loss is kept; ``training.patience`` epochs without improvement stop early."""
    _check_windows(train_set, model, dataset)
    torch.set_num_threads(training.threads)
    torch.manual_seed(training.seed)
    gen = torch.Generator().manual_seed(training.seed)
    mean, std = normalisation(train_set.X)
    norm = lambda X: torch.from_numpy(((X - mean) / std).astype(np.float32))  # noqa: E731
    Xtr, ytr = norm(train_set.X), torch.from_numpy(train_set.y.astype(np.int64))
    Xva, yva = norm(val_set.X), torch.from_numpy(val_set.y.astype(np.int64))
    if training.time_stretch > 1.0 and (feat.frame != "robot" or feat.obstacle_point != "edge"):
        raise ValueError("training.time_stretch needs features frame: robot and obstacle_point: edge "
                         f"(got {feat.frame!r}, {feat.obstacle_point!r})")
    mirror, stretch = _Mirror(mean, std), _Stretch(mean, std, feat.goal_horizon, feat.h_clip)
    if len(yva) == 0:
        warnings.warn("no validation windows: the last epoch is kept and no accuracy is held out", stacklevel=2)
    net = LstmDnn(model)
    opt = torch.optim.Adam(net.parameters(), lr=training.lr, weight_decay=training.weight_decay)
    sched = torch.optim.lr_scheduler.StepLR(opt, step_size=training.lr_step, gamma=training.lr_gamma)
    loss_fn = nn.CrossEntropyLoss()
    hist, t0 = History(), time.perf_counter()
    epochs = range(training.epochs)
    if progress:
        from tqdm import tqdm

        epochs = tqdm(epochs, desc="train", unit="epoch")
    best, best_loss, stale = None, float("inf"), 0
    for epoch in epochs:
        loss, acc = _epoch(net, opt, loss_fn, Xtr, ytr, training, gen, mirror, stretch)
        hist.lr.append(opt.param_groups[0]["lr"])
        sched.step()
        hist.train_loss.append(loss)
        hist.train_acc.append(acc)
        vl, va, _ = evaluate(net, Xva, yva)
        hist.val_loss.append(vl)
        hist.val_acc.append(va)
        if progress:
            epochs.set_postfix(loss=f"{loss:.3f}", acc=f"{acc:.3f}", val_acc=f"{va:.3f}")
        if len(yva) == 0 or vl < best_loss:
            best, best_loss, stale, hist.best_epoch = copy.deepcopy(net.state_dict()), vl, 0, epoch + 1
        else:
            stale += 1
            if training.patience and stale >= training.patience:
                hist.stopped_early = True
                break
    net.load_state_dict(best)
    hist.seconds = time.perf_counter() - t0
    return IntentModel(net, mean, std, feat, dataset, _run_info(meta, train_set, val_set, model, training, hist)), hist


def confusion_matrix(y_true: np.ndarray, y_pred: np.ndarray, n_classes: int) -> np.ndarray:
    """C[i, j] = number of windows of true class i predicted as j, shape (n, n)."""
    C = np.zeros((n_classes, n_classes), dtype=np.int64)
    np.add.at(C, (np.asarray(y_true, dtype=np.int64), np.asarray(y_pred, dtype=np.int64)), 1)
    return C


def predictions(model: IntentModel, ws: WindowSet) -> np.ndarray:
    """The trained model's predicted backup per raw window, shape (N,) (eval mode)."""
    X = torch.from_numpy(model.normalise(ws.X))
    return evaluate(model.net, X, torch.from_numpy(ws.y.astype(np.int64)))[2]


def evaluate_model(model: IntentModel, ws: WindowSet):
    """(accuracy, confusion matrix (m_k, m_k)) of a trained model on raw windows."""
    pred = predictions(model, ws)
    acc = float(np.mean(pred == ws.y)) if len(ws) else float("nan")
    return acc, confusion_matrix(ws.y, pred, model.n_backups)


def plot_history(hist: History, path: str, title: str = "LSTM-DNN training") -> None:
    """Two panels, loss and accuracy per epoch, train against validation (paper's training figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ep = np.arange(1, len(hist.train_loss) + 1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
    a.plot(ep, hist.train_loss, label="train")
    a.plot(ep, hist.val_loss, label="validation")
    if hist.best_epoch:
        for axis in (a, b):
            axis.axvline(hist.best_epoch, color="0.5", ls=":", label="best (kept)" if axis is a else None)
    a.set_xlabel("epoch")
    a.set_ylabel("cross-entropy loss")
    a.legend()
    b.plot(ep, np.asarray(hist.train_acc) * 100, label="train")
    b.plot(ep, np.asarray(hist.val_acc) * 100, label="validation")
    b.set_xlabel("epoch")
    b.set_ylabel("accuracy [%]")
    b.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
