"""The steps the CLI and the reproduction test share: data -> windows -> split -> train -> evaluate -> card."""
import os
import warnings
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..config import DEFAULT_CONFIG, FeatureConfig, IntentConfig, load_config  # noqa: F401 (re-exported)
from ..features import FEATURE_NAMES
from ..model import IntentModel, file_hash, summary  # noqa: F401 (re-exported)
from .data_families import HELD_OUT, HELD_OUT_STYLES, TRAIN_FAMILY, family_names, family_of
from .dataset import Episode, WindowSet, late_labels, make_windows, split_by_episode
from .train import History, confusion_matrix, evaluate_model, predictions, train


def _bar(total: int, desc: str, progress: bool):
    if not progress:
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="episode")
    return bar, (lambda i: bar.update(1))


def _made_with(cfg: IntentConfig) -> Dict:
    return {"features": cfg.features.to_dict(), "rate": cfg.dataset.rate, "window": cfg.dataset.window,
            "latency": cfg.dataset.latency}


def label_latency(ws: WindowSet) -> Optional[float]:
    """The label latency [s] ws's labels were made with; None for sets made before it was recorded.

    ValueError for joined sets whose parts disagree (their labels mean different things)."""
    parts = ws.info.get("parts") or [ws.info]
    found = {float(p["latency"]) for p in parts if "latency" in p}
    if len(found) > 1:
        raise ValueError(f"the joined data sets were labelled with different latencies {sorted(found)} s")
    return found.pop() if found else None


def check_latency(cfg_latency: float, ws: WindowSet) -> Optional[str]:
    """None when ws's labels were made with ``cfg_latency`` (or do not say), else what differs."""
    made = label_latency(ws)
    if made is None or abs(made - cfg_latency) < 1e-9:
        return None
    return (f"the labels were made with latency {made:g} s, the model's config says {cfg_latency:g} s "
            "(dataset.latency)")


def check_compatible(model: IntentModel, ws: WindowSet) -> None:
    """ValueError when ws was made with other features, rate or window than the model reads."""
    made = {k: ws.info[k] for k in ("features", "rate", "window") if k in ws.info}
    if "features" in made:  # sets made before a feature option existed hold its default
        made["features"] = FeatureConfig.from_dict(made["features"]).to_dict()
    want = {"features": model.features.to_dict(), "rate": model.dataset.rate, "window": model.window}
    bad = {k: (v, want[k]) for k, v in made.items() if v != want[k]}
    if bad or ws.X.shape[1:] != (model.window, model.net_features):
        raise ValueError(f"the data set was made for another model (data vs model: {bad}, windows {ws.X.shape[1:]}); "
                         "rebuild it with the model's config (mbcbf intent dataset --config ...)")


def sim_windows(cfg: IntentConfig, progress: bool = False) -> WindowSet:
    """Windows of the training family (cfg.simdata: the ``base`` family of mbcbf.intention.training.data_families)."""
    from .simdata import sim_episodes

    bar, tick = _bar(cfg.simdata.episodes, "simulate", progress)
    eps = sim_episodes(cfg.simdata, cfg.dataset, cfg.features, progress=tick)
    if bar:
        bar.close()
    ws = make_windows(eps, cfg.dataset)
    ws.info = {"source": "sim", "families": [TRAIN_FAMILY], "simdata": cfg.simdata.to_dict(), **_made_with(cfg)}
    return ws


def family_windows(cfg: IntentConfig, names: Optional[Sequence[str]] = None, progress: bool = False) -> WindowSet:
    """Windows of cfg.families' evaluation families (episodes named '<family>/...')."""
    from .simdata import family_episodes

    fam = cfg.families
    names = list(names) if names is not None else family_names(fam.names)
    bar, tick = _bar(fam.episodes * len(names), "simulate families", progress)
    eps = family_episodes(names, fam.episodes, fam.seed, cfg.dataset, cfg.features, duration=fam.duration,
                          labels=cfg.simdata.labels, progress=tick, population=cfg.population)
    if bar:
        bar.close()
    ws = make_windows(eps, cfg.dataset)
    ws.info = {"source": "families", "families": names, "config": fam.to_dict(), **_made_with(cfg)}
    if "population" in names:
        ws.info["population"] = cfg.population.to_dict()
    return ws


def bag_windows(paths: Sequence[str], cfg: IntentConfig, topics=None) -> WindowSet:
    """Windows of the episodes in rosbags (see mbcbf.intention.training.bags)."""
    from .bags import BagTopics, episodes_from_bags

    eps: List[Episode] = episodes_from_bags(paths, topics=topics or BagTopics(), dataset=cfg.dataset, feat=cfg.features)
    ws = make_windows(eps, cfg.dataset)
    late = [str(flag) for ep in eps for flag in late_labels(ep, cfg.label_check)]
    ws.info = {"source": "bags", "bags": [os.path.basename(p) for p in paths], **_made_with(cfg),
               "late_labels": late}
    return ws


def fit(ws: WindowSet, cfg: IntentConfig, progress: bool = False, meta: Optional[Dict] = None,
        val: Optional[WindowSet] = None) -> Tuple[IntentModel, History, WindowSet, WindowSet]:
    """Train on ws (cfg.model, cfg.training): (model, history, train, val).

    Validation is ``val`` when given (a separate data set), else a split of ws by episode (cfg.dataset).
    ValueError when a set's labels were made with another latency than cfg.dataset's (the model would
    record a latency its labels do not have).
    """
    for part in (ws, val) if val is not None else (ws,):
        bad = check_latency(cfg.dataset.latency, part)
        if bad:
            raise ValueError(f"{bad}; rebuild the data set with this config (mbcbf intent dataset --config ...)")
    if val is not None:
        tr, va = ws, val
        n_val = len(np.unique(val.episode))
        if n_val < cfg.dataset.min_val_episodes:
            warnings.warn(f"the validation set holds only {n_val} episodes (fewer than "
                          f"{cfg.dataset.min_val_episodes}): its accuracy says little about new data", stacklevel=2)
    else:
        d = cfg.dataset
        tr, va = split_by_episode(ws, d.val_fraction, d.seed, d.min_val_episodes)
    model, hist = train(tr, va, cfg.model, cfg.training, cfg.dataset, cfg.features, progress=progress, meta=meta)
    return model, hist, tr, va


def held_out(ws: WindowSet, model: IntentModel) -> WindowSet:
    """The windows of ws whose episodes the model was validated on (meta val_episodes)."""
    names = set(model.meta.get("val_episodes", []))
    if not names:
        raise ValueError("the model's metadata lists no validation episodes")
    keep = np.array([ws.episodes[k] in names for k in ws.episode], dtype=bool)
    return ws.subset(keep)


def window_families(ws: WindowSet) -> np.ndarray:
    """The family of each window (N,): its episode name's prefix, 'all' when it has none."""
    return np.array([family_of(ws.episodes[k]) or "all" for k in ws.episode]) if len(ws) else np.zeros(0, str)


def by_family(ws: WindowSet) -> Dict[str, WindowSet]:
    """ws split by the family prefix of its episode names (one group 'all' when none has one)."""
    fam = window_families(ws)
    return {f: ws.subset(fam == f) for f in dict.fromkeys(fam.tolist())}


def report(model: IntentModel, ws: WindowSet) -> str:
    """Accuracy and confusion matrix as text."""
    acc, C = evaluate_model(model, ws)
    return _report_text(len(ws), acc, C)


def _report_text(n_windows: int, acc: float, C: np.ndarray) -> str:
    n = len(C)
    lines = [f"windows: {n_windows}   accuracy: {acc * 100:.2f} %", "confusion (rows: label k_bi, columns: predicted)",
             "        " + "".join(f"{'k_b' + str(j):>8}" for j in range(n))]
    for i in range(n):
        lines.append(f"{'k_b' + str(i):>8}" + "".join(f"{C[i, j]:>8d}" for j in range(n)))
    return "\n".join(lines)


LABEL_AGE_BINS = (0.0, 0.5, 1.0, 1.5, 2.5, float("inf"))  # [s] edges of label_age_report's rows


def label_age(y: np.ndarray, episode: np.ndarray, step: float) -> np.ndarray:
    """Per window, the time since its episode's label last changed [s] (the episode's first label counts as set at
    its first window, so until the first change its windows count from there); windows of one episode are
    consecutive and ``step`` s apart (DatasetConfig stride / rate), as make_windows writes them."""
    y, episode = np.asarray(y), np.asarray(episode)
    age = np.zeros(len(y))
    for e in np.unique(episode):
        idx = np.flatnonzero(episode == e)
        last = 0
        for k in range(len(idx)):
            if k > 0 and y[idx[k]] != y[idx[k - 1]]:
                last = k
            age[idx[k]] = (k - last) * step
    return age


def label_age_report(y: np.ndarray, pred: np.ndarray, episode: np.ndarray, step: float) -> str:
    """Accuracy by the time since the window's label last changed (markdown): tells errors right after a press (the
    label changed, the motion not yet: a late or early presser) from errors in steady driving (a style the model
    does not read).  The first row of each episode counts from its start."""
    age, ok = label_age(y, episode, step), np.asarray(pred) == np.asarray(y)
    rows = ["| time since the label changed | windows | share | accuracy |", "|---|---|---|---|"]
    edges = LABEL_AGE_BINS
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (age >= lo) & (age < hi)
        name = f">= {lo:g} s" if hi == float("inf") else f"{lo:g}-{hi:g} s"
        acc = f"{ok[m].mean() * 100:.2f} %" if m.any() else "-"
        rows.append(f"| {name} | {int(m.sum())} | {m.mean() * 100 if len(m) else 0.0:.1f} % | {acc} |")
    return "\n".join(rows)


def episode_interval(correct: np.ndarray, episode: np.ndarray, level: float = 0.95, n_boot: int = 2000,
                     seed: int = 0) -> Tuple[float, float]:
    """Bootstrap interval of the window accuracy, resampling whole episodes (windows of one episode are not
    independent): (low, high) at ``level``; (nan, nan) without windows."""
    ids, inv = np.unique(np.asarray(episode), return_inverse=True)
    if len(ids) == 0:
        return float("nan"), float("nan")
    ok = np.bincount(inv, weights=np.asarray(correct, dtype=float), minlength=len(ids))
    n = np.bincount(inv, minlength=len(ids)).astype(float)
    pick = np.random.default_rng(seed).integers(0, len(ids), size=(n_boot, len(ids)))
    boot = ok[pick].sum(axis=1) / n[pick].sum(axis=1)
    return float(np.quantile(boot, (1 - level) / 2)), float(np.quantile(boot, (1 + level) / 2))


def family_report(model: IntentModel, ws: WindowSet) -> Tuple[str, Dict[str, float]]:
    """Per-family accuracy table (markdown, with a 95 % interval over episodes) and confusion matrices, and
    {family: accuracy}."""
    fam_of = window_families(ws)
    pred = predictions(model, ws)  # once: every figure below is a count over these
    accs, rows, blocks = {}, ["| family | held out of training | episodes | windows | accuracy | 95 % interval |",
                              "|---|---|---|---|---|---|"], []

    def scored(mask: np.ndarray) -> Tuple[float, str]:
        correct = pred[mask] == ws.y[mask]
        lo, hi = episode_interval(correct, ws.episode[mask])
        return float(correct.mean()) if len(correct) else float("nan"), f"{lo * 100:.1f}-{hi * 100:.1f} %"

    for fam in dict.fromkeys(fam_of.tolist()):
        mask = fam_of == fam
        acc, interval = scored(mask)
        accs[fam] = acc
        held = "no" if fam in (TRAIN_FAMILY, "population") else "by symmetry (mirror augmentation)" if \
            fam == "mirror" else "yes" if fam in HELD_OUT else "yes (driver style)" if fam in HELD_OUT_STYLES else "-"
        rows.append(f"| {fam} | {held} | {len(np.unique(ws.episode[mask]))} | {int(mask.sum())} | {acc * 100:.2f} % | "
                    f"{interval} |")
        C = confusion_matrix(ws.y[mask], pred[mask], model.n_backups)
        blocks += [f"{fam}:", _report_text(int(mask.sum()), acc, C), ""]
    for key, what, pool in (("held-out (pooled)", "families", [f for f in accs if f in HELD_OUT and f != "mirror"]),
                            ("held-out styles (pooled)", "driver styles", [f for f in accs if f in HELD_OUT_STYLES])):
        if pool:
            mask = np.isin(fam_of, pool)
            acc, interval = scored(mask)
            accs[key] = acc
            n_eps = len(np.unique(ws.episode[mask]))
            rows.append(f"| **all never-seen {what} pooled** ({', '.join(pool)}) | yes | {n_eps} | "
                        f"{int(mask.sum())} | **{acc * 100:.2f} %** | {interval} |")
    rows += ["", "The interval resamples whole episodes (2000 bootstrap draws): windows of one episode are not "
                 "independent, so it is wider than a binomial one."]
    return "\n".join(rows) + "\n\n```\n" + "\n".join(blocks).rstrip() + "\n```", accs


def _data_lines(m: Dict) -> List[str]:
    info = m.get("data_info", {})
    if "parts" in info:
        return [line for part in info["parts"] for line in _data_lines({**m, "data_info": part})]
    src = info.get("source")
    if src == "sim":
        s = info.get("simdata", {})
        return [f"- Simulated: {s.get('episodes')} episodes of family `base` "
                f"(mbcbf.intention.training.data_families; seeds "
                f"{s.get('seed')}..{s.get('seed', 0) + s.get('episodes', 1) - 1}, random scenarios at most "
                f"{s.get('duration')} s, plans by their legs), kinds per cycle {s.get('kinds')}, labels "
                f"`{s.get('labels', 'driver')}` (in `{m.get('data')}`)."]
    if src == "bags":
        return [f"- Rosbags: {', '.join(info.get('bags', []))} (in `{m.get('data')}`)."]
    if src == "families":
        c, names = info.get("config", {}), ", ".join(info.get("families", []))
        return [f"- Simulated: {c.get('episodes')} episodes of each of the families {names} "
                f"(mbcbf.intention.training.data_families / .styles; seeds {c.get('seed')}.."
                f"{c.get('seed', 0) + c.get('episodes', 1) - 1}, random scenarios at most {c.get('duration')} s)"
                + (f"; driver styles drawn from `population: {info['population']}`." if "population" in info else ".")]
    return [f"- {src}: file `{m.get('data')}`, {info}."]


def model_card(model: IntentModel, val: WindowSet, hist: History, commands: Sequence[str],
               curve: Optional[str] = None, val_data: Optional[str] = None, calibration: Optional[str] = None) -> str:
    """A markdown card written from the run's real inputs: data, split, curve file, commands, accuracy."""
    m = model.meta
    c = model.net.config
    d = model.dataset
    dead = ", ".join(FEATURE_NAMES[i] for i in model.dead)
    split = (f"- Validation: the separate data set `{val_data}`" if val_data else
             f"- Split by episode (seed {d.seed}, {d.val_fraction:.0%} of the episodes held out)")
    lines = [
        "# Intention model card: `" + m.get("name", "intent-lstm.pt") + "`",
        "",
        "LSTM-DNN of the paper's section \"Intention Estimation\" (mbcbf.intention.model.LstmDnn):",
        f"{c.layers} x {c.hidden} LSTM (dropout {c.lstm_dropout}), decoder {list(c.decoder)} ReLU (dropout "
        f"{c.decoder_dropout}), {model.n_backups} sigmoid rewards. Features: frame `{model.features.frame}` (obstacle "
        f"point `{model.features.obstacle_point}`), goal horizon {model.features.goal_horizon} s; windows of "
        f"{model.window} steps at {d.rate:g} Hz, each labelled with the backup chosen at the next step, label latency "
        f"{d.latency} s on top. Constant in the training data, so "
        f"masked (they normalise to 0 whatever a robot reports): {dead or 'none'}.",
        "",
        "## Data",
        *_data_lines(m),
        f"{split}: {m['n_train']} training windows from {m.get('train_episodes')} episodes (per backup "
        f"{m['train_counts']}), {m['n_val']} validation windows (per backup {m['val_counts']}) from "
        f"{len(m.get('val_episodes', []))} episodes.",
        "",
        "## Training",
        f"- Seed {m['seed']}, at most {m['epochs']} epochs, {m.get('epochs_run')} run"
        f"{' (stopped early)' if m.get('stopped_early') else ''}; weights of epoch {m.get('best_epoch')} (lowest "
        f"validation loss) kept. Adam + StepLR, softmax cross-entropy on the logits, mirror augmentation "
        f"{'on' if m.get('mirror') else 'off'}, one thread; {m['train_seconds']} s on this machine.",
        f"- Learning curves: `{os.path.basename(curve)}`." if curve else "- Learning curves: not drawn (no --plot).",
        "",
        "## Validation accuracy",
        f"- Validation (best epoch): **{m['val_accuracy'] * 100:.2f} %**",
        "",
        "```",
        report(model, val),
        "```",
        "",
        "## Calibration on the validation windows\n\n" + (calibration or "Not computed (no --card run)."),
        "",
        "## Commands that made this model",
        "```",
        *commands,
        "```",
        "",
    ]
    return "\n".join(lines)


def card_with_section(card: str, header: str, body: str) -> str:
    """The card with the section ``header`` ('## ...') replaced by body where it stands, or appended."""
    lines = card.rstrip("\n").split("\n")
    block = [header, ""] + body.rstrip("\n").split("\n")
    if header in lines:
        i = lines.index(header)
        j = next((k for k in range(i + 1, len(lines)) if lines[k].startswith("## ")), len(lines))
        rest = lines[j:]
        return "\n".join(lines[:i] + block + ([""] + rest if rest else [])) + "\n"
    return "\n".join(lines).rstrip("\n") + "\n\n" + "\n".join(block) + "\n"
