"""h(x) -> rumble: the pad rumbles harder the nearer the robot is to the safe set's boundary.

strength(h) = 0 for h >= h_warn, then rises linearly from strength_min at h_warn to strength_max at
h <= h_critical.  Once rumbling it keeps going until h >= h_warn + hysteresis; then it sends a single stop.
Updates are rate-limited to ``rate`` Hz, except the stop, which goes out at once.  The strong motor gets the
strength, the weak one ``weak_ratio`` times it.
"""
import math
from dataclasses import dataclass
from typing import Mapping, Optional, Tuple


@dataclass(frozen=True)
class HapticsConfig:
    h_warn: float = 0.5          # [m] start rumbling below this h
    h_critical: float = 0.05     # [m] full strength at or below this h
    strength_min: float = 0.25   # intensity at h_warn, in [0, 1]
    strength_max: float = 1.0    # intensity at h_critical, in [0, 1]
    weak_ratio: float = 0.5      # weak motor intensity / strong motor intensity
    hysteresis: float = 0.05     # [m] stop only once h >= h_warn + hysteresis
    rate: float = 10.0           # [Hz] most feedback messages per second while rumbling
    status_timeout: float = 0.5  # [s] no SafetyStatus for this long: stop

    def __post_init__(self):
        if not self.h_critical < self.h_warn:
            raise ValueError(f"need h_critical < h_warn; got {self.h_critical}, {self.h_warn}")
        for name in ("strength_min", "strength_max", "weak_ratio"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1]; got {getattr(self, name)}")
        if self.strength_min > self.strength_max:
            raise ValueError(f"need strength_min <= strength_max; got {self.strength_min}, {self.strength_max}")
        if self.hysteresis < 0.0 or self.rate <= 0.0 or self.status_timeout <= 0.0:
            raise ValueError(f"need hysteresis >= 0, rate > 0, status_timeout > 0; got {self.hysteresis}, "
                             f"{self.rate}, {self.status_timeout}")

    @classmethod
    def from_params(cls, p: Mapping) -> "HapticsConfig":
        """From the node's params (config/ground.yaml, haptics); an unknown key raises ValueError naming it."""
        unknown = sorted(set(p) - set(cls.__dataclass_fields__))
        if unknown:
            raise ValueError(f"unknown haptics params {unknown}; known: {sorted(cls.__dataclass_fields__)}")
        return cls(**{k: float(p[k]) for k in p})


def strength(cfg: HapticsConfig, h: float) -> float:
    """Rumble intensity in [0, 1] for barrier value h [m] (NaN counts as at the boundary)."""
    if math.isnan(h):
        h = cfg.h_critical
    if h >= cfg.h_warn:
        return 0.0
    closeness = min(1.0, (cfg.h_warn - h) / (cfg.h_warn - cfg.h_critical))
    return cfg.strength_min + (cfg.strength_max - cfg.strength_min) * closeness


class Haptics:
    """``step(t, h)`` -> (strong, weak) to send now, or None to send nothing."""

    def __init__(self, cfg: HapticsConfig):
        self.cfg = cfg
        self.rumbling = False
        self._last_t = -math.inf

    def step(self, t: float, h: Optional[float]) -> Optional[Tuple[float, float]]:
        """t: time [s]; h: the latest h(x), or None when the status is stale (which stops the rumble)."""
        cfg = self.cfg
        release = h is None or (not math.isnan(h) and h >= cfg.h_warn + cfg.hysteresis)
        if self.rumbling and release:
            self.rumbling = False
            return 0.0, 0.0
        s = 0.0 if h is None else strength(cfg, h)
        if self.rumbling or s > 0.0:
            self.rumbling = True
            if t - self._last_t >= 1.0 / cfg.rate:
                self._last_t = t
                s = max(s, cfg.strength_min)  # inside the hysteresis band: keep the gentlest rumble
                return s, cfg.weak_ratio * s
        return None
