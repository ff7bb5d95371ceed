"""The LSTM-DNN reward model R(Gamma) and its file format (paper, "Intention Estimation").

``LstmDnn`` maps a normalised window Gamma, shape (batch, H+1, 12), to logits, shape (batch, m_k):
a ``layers``-deep LSTM (``hidden`` units, dropout between layers), its last output through a DNN
decoder (ReLU hidden layers with dropout) and a linear layer.  The rewards are R = sigmoid(logits);
training uses softmax cross-entropy on the logits.

``IntentModel`` bundles the network with everything needed to use it: the normalisation statistics
of the training set, the feature and window settings, and metadata.  ``save_model`` writes one
torch file; ``load_model(path)`` is the factory that reads it (``weights_only``), and raises
``ModelLoadError`` (a ValueError) with the reason when the file is missing, corrupt or of another
format.  Inference runs under ``torch.no_grad()`` (``rewards``: ``torch.inference_mode()``).
"""
import hashlib
import os
from typing import Any, Dict, Optional

import numpy as np
import torch
from torch import nn

from ..config import GOAL_HORIZON_KEY, repo_path
from .config import DatasetConfig, FeatureConfig, ModelConfig

DEAD_STD = 1e-3  # a feature that varies less than this over the training set carries nothing (1 mm, 1 mm/s, 1 mrad)
DEFAULT_MODEL = repo_path("models", "intent-lstm.pt")  # the shipped model

FORMAT = "mbcbf-intention-v1"


class ModelLoadError(ValueError):
    """An intention model file could not be used (missing, corrupt, wrong format or shape)."""


class LstmDnn(nn.Module):
    """Gamma (batch, H+1, n_features) -> logits (batch, n_backups)."""

    def __init__(self, config: ModelConfig = ModelConfig()):
        super().__init__()
        self.config = config
        self.lstm = nn.LSTM(config.n_features, config.hidden, num_layers=config.layers, batch_first=True,
                            dropout=config.lstm_dropout if config.layers > 1 else 0.0)
        layers, width = [], config.hidden
        for size in config.decoder:
            layers += [nn.Linear(width, size), nn.ReLU(), nn.Dropout(config.decoder_dropout)]
            width = size
        layers.append(nn.Linear(width, config.n_backups))
        self.decoder = nn.Sequential(*layers)

    def forward(self, gamma: torch.Tensor) -> torch.Tensor:
        out, _ = self.lstm(gamma)
        return self.decoder(out[:, -1, :])


class IntentModel:
    """A trained LstmDnn with its normalisation and settings; ``rewards(window)`` gives R, shape (m_k,)."""

    def __init__(self, net: LstmDnn, mean: np.ndarray, std: np.ndarray, features: FeatureConfig,
                 dataset: DatasetConfig, meta: Optional[Dict[str, Any]] = None):
        n = net.config.n_features
        if np.shape(mean) != (n,) or np.shape(std) != (n,):
            raise ValueError(f"mean and std must have shape ({n},); got {np.shape(mean)}, {np.shape(std)}")
        if not np.all(np.asarray(std) > 0):
            raise ValueError(f"std must be > 0; got {std}")
        self.net = net.eval()
        self.mean = np.asarray(mean, dtype=np.float32)
        # dead features (std inf; files written before that stored the floor, 1e-3) normalise to 0
        std = np.asarray(std, dtype=np.float64)
        self.std = np.where(std <= DEAD_STD * (1.0 + 1e-6), np.inf, std).astype(np.float32)
        self.features = features
        self.dataset = dataset
        self.meta = dict(meta or {})
        # eval-mode decoder (dropout is the identity) as numpy layers: one window per control step
        # does not pay for torch's per-module dispatch (about 50 us of 0.35 ms)
        linears = [m for m in net.decoder if isinstance(m, nn.Linear)]
        self._decoder = [(m.weight.detach().numpy().copy(), m.bias.detach().numpy().copy()) for m in linears]

    @property
    def dead(self) -> np.ndarray:
        """Indices of the features masked because they were constant in training (std inf)."""
        return np.flatnonzero(np.isinf(self.std))

    @property
    def window(self) -> int:
        """H + 1, the number of steps the model reads."""
        return self.dataset.window

    @property
    def net_features(self) -> int:
        """Features per step (12)."""
        return self.net.config.n_features

    @property
    def n_backups(self) -> int:
        return self.net.config.n_backups

    def normalise(self, gamma: np.ndarray) -> np.ndarray:
        """(gamma - mean) / std in float32 (elementwise, so a step normalised alone is bit-identical)."""
        return (np.asarray(gamma, dtype=np.float32) - self.mean) / self.std  # float32 - float32: float32

    def logits(self, windows: np.ndarray) -> np.ndarray:
        """Logits for raw windows, shape (batch, H+1, 12) -> (batch, m_k)."""
        x = torch.from_numpy(self.normalise(windows))
        with torch.no_grad():
            return self.net(x).numpy()

    def rewards(self, window: np.ndarray) -> np.ndarray:
        """R = sigmoid(logits) for one raw window, shape (H+1, 12) -> (m_k,).

        The LSTM runs in torch, the decoder in numpy (same eval-mode arithmetic as LstmDnn.forward).
        """
        window = np.asarray(window)
        if window.shape != (self.window, self.net.config.n_features):
            raise ValueError(f"window must have shape ({self.window}, {self.net.config.n_features}); "
                             f"got {window.shape}")
        return self.rewards_normalised(self.normalise(window))

    def rewards_normalised(self, z: np.ndarray) -> np.ndarray:
        """R for one already normalised float32 window, shape (H+1, 12) -> (m_k,); no checks.

        The run-time path (Predictor.push) keeps its buffer normalised, so each step is normalised
        once when pushed rather than the whole window at every step.
        """
        # A saturated LSTM (e.g. a constant input repeated over the window: the robot standing still)
        # produces subnormal floats, which the CPU handles about 30 % slower; flush them to zero for
        # this call only (the change to R is below 1e-37).  The flag is per thread and off by default
        # (torch has no getter; nothing in mbcbf sets it), so it is switched off again afterwards.
        torch.set_flush_denormal(True)
        try:
            with torch.inference_mode():  # cheaper to enter than no_grad; the output is only read as numpy
                z = self.net.lstm(torch.from_numpy(z)[None])[0][0, -1].numpy()
        finally:
            torch.set_flush_denormal(False)
        for W, b in self._decoder[:-1]:
            z = np.maximum(W @ z + b, 0.0)
        W, b = self._decoder[-1]
        return 1.0 / (1.0 + np.exp(-(W @ z + b)))


def save_model(model: IntentModel, path: str) -> None:
    """Write model to path (one torch file, loadable with weights_only=True)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    torch.save({
        "format": FORMAT,
        "model": model.net.config.to_dict(),
        "features": model.features.to_dict(),
        "dataset": model.dataset.to_dict(),
        "mean": torch.from_numpy(model.mean.copy()),
        "std": torch.from_numpy(model.std.copy()),
        "state_dict": model.net.state_dict(),
        "meta": model.meta,
    }, path)


def load_model(path: str, threads: Optional[int] = 1) -> IntentModel:
    """Read a model written by save_model; ``threads`` sets torch's intra-op threads (None keeps them).

    Raises ModelLoadError naming the file and the problem.
    """
    if threads is not None:
        torch.set_num_threads(threads)
    if not os.path.isfile(path):
        raise ModelLoadError(f"intention model file not found: {path!r}")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for a bad file; all mean "corrupt"
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ModelLoadError(f"intention model file {path!r} is corrupt or not a torch file "
                             f"({type(exc).__name__}: {first[:120]})") from exc
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        got = blob.get("format") if isinstance(blob, dict) else type(blob).__name__
        raise ModelLoadError(f"intention model file {path!r} has format {got!r}; expected {FORMAT!r}")
    try:
        net = LstmDnn(ModelConfig.from_dict(blob["model"]))
        net.load_state_dict(blob["state_dict"])
        return IntentModel(net, blob["mean"].numpy(), blob["std"].numpy(),
                           FeatureConfig.from_dict(blob["features"]), DatasetConfig.from_dict(blob["dataset"]),
                           blob.get("meta"))
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise ModelLoadError(f"intention model file {path!r} does not match the model: {exc}") from exc


def check_goal_horizon(model: IntentModel, horizon: float, path: str = "the intention model") -> None:
    """ModelLoadError unless the model's features were made with x_g's horizon ``horizon`` (the filter's
    filter.unblock.horizon): its h(x_g) would then mean another goal than the filter's.  The model file (and
    its card, "goal horizon ... s") records the horizon it was trained with."""
    trained = float(model.features.goal_horizon)
    if abs(trained - float(horizon)) > 1e-9:
        raise ModelLoadError(f"{path} was trained with the intermediate goal x_g at {trained:g} s (its card: "
                             f"goal horizon), but {GOAL_HORIZON_KEY} is {float(horizon):g} s: retrain it "
                             f"(mbcbf intent train) or set the horizon back to {trained:g} s")


def file_hash(path: str, n: int = 12) -> str:
    """The first n hex digits of the file's sha256 (logged by the intention node with the model's summary)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:n]


def summary(model: IntentModel) -> str:
    """One line on what the model was trained on and how it scored (logged by the intention node)."""
    m = model.meta
    info = m.get("data_info", {})

    def describe(i):
        src = i.get("source", "?")
        return f"bags {', '.join(i.get('bags', []))}" if src == "bags" else f"{src} (families {i.get('families')})"

    what = " + ".join(describe(i) for i in info.get("parts", [info]))
    fam = m.get("family_accuracy")
    tail = f"; held-out families {fam.get('held-out (pooled)', float('nan')) * 100:.1f} %" if fam else ""
    val = m.get("val_accuracy", float("nan")) * 100
    return f"trained on {what} ({m.get('n_train')} windows), validation {val:.1f} % (epoch {m.get('best_epoch')}){tail}"
