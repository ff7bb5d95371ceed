"""The training population of driver styles as data (issue 22): ranges and shares, config/intention.yaml
``population:``.

A ``PopulationConfig`` says from which ranges ``mbcbf.intention.training.styles.sample_style`` draws one
``mbcbf.sim.driver_styles.DriverStyle`` per population episode, and how far every draw must stay from each
held-out style (``exclusion``).  A data set of the population records it (``data_info``), so that a model's
episodes regenerate from the ranges they were drawn from; a data set made before it was recorded was drawn from
``LEGACY`` (the ranges of the model shipped on 2026-12-23).
"""
import math
from dataclasses import asdict, dataclass
from typing import Any, Dict, Tuple

from ..config import FromDict

RANGES = ("pulse_period", "w_pulse", "delay", "speed", "pause_rate", "pause_length", "label_lag", "dwell", "noise")
SHARES = ("p_pulse", "p_pauses", "p_arrival")


@dataclass(frozen=True)
class PopulationConfig(FromDict):
    """Ranges [low, high] drawn uniformly, shares drawn as coin flips (config/intention.yaml ``population:``)."""

    p_pulse: float = 0.3  # share of pulse-steering drivers (the rest steer continuously)
    pulse_period: Tuple[float, float] = (0.3, 0.6)  # [s] one tap cycle
    w_pulse: Tuple[float, float] = (0.8, 1.2)  # [rad/s] the turn rate of a tap
    delay: Tuple[float, float] = (0.1, 0.4)  # [s] reaction time
    speed: Tuple[float, float] = (0.6, 0.9)  # [m/s] habitual speed
    p_pauses: float = 0.4  # share of drivers who let go of the deadman now and then
    pause_rate: Tuple[float, float] = (0.03, 0.1)  # [1/s] their pause rate
    pause_length: Tuple[float, float] = (0.3, 0.8)  # [s] each pause
    label_lag: Tuple[float, float] = (-0.3, 0.3)  # [s] press against the motion (> 0 late, < 0 early)
    p_arrival: float = 0.3  # share of drivers whose plan legs end on arrival
    dwell: Tuple[float, float] = (0.5, 1.5)  # [s] how long they hold still before the next leg
    noise: Tuple[float, float] = (0.5, 1.5)  # factor on the driver's command noise (DriverParams.noise_v, noise_w)
    exclusion: float = 0.0  # a draw closer than this to a held-out style is drawn again (0: never); the distance is
    #                         mbcbf.intention.training.styles.style_distance (range-normalised, Euclidean)

    def __post_init__(self):
        for name in SHARES:
            p = getattr(self, name)
            if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
                raise ValueError(f"PopulationConfig.{name} must be a share in [0, 1]; got {p!r}")
        for name in RANGES:
            pair = getattr(self, name)
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise ValueError(f"PopulationConfig.{name} must be [low, high]; got {pair!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise ValueError(f"PopulationConfig.{name} must be finite [low, high] with low <= high; got {pair!r}")
            if name != "label_lag" and (lo < 0 or (lo == 0 and name not in ("delay", "pause_rate"))):
                raise ValueError(f"PopulationConfig.{name} must be > 0; got {pair!r}")
            object.__setattr__(self, name, (lo, hi))
        if isinstance(self.exclusion, bool) or not isinstance(self.exclusion, (int, float)) or \
                not math.isfinite(self.exclusion) or self.exclusion < 0:
            raise ValueError(f"PopulationConfig.exclusion must be finite and >= 0; got {self.exclusion!r}")

    def to_dict(self) -> Dict[str, Any]:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


LEGACY = PopulationConfig()  # the shipped model's population (2026-12-23), before the ranges were data


def population_of(info: Dict[str, Any]) -> PopulationConfig:
    """The population a data set's part (``data_info`` or one of its ``parts``) was drawn from (LEGACY when it
    predates the record)."""
    data = info.get("population")
    return LEGACY if data is None else PopulationConfig.from_dict(data)
