"""Labelled windows Gamma(t, H) for training, built per episode (paper, "Intention Estimation").

An ``Episode`` is one recorded run resampled to the feature rate: times t (n,), features gamma
(n, 12) and the driver's label (n,) -- the backup he or she chose by the last button press, held
until the next press, -1 before the first press.

``make_windows`` shifts the labels back in time by ``latency`` (label'[k] = label[k + L], the last
label held at the end) and cuts windows of H+1 = ``window`` steps: the window ending at step e,
gamma[e-H .. e], is labelled with the backup chosen NEXT, label'[e+1].  Windows whose label is -1
are dropped.  ``split_by_episode`` holds whole episodes out for validation, never single windows.
``normalisation`` gives the per-feature mean and std of a training set (saved with the model).
"""
import json
import math
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ...obstacles import Obstacle
from ..commands import CommandHistory
from ..config import DatasetConfig, FeatureConfig, LabelCheckConfig
from ..features import FEATURE_NAMES, N_FEATURES, features
from ..model import DEAD_STD

NO_LABEL = -1
ObstacleSource = Union[Sequence[Obstacle], Callable[[float], Sequence[Obstacle]]]


@dataclass
class Episode:
    """One run at the feature rate: t (n,), gamma (n, 12), label (n,) int (-1 = none yet)."""

    name: str
    t: np.ndarray
    gamma: np.ndarray
    label: np.ndarray

    def __post_init__(self):
        n = len(self.t)
        if self.gamma.shape != (n, N_FEATURES) or self.label.shape != (n,):
            raise ValueError(f"episode {self.name!r}: t {np.shape(self.t)}, gamma {self.gamma.shape} and "
                             f"label {self.label.shape} do not match (n, {N_FEATURES})")


@dataclass
class WindowSet:
    """Windows X (N, H+1, 12) float32, labels y (N,) int64, episode index (N,) into ``episodes``."""

    X: np.ndarray
    y: np.ndarray
    episode: np.ndarray
    episodes: List[str] = field(default_factory=list)
    info: Dict[str, Any] = field(default_factory=dict)  # how the set was made (JSON-ready), kept in the file

    def __len__(self) -> int:
        return len(self.y)

    def subset(self, mask: np.ndarray) -> "WindowSet":
        return WindowSet(self.X[mask], self.y[mask], self.episode[mask], list(self.episodes), dict(self.info))

    def save(self, path: str) -> None:
        np.savez_compressed(path, X=self.X, y=self.y, episode=self.episode, episodes=np.array(self.episodes),
                            info=np.array(json.dumps(self.info)))

    @classmethod
    def concat(cls, sets: Sequence["WindowSet"]) -> "WindowSet":
        """One set of several (episode indices renumbered; info lists the parts under 'parts')."""
        if not sets:
            raise ValueError("no window sets given")
        if len(sets) == 1:
            return sets[0]
        shapes = {s.X.shape[1:] for s in sets}
        if len(shapes) != 1:
            raise ValueError(f"window sets of different shapes cannot be joined: {sorted(shapes)}")
        offsets = np.cumsum([0] + [len(s.episodes) for s in sets[:-1]])
        info = dict(sets[0].info)
        info["parts"] = [s.info for s in sets]
        return cls(np.concatenate([s.X for s in sets]), np.concatenate([s.y for s in sets]),
                   np.concatenate([s.episode + o for s, o in zip(sets, offsets)]),
                   [name for s in sets for name in s.episodes], info)

    @classmethod
    def load(cls, path: str) -> "WindowSet":
        with np.load(path, allow_pickle=False) as d:
            info = json.loads(str(d["info"])) if "info" in d.files else {}
            return cls(d["X"], d["y"], d["episode"], [str(s) for s in d["episodes"]], info)


def zoh_indices(t: np.ndarray, rate: float) -> np.ndarray:
    """Indices into the increasing times t of the zero-order-hold samples on the grid t[0] + k / rate."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) == 0 or np.any(np.diff(t) < 0):
        raise ValueError("t must be a non-empty, non-decreasing 1-D array")
    grid = t[0] + np.arange(int(math.floor((t[-1] - t[0]) * rate + 1e-9)) + 1) / rate
    return np.searchsorted(t, grid + 1e-9, side="right") - 1


def episode_from_steps(name: str, t, pose, velocity, u_des, obstacles: ObstacleSource, label,
                       dataset: DatasetConfig = DatasetConfig(), feat: FeatureConfig = FeatureConfig()) -> Episode:
    """Resample a recorded run (any rate) to the feature rate and compute gamma there.

    t (n,) [s], pose (n, 4) [x, y, z, theta], velocity (n, 4) world frame, u_des (n, 2), label (n,)
    int (-1 = none); obstacles: the obstacles at t = 0 (moved with ``Obstacle.at``), or a callable
    t -> obstacles at t.
    """
    t = np.asarray(t, dtype=float)
    idx = zoh_indices(t, dataset.rate)
    grid = t[0] + np.arange(len(idx)) / dataset.rate
    at = obstacles if callable(obstacles) else (lambda s: [o.at(s - t[0]) for o in obstacles])
    pose, velocity, u_des = np.asarray(pose, float), np.asarray(velocity, float), np.asarray(u_des, float)
    hist = CommandHistory(feat.w_tau, feat.v_tau) if feat.commands == "history" else None
    gamma = np.array([features(pose[i], velocity[i], u_des[i], at(t[i]), feat,
                               None if hist is None else hist.update(s, u_des[i]))
                      for s, i in zip(grid, idx)]).reshape(-1, N_FEATURES)
    return Episode(name, grid, gamma, np.asarray(label, dtype=np.int64)[idx])


def shift_labels(label: np.ndarray, steps: int) -> np.ndarray:
    """label'[k] = label[min(k + steps, n - 1)]: the label shifted ``steps`` back in time, shape (n,)."""
    if steps < 0:
        raise ValueError(f"steps must be >= 0; got {steps}")
    label = np.asarray(label)
    if steps == 0 or len(label) == 0:
        return label.copy()
    return np.concatenate([label[steps:], np.repeat(label[-1:], min(steps, len(label)))])[: len(label)]


def episode_windows(ep: Episode, config: DatasetConfig = DatasetConfig()) -> Tuple[np.ndarray, np.ndarray]:
    """X (N, H+1, 12) float32 and y (N,) of one episode (unlabelled windows dropped)."""
    W = config.window
    lab = shift_labels(ep.label, config.latency_steps)
    ends = np.arange(W - 1, len(ep.t) - 1, config.stride)
    ends = ends[lab[ends + 1] != NO_LABEL] if len(ends) else ends
    X = np.stack([ep.gamma[e - W + 1:e + 1] for e in ends]).astype(np.float32) if len(ends) else \
        np.zeros((0, W, N_FEATURES), np.float32)
    return X, lab[ends + 1].astype(np.int64) if len(ends) else np.zeros(0, np.int64)


def make_windows(episodes: Sequence[Episode], config: DatasetConfig = DatasetConfig()) -> WindowSet:
    """All windows of all episodes, each tagged with its episode's index."""
    Xs, ys, eps = [], [], []
    for k, ep in enumerate(episodes):
        X, y = episode_windows(ep, config)
        Xs.append(X)
        ys.append(y)
        eps.append(np.full(len(y), k, dtype=np.int64))
    if not Xs:
        raise ValueError("no episodes given")
    return WindowSet(np.concatenate(Xs), np.concatenate(ys), np.concatenate(eps), [ep.name for ep in episodes])


def split_by_episode(ws: WindowSet, val_fraction: float, seed: int = 0,
                     min_val_episodes: int = 5) -> Tuple[WindowSet, WindowSet]:
    """(train, validation): a seeded random round(val_fraction * n_episodes) episodes go to validation.

    Every window of an episode lands on the same side.  The share of episodes is never raised to
    make a split: with too few episodes for one (round(...) == 0, or no episode left to train on)
    it raises ValueError and says to pass a separate validation set; fewer than
    ``min_val_episodes`` validation episodes give a warning.
    """
    ids = np.unique(ws.episode)
    if val_fraction <= 0:
        return ws, ws.subset(np.zeros(len(ws), bool))
    n_val = int(round(val_fraction * len(ids)))
    if n_val < 1 or n_val >= len(ids):
        raise ValueError(f"val_fraction {val_fraction:g} of {len(ids)} episodes with windows holds out {n_val} "
                         "episodes: too few episodes to split by episode; record more episodes (a bag can be cut "
                         "into several), or validate on a separate data set (mbcbf intent train --val-data)")
    if n_val < min_val_episodes:
        warnings.warn(f"the validation split holds only {n_val} of {len(ids)} episodes ({n_val / len(ids):.0%}; "
                      f"fewer than {min_val_episodes}): its accuracy says little about new data; prefer a separate "
                      "validation set (--val-data) or more episodes", stacklevel=2)
    val_ids = np.random.default_rng(seed).permutation(ids)[:n_val]
    val = np.isin(ws.episode, val_ids)
    return ws.subset(~val), ws.subset(val)




def normalisation(X: np.ndarray, min_std: float = DEAD_STD) -> Tuple[np.ndarray, np.ndarray]:
    """Per-feature mean and std over every step of every window, X (N, H+1, F) -> (F,), (F,).

    A feature whose std is below ``min_std`` (constant in training: z, zdot and the lateral velocity
    of a planar unicycle) gets std = inf, so that it normalises to exactly 0 whatever its value at
    run time.  Its network weights never saw a non-zero input, so a real robot's odometry height,
    slope or side slip would otherwise enter amplified 1000-fold through untrained weights.
    """
    flat = np.asarray(X, dtype=np.float64).reshape(-1, X.shape[-1])
    if len(flat) == 0:
        raise ValueError("cannot normalise an empty set of windows")
    std = flat.std(axis=0)
    return flat.mean(axis=0), np.where(std < min_std, np.inf, std)


def class_counts(y: np.ndarray, n_classes: int) -> np.ndarray:
    return np.bincount(np.asarray(y, dtype=np.int64), minlength=n_classes)[:n_classes]


def labels_from_presses(t: np.ndarray, press_t: Sequence[float], press_backup: Sequence[int],
                        initial: Optional[int] = None) -> np.ndarray:
    """Per-step label (n,) from button presses: the backup of the last press at or before t[k] (held).

    Steps before the first press get ``initial``, or -1 when it is None.
    """
    t = np.asarray(t, dtype=float)
    press_t = np.asarray(press_t, dtype=float)
    order = np.argsort(press_t, kind="stable")
    press_t, press_b = press_t[order], np.asarray(press_backup, dtype=np.int64)[order]
    k = np.searchsorted(press_t, t + 1e-12, side="right") - 1
    out = np.where(k >= 0, press_b[np.maximum(k, 0)] if len(press_b) else NO_LABEL, NO_LABEL)
    if initial is not None:
        out[k < 0] = initial
    return out.astype(np.int64)


V_DES = FEATURE_NAMES.index("v_des")
MOTION_CODE = {"forward": 1, "still": 0, "reverse": -1}


@dataclass(frozen=True)
class LateLabel:
    """A label change that came ``lag`` seconds after the motion it labels began (``late_labels``)."""

    episode: str
    t_press: float  # when the label changed [s, episode time]
    t_motion: float  # when the driver's motion of the new label began [s]
    label: int  # the new label
    previous: int  # the label before (-1: none yet)

    @property
    def lag(self) -> float:
        return self.t_press - self.t_motion

    def __str__(self) -> str:
        return (f"{self.episode}: label {self.previous} -> {self.label} at t = {self.t_press:.2f} s, "
                f"{self.lag:.2f} s after the motion began (t = {self.t_motion:.2f} s)")


def motion_class(v_des: np.ndarray, rate: float, config: LabelCheckConfig = LabelCheckConfig()) -> np.ndarray:
    """(n,) int: +1 forward, 0 still, -1 reverse, from the driver's v_des (n,) on a grid of ``rate`` Hz,
    averaged over ``config.smooth`` seconds (centred, shrinking at the ends) and classed by ``config.v_move``."""
    v = np.asarray(v_des, dtype=float)
    half = int(round(config.smooth * rate / 2))
    if half > 0 and len(v):
        c = np.concatenate([[0.0], np.cumsum(v)])
        i = np.arange(len(v))
        lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, len(v))
        v = (c[hi] - c[lo]) / (hi - lo)
    return np.where(v >= config.v_move, 1, np.where(v <= -config.v_move, -1, 0)).astype(int)


def late_labels(ep: Episode, config: LabelCheckConfig = LabelCheckConfig()) -> List[LateLabel]:
    """Label changes pressed late: the label changes well after the motion did.

    At each step k where the label changes to b (>= 0), walk back from k over the steps whose
    motion class (``motion_class`` of the episode's v_des feature) is already the one b means
    (``config.motion[b]``); the first of them is when that motion began.  A change whose motion
    began more than ``config.max_lag`` before it is returned.  A press made before its motion (a
    driver who presses, then stops or reverses) is never late; neither is a change whose motion
    class at the press is not b's (nothing to compare with).
    """
    if len(ep.t) < 2:
        return []
    rate = 1.0 / float(np.median(np.diff(ep.t)))
    cls = motion_class(ep.gamma[:, V_DES], rate, config)
    want = [MOTION_CODE[m] for m in config.motion]
    out = []
    for k in np.flatnonzero(np.diff(ep.label) != 0) + 1:
        b = int(ep.label[k])
        if b < 0 or b >= len(want) or cls[k] != want[b]:
            continue
        j = k
        while j > 0 and cls[j - 1] == want[b]:
            j -= 1
        if ep.t[k] - ep.t[j] > config.max_lag + 1e-9:
            out.append(LateLabel(ep.name, float(ep.t[k]), float(ep.t[j]), b, int(ep.label[k - 1])))
    return out
