"""The steps the CLI and the reproduction test share: data -> windows -> split -> train -> evaluate."""
import os
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .config import IntentConfig
from .dataset import Episode, WindowSet, make_windows, split_by_episode
from .model import IntentModel
from .train import History, evaluate_model, train

DEFAULT_CONFIG = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "config", "intention.yaml"))


def load_config(path: Optional[str] = None) -> IntentConfig:
    """config/intention.yaml (or ``path``)."""
    return IntentConfig.from_yaml(path or DEFAULT_CONFIG)


def sim_windows(cfg: IntentConfig, progress: bool = False) -> WindowSet:
    """Windows of cfg.simdata's synthetic episodes."""
    from .simdata import sim_episodes

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=cfg.simdata.episodes, desc="simulate", unit="episode")
    eps = sim_episodes(cfg.simdata, cfg.dataset, cfg.features, progress=(lambda i: bar.update(1)) if bar else None)
    if bar:
        bar.close()
    ws = make_windows(eps, cfg.dataset)
    ws.info = {"source": "sim", "simdata": cfg.simdata.to_dict()}
    return ws


def bag_windows(paths: Sequence[str], cfg: IntentConfig, topics=None) -> WindowSet:
    """Windows of the episodes in rosbags (see mbcbf.intention.bags)."""
    from .bags import BagTopics, episodes_from_bags

    eps: List[Episode] = episodes_from_bags(paths, topics=topics or BagTopics(), dataset=cfg.dataset, feat=cfg.features)
    ws = make_windows(eps, cfg.dataset)
    ws.info = {"source": "bags", "bags": [os.path.basename(p) for p in paths]}
    return ws


def fit(ws: WindowSet, cfg: IntentConfig, progress: bool = False,
        meta: Optional[Dict] = None) -> Tuple[IntentModel, History, WindowSet, WindowSet]:
    """Split ws by episode (cfg.dataset) and train (cfg.model, cfg.training): (model, history, train, val)."""
    tr, va = split_by_episode(ws, cfg.dataset.val_fraction, cfg.dataset.seed)
    model, hist = train(tr, va, cfg.model, cfg.training, cfg.dataset, cfg.features, progress=progress, meta=meta)
    return model, hist, tr, va


def held_out(ws: WindowSet, model: IntentModel) -> WindowSet:
    """The windows of ws whose episodes the model was validated on (meta val_episodes)."""
    names = set(model.meta.get("val_episodes", []))
    if not names:
        raise ValueError("the model's metadata lists no validation episodes")
    keep = np.array([ws.episodes[k] in names for k in ws.episode], dtype=bool)
    return ws.subset(keep)


def report(model: IntentModel, ws: WindowSet) -> str:
    """Accuracy and confusion matrix as text."""
    acc, C = evaluate_model(model, ws)
    n = model.n_backups
    lines = [f"windows: {len(ws)}   accuracy: {acc * 100:.2f} %", "confusion (rows: label k_bi, columns: predicted)",
             "        " + "".join(f"{'k_b' + str(j):>8}" for j in range(n))]
    for i in range(n):
        lines.append(f"{'k_b' + str(i):>8}" + "".join(f"{C[i, j]:>8d}" for j in range(n)))
    return "\n".join(lines)


def model_card(model: IntentModel, val: WindowSet, hist: History, command: str) -> str:
    """A markdown card: data, seeds, the reproducing commands and the held-out accuracy."""
    m = model.meta
    sim = m.get("data_info", {}).get("simdata", {})
    return "\n".join([
        "# Intention model card: `" + m.get("name", "intent-lstm.pt") + "`",
        "",
        "LSTM-DNN of the paper's section \"Intention Estimation\" (mbcbf.intention.model.LstmDnn):",
        f"{model.net.config.layers} x {model.net.config.hidden} LSTM (dropout {model.net.config.lstm_dropout}), "
        f"decoder {list(model.net.config.decoder)} ReLU (dropout {model.net.config.decoder_dropout}), "
        f"{model.n_backups} sigmoid rewards. Features: frame `{model.features.frame}`, goal horizon "
        f"{model.features.goal_horizon} s; windows of {model.window} steps at {model.dataset.rate:g} Hz, label "
        f"latency {model.dataset.latency} s.",
        "",
        "## Data",
        f"- Synthetic: {sim.get('episodes')} mbcbf.sim random-scenario episodes (seeds {sim.get('seed')}.."
        f"{sim.get('seed', 0) + sim.get('episodes', 1) - 1}, at most {sim.get('duration')} s each), kinds per cycle "
        f"{sim.get('kinds')}, labels `{sim.get('labels', 'driver')}`.",
        f"- Split by episode (seed {model.dataset.seed}, {model.dataset.val_fraction:.0%} of the episodes held out): "
        f"{m['n_train']} training windows (per backup {m['train_counts']}), {m['n_val']} validation windows "
        f"(per backup {m['val_counts']}) from {len(m.get('val_episodes', []))} held-out episodes.",
        "",
        "## Training",
        f"- Seed {m['seed']}, {m['epochs']} epochs, Adam + StepLR, softmax cross-entropy on the logits, one thread; "
        f"{m['train_seconds']} s on this machine.",
        "- Learning curves: `intent-lstm-training.png`.",
        "",
        "## Held-out accuracy",
        f"- Validation (held-out episodes): **{m['val_accuracy'] * 100:.2f} %**",
        "",
        "```",
        report(model, val),
        "```",
        "",
        "## Reproduce",
        "```",
        "mbcbf intent dataset --source sim --out out/intent/sim.npz",
        command,
        "mbcbf intent eval --model models/intent-lstm.pt --data out/intent/sim.npz --split val",
        "```",
        "`test/test_intent_reproduce.py` does the same in Python and checks the accuracy within 1 point.",
        "",
    ])
