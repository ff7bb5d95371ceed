"""Intention-estimator settings: one frozen dataclass per stage, validated once.

Every field has its default and its meaning in ``config/intention.yaml``; the sections there are
``features``, ``dataset``, ``model``, ``training`` and ``predictor``.
"""
import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Dict, Mapping, Optional, Tuple

from ..config import FromDict, UnblockConfig, goal_horizon, load_yaml, moved_goal_horizon, repo_path
from .commands import COMMANDS
from .population import PopulationConfig

FRAMES = ("robot", "obstacle", "inertial")
DEFAULT_CONFIG = repo_path("config", "intention.yaml")


def _positive(owner: str, name: str, value, integer: bool = False, allow_zero: bool = False):
    kind = int if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kind):
        raise TypeError(f"{owner}.{name} must be {'an integer' if integer else 'a number'}; got {value!r}")
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{owner}.{name} must be finite and {'>=' if allow_zero else '>'} 0; got {value!r}")


def _fraction(owner: str, name: str, value):
    _positive(owner, name, value, allow_zero=True)
    if value >= 1:
        raise ValueError(f"{owner}.{name} must be in [0, 1); got {value!r}")


class _Section(FromDict):
    """from_dict (unknown keys are rejected by name) and to_dict shared by the sections."""

    def to_dict(self) -> Dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class FeatureConfig(_Section):
    """How one feature vector gamma_t (12,) is computed (paper, "Intention Estimation")."""

    frame: str = "robot"  # "robot": world-frame invariant; "obstacle": relative to the nearest obstacle; "inertial"
    # T_g [s]: u_des held this long gives the intermediate goal x_g (mbcbf.plant.intermediate_goal).  Not set in
    # config/intention.yaml: IntentConfig takes the filter's (config/default.yaml filter.unblock.horizon), and a
    # model file records the value it was trained with (checked against the filter's: model.check_goal_horizon)
    goal_horizon: float = UnblockConfig.horizon
    h_clip: float = 10.0  # h(x), h(x_g) are clipped to <= h_clip [m] (and set to it without obstacles)
    obstacle_point: str = "centre"  # robot frame: x, y of the nearest obstacle's "centre" or of its nearest "edge"
    #                                 point (the same for a small and a big obstacle at the same h and bearing)
    commands: str = "none"  # "history": z, ydot, zdot carry v_hold, w_low, v_low (mbcbf.intention.commands);
    #                         "none": as measured (the models before issue 22's command history)
    w_tau: float = 1.0  # [s] time constant of w_low (commands: history)
    v_tau: float = 2.0  # [s] time constant of v_low (commands: history)

    def __post_init__(self):
        if self.frame not in FRAMES:
            raise ValueError(f"FeatureConfig.frame must be one of {FRAMES}; got {self.frame!r}")
        if self.obstacle_point not in ("centre", "edge"):
            raise ValueError(f"FeatureConfig.obstacle_point must be 'centre' or 'edge'; got {self.obstacle_point!r}")
        _positive("FeatureConfig", "goal_horizon", self.goal_horizon)
        _positive("FeatureConfig", "h_clip", self.h_clip)
        if self.commands not in COMMANDS:
            raise ValueError(f"FeatureConfig.commands must be one of {COMMANDS}; got {self.commands!r}")
        _positive("FeatureConfig", "w_tau", self.w_tau)
        _positive("FeatureConfig", "v_tau", self.v_tau)


@dataclass(frozen=True)
class DatasetConfig(_Section):
    """How per-step features and labels become labelled windows."""

    rate: float = 20.0  # feature rate [Hz] (the paper's; config/intention.yaml and the shipped model use 10)
    window: int = 15  # H + 1 steps per window (0.75 s at 20 Hz)
    stride: int = 1  # steps between the ends of consecutive windows
    latency: float = 0.0  # labels are shifted back in time by this much [s] (beyond the next-step label)
    val_fraction: float = 0.2  # fraction of EPISODES held out for validation
    seed: int = 0  # seed of the episode split
    min_val_episodes: int = 5  # fewer validation episodes than this -> a warning (the accuracy is not worth much)

    def __post_init__(self):
        _positive("DatasetConfig", "rate", self.rate)
        _positive("DatasetConfig", "window", self.window, integer=True)
        _positive("DatasetConfig", "stride", self.stride, integer=True)
        _positive("DatasetConfig", "latency", self.latency, allow_zero=True)
        _fraction("DatasetConfig", "val_fraction", self.val_fraction)
        _positive("DatasetConfig", "seed", self.seed, integer=True, allow_zero=True)
        _positive("DatasetConfig", "min_val_episodes", self.min_val_episodes, integer=True, allow_zero=True)

    @property
    def latency_steps(self) -> int:
        """The latency in feature steps (rounded)."""
        return int(round(self.latency * self.rate))


@dataclass(frozen=True)
class ModelConfig(_Section):
    """LSTM-DNN architecture (paper: 2 x 100 LSTM, dropout 0.1; 50, 25 ReLU, dropout 0.2; m_k sigmoids)."""

    n_features: int = 12
    hidden: int = 100
    layers: int = 2
    lstm_dropout: float = 0.1
    decoder: Tuple[int, ...] = (50, 25)
    decoder_dropout: float = 0.2
    n_backups: int = 3  # m_k

    def __post_init__(self):
        for name in ("n_features", "hidden", "layers", "n_backups"):
            _positive("ModelConfig", name, getattr(self, name), integer=True)
        _fraction("ModelConfig", "lstm_dropout", self.lstm_dropout)
        _fraction("ModelConfig", "decoder_dropout", self.decoder_dropout)
        object.__setattr__(self, "decoder", tuple(self.decoder))
        for size in self.decoder:
            _positive("ModelConfig", "decoder[i]", size, integer=True)

    def to_dict(self) -> Dict[str, Any]:
        d = asdict(self)
        d["decoder"] = list(self.decoder)
        return d


@dataclass(frozen=True)
class TrainConfig(_Section):
    """Adam with a stepped learning-rate schedule, softmax cross-entropy on the logits."""

    epochs: int = 30
    batch_size: int = 256
    lr: float = 2.0e-3
    lr_step: int = 10  # epochs between learning-rate steps
    lr_gamma: float = 0.5  # learning-rate factor per step
    weight_decay: float = 0.0
    seed: int = 0
    threads: int = 1  # torch.set_num_threads during training (1: robust on a shared 2-core machine)
    patience: int = 6  # stop after this many epochs without a better validation loss (0: run every epoch)
    input_noise: float = 0.0  # std of Gaussian noise added to each normalised training feature (0: none)
    mirror: bool = True  # flip each training window in y (y, theta, ydot, thetadot, w -> -) with probability 1/2
    time_stretch: float = 1.0  # K > 1: half the training windows replayed slowed by k ~ U(1, K) (1: never)

    def __post_init__(self):
        for name in ("epochs", "batch_size", "lr_step", "threads"):
            _positive("TrainConfig", name, getattr(self, name), integer=True)
        _positive("TrainConfig", "patience", self.patience, integer=True, allow_zero=True)
        _positive("TrainConfig", "input_noise", self.input_noise, allow_zero=True)
        if not isinstance(self.mirror, bool):
            raise TypeError(f"TrainConfig.mirror must be true or false; got {self.mirror!r}")
        if not isinstance(self.time_stretch, (int, float)) or isinstance(self.time_stretch, bool) \
                or not math.isfinite(self.time_stretch) or self.time_stretch < 1.0:
            raise ValueError(f"TrainConfig.time_stretch must be a number >= 1 (1: off); got {self.time_stretch!r}")
        _positive("TrainConfig", "lr", self.lr)
        _positive("TrainConfig", "lr_gamma", self.lr_gamma)
        _positive("TrainConfig", "weight_decay", self.weight_decay, allow_zero=True)
        _positive("TrainConfig", "seed", self.seed, integer=True, allow_zero=True)


WARMUPS = ("initial", "least-intervention")  # what the estimator requests until its window is full


@dataclass(frozen=True)
class PredictorConfig(_Section):
    """Run-time switching law kappa(t+1) = argmax R, with optional hysteresis."""

    hysteresis: float = 0.0  # switch only when R_j exceeds R_active by more than this
    hold_steps: int = 1  # ... for this many consecutive feature steps
    initial: int = 0  # kappa(t_0), the backup requested before the buffer is full
    warmup: str = "initial"  # before the buffer is full request "initial" or "least-intervention"
    defer_below: float = 0.0  # request least intervention when the top softmax probability is below this (0: never)

    def __post_init__(self):
        if isinstance(self.defer_below, bool) or not isinstance(self.defer_below, (int, float)) or \
                not 0.0 <= self.defer_below <= 1.0:
            raise ValueError(f"PredictorConfig.defer_below must be in [0, 1]; got {self.defer_below!r}")
        _positive("PredictorConfig", "hysteresis", self.hysteresis, allow_zero=True)
        _positive("PredictorConfig", "hold_steps", self.hold_steps, integer=True)
        _positive("PredictorConfig", "initial", self.initial, integer=True, allow_zero=True)
        if self.warmup not in WARMUPS:
            raise ValueError(f"PredictorConfig.warmup must be one of {WARMUPS}; got {self.warmup!r}")


DEFAULT_KIND_WEIGHTS = (("pass-left", 1), ("pass-right", 1), ("change-mind", 2), ("approach-and-stop", 10),
                        ("reverse-away", 12), ("plan", 3))


@dataclass(frozen=True)
class SimDataConfig(_Section):
    """Synthetic training episodes: the ``base`` family of mbcbf.intention.training.data_families."""

    episodes: int = 420  # number of episodes
    seed: int = 1000  # episode i uses seed + i (geometry and driver noise); mbcbf eval uses 0..
    duration: float = 15.0  # cap on the episode length [s] (episodes also end at the goal)
    kinds: Tuple[Tuple[str, int], ...] = DEFAULT_KIND_WEIGHTS  # (random-scenario kind or "plan", episodes per cycle)
    labels: str = "driver"  # "driver": the intention's backup; "hindsight": mbcbf.sim.labels' hindsight label

    def __post_init__(self):
        _positive("SimDataConfig", "episodes", self.episodes, integer=True)
        _positive("SimDataConfig", "seed", self.seed, integer=True, allow_zero=True)
        _positive("SimDataConfig", "duration", self.duration)
        if self.labels not in ("driver", "hindsight"):
            raise ValueError(f"SimDataConfig.labels must be 'driver' or 'hindsight'; got {self.labels!r}")
        kinds = tuple((str(k), int(w)) for k, w in (self.kinds.items() if isinstance(self.kinds, Mapping)
                                                   else self.kinds))
        if not kinds or any(w < 0 for _, w in kinds) or sum(w for _, w in kinds) == 0:
            raise ValueError(f"SimDataConfig.kinds needs weights >= 0 with a positive sum; got {self.kinds!r}")
        object.__setattr__(self, "kinds", kinds)

    def schedule(self) -> Tuple[str, ...]:
        """One cycle of kinds; episode i is of kind schedule()[i % len]."""
        return tuple(k for k, w in self.kinds for _ in range(w))

    def to_dict(self) -> Dict[str, Any]:
        d = asdict(self)
        d["kinds"] = {k: w for k, w in self.kinds}
        return d


@dataclass(frozen=True)
class FamiliesConfig(_Section):
    """Evaluation by held-out family (mbcbf.intention.training.data_families).

    ``mbcbf intent dataset --source families``."""

    names: str = "held-out"  # "held-out", "all" or a comma-separated list of family names
    episodes: int = 16  # episodes per family
    seed: int = 50000  # episode i of a family uses seed + i (the training data use simdata.seed ..)
    duration: float = 15.0  # cap on a random-scenario episode [s] (plans run their legs)

    def __post_init__(self):
        _positive("FamiliesConfig", "episodes", self.episodes, integer=True)
        _positive("FamiliesConfig", "seed", self.seed, integer=True, allow_zero=True)
        _positive("FamiliesConfig", "duration", self.duration)


MOTIONS = ("forward", "still", "reverse")


@dataclass(frozen=True)
class LabelCheckConfig(_Section):
    """The late-label check of a labelled data set (mbcbf.intention.training.dataset.late_labels)."""

    v_move: float = 0.15  # the driver's |v_des| at or above this is "forward" / "reverse", below it "still" [m/s]
    smooth: float = 0.3  # v_des is averaged over this long (centred) before it is classed [s]
    max_lag: float = 1.0  # a press more than this long after the motion it labels began is "late" [s]
    motion: Tuple[str, ...] = ("forward", "still", "reverse")  # the motion each backup's label means (k_b0, k_b1, k_b2)

    def __post_init__(self):
        _positive("LabelCheckConfig", "v_move", self.v_move)
        _positive("LabelCheckConfig", "smooth", self.smooth, allow_zero=True)
        _positive("LabelCheckConfig", "max_lag", self.max_lag)
        motion = tuple(self.motion)
        if not motion or any(m not in MOTIONS for m in motion):
            raise ValueError(f"LabelCheckConfig.motion must list one of {MOTIONS} per backup; got {self.motion!r}")
        object.__setattr__(self, "motion", motion)


@dataclass(frozen=True)
class IntentConfig:
    """All sections together, as in ``config/intention.yaml``."""

    features: FeatureConfig = FeatureConfig()
    dataset: DatasetConfig = DatasetConfig()
    model: ModelConfig = ModelConfig()
    training: TrainConfig = TrainConfig()
    predictor: PredictorConfig = PredictorConfig()
    simdata: SimDataConfig = SimDataConfig()
    families: FamiliesConfig = FamiliesConfig()
    label_check: LabelCheckConfig = LabelCheckConfig()
    population: PopulationConfig = PopulationConfig()  # the population family's driver styles (issue 22)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], horizon: Optional[float] = None) -> "IntentConfig":
        """The sections of config/intention.yaml; the features' goal_horizon is ``horizon`` (default: the
        filter's, config/default.yaml filter.unblock.horizon).  A ``features.goal_horizon`` key is refused."""
        sections = {f.name: f.type for f in fields(cls)}
        unknown = sorted(set(data) - set(sections))
        if unknown:
            raise ValueError(f"unknown intention config sections {unknown}; known: {sorted(sections)}")
        if "goal_horizon" in (data.get("features") or {}):
            raise moved_goal_horizon("features.goal_horizon of the intention config (config/intention.yaml)")
        kinds = {"features": FeatureConfig, "dataset": DatasetConfig, "model": ModelConfig,
                 "training": TrainConfig, "predictor": PredictorConfig, "simdata": SimDataConfig,
                 "families": FamiliesConfig, "label_check": LabelCheckConfig, "population": PopulationConfig}
        out = {name: kinds[name].from_dict(data[name] or {}) for name in data if name != "features"}
        features = dict(data.get("features") or {})
        features["goal_horizon"] = goal_horizon() if horizon is None else horizon
        return cls(features=FeatureConfig.from_dict(features), **out)

    @classmethod
    def from_yaml(cls, path: str, horizon: Optional[float] = None) -> "IntentConfig":
        doc = load_yaml(path)  # ValueError naming the file when it is not a mapping of sections
        try:
            return cls.from_dict(doc, horizon)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def load_config(path: Optional[str] = None, horizon: Optional[float] = None) -> IntentConfig:
    """config/intention.yaml (or ``path``), with x_g's horizon ``horizon`` (default config/default.yaml's
    filter.unblock.horizon)."""
    return IntentConfig.from_yaml(path or DEFAULT_CONFIG, horizon)
