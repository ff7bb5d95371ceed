"""Run-time intention estimation: a rolling buffer of gamma_t and the switching law.

``Predictor.push(gamma)`` is called once per feature step (mbcbf.intention.runtime computes gamma_t
on the feature-rate grid).  It pushes gamma into a buffer of the last H+1 steps and, once the
buffer is full, evaluates R = LSTM-DNN(Gamma) and applies

    kappa(t+1) = argmax_i R_i                                   (paper, "Intention Estimation")

with optional hysteresis: the choice moves from the current kappa to j only when
R_j - R_kappa > ``hysteresis`` for ``hold_steps`` consecutive feature steps.  It returns kappa,
which the caller hands to ``Supervisor.step(..., request=kappa)``; the supervisor accepts the
switch only when it is safe.  Before the buffer is full kappa is ``initial``.

If no model can be loaded (``ModelLoadError``) the documented fallback is the least-intervention
selector, ``mbcbf.LEAST_INTERVENTION``; callers choose it explicitly and say so.
"""
from typing import Optional

import numpy as np

from .config import PredictorConfig
from .model import IntentModel


class SwitchingLaw:
    """argmax of the rewards with hysteresis margin and hold count."""

    def __init__(self, n_backups: int, config: PredictorConfig = PredictorConfig()):
        if not 0 <= config.initial < n_backups:
            raise ValueError(f"initial backup {config.initial} is out of range for {n_backups} backups")
        self.config = config
        self.n_backups = n_backups
        self.reset()

    def reset(self) -> None:
        self.choice = self.config.initial
        self._candidate, self._count = None, 0

    def update(self, rewards: np.ndarray) -> int:
        """Next kappa from the rewards R, shape (m_k,)."""
        rewards = np.asarray(rewards, dtype=float)
        if rewards.shape != (self.n_backups,) or not np.all(np.isfinite(rewards)):
            raise ValueError(f"rewards must be {self.n_backups} finite numbers; got {rewards}")
        j = int(np.argmax(rewards))
        if j == self.choice or rewards[j] - rewards[self.choice] <= self.config.hysteresis:
            self._candidate, self._count = None, 0
            return self.choice
        self._count = self._count + 1 if j == self._candidate else 1
        self._candidate = j
        if self._count >= self.config.hold_steps:
            self.choice, self._candidate, self._count = j, None, 0
        return self.choice


class Predictor:
    """Rolling buffer of H+1 feature vectors, the model and the switching law."""

    def __init__(self, model: IntentModel, config: PredictorConfig = PredictorConfig()):
        self.model = model
        self.law = SwitchingLaw(model.n_backups, config)
        self.reset()

    def reset(self) -> None:
        W = self.model.window
        self._ring = np.zeros((2 * W, self.model.net_features), dtype=np.float32)  # each step stored twice
        self._zring = np.zeros_like(self._ring)  # the same steps normalised, each once when pushed
        self._i, self._n = 0, 0  # next write position, steps pushed
        self.rewards: Optional[np.ndarray] = None
        self.law.reset()

    @property
    def choice(self) -> int:
        return self.law.choice

    @property
    def buffer(self) -> np.ndarray:
        """The buffered steps, oldest first, shape (min(pushed, H+1), 12)."""
        W = self.model.window
        return self._ring[self._i + W - min(self._n, W):self._i + W]

    def push(self, gamma: np.ndarray) -> int:
        """Add one feature step gamma (12,); update kappa once the buffer holds H+1 steps."""
        W = self.model.window
        i = self._i
        self._ring[i] = self._ring[i + W] = gamma  # ring[i : i + W] is then the window, oldest first
        self._zring[i] = self._zring[i + W] = self.model.normalise(self._ring[i])  # elementwise: as model.rewards
        self._i = i = (i + 1) % W
        self._n += 1
        if self._n >= W:
            self.rewards = self.model.rewards_normalised(self._zring[i:i + W])
            self.law.update(self.rewards)
        return self.law.choice
