"""Switching law with hysteresis and the rolling buffer (mbcbf.intention.predictor); the grid: test_intent_runtime."""
import numpy as np
import pytest

from mbcbf.intention.config import DatasetConfig, FeatureConfig, PredictorConfig
from mbcbf.intention.predictor import Predictor, SwitchingLaw


class ScriptedRewards:
    """A stand-in model whose rewards are read off the last step's first three features."""

    def __init__(self, window=3, rate=20.0):
        self.dataset = DatasetConfig(window=window, rate=rate)
        self.features = FeatureConfig(frame="inertial")
        self.n_backups, self.window, self.net_features = 3, window, 12
        self.windows = []

    def rewards(self, window):
        self.windows.append(np.array(window))
        return np.asarray(window[-1][:3], dtype=float)


def test_argmax_without_hysteresis():
    law = SwitchingLaw(3)
    assert [law.update(r) for r in ([0.1, 0.9, 0.2], [0.5, 0.4, 0.6], [0.9, 0.0, 0.0])] == [1, 2, 0]


def test_hysteresis_margin_and_hold():
    law = SwitchingLaw(3, PredictorConfig(hysteresis=0.2, hold_steps=2, initial=0))
    seq = [[0.5, 0.6, 0.0],  # margin 0.1 <= 0.2: stay
           [0.2, 0.9, 0.0],  # margin 0.7: first step of the hold
           [0.2, 0.1, 0.95],  # another candidate: the hold restarts
           [0.2, 0.9, 0.0],  # candidate 1 again, first step
           [0.2, 0.9, 0.0],  # second step: switch
           [0.8, 0.9, 0.0]]  # 0 leads by -0.1 only: keep 1
    assert [law.update(r) for r in seq] == [0, 0, 0, 0, 1, 1]
    law.reset()
    assert law.choice == 0
    with pytest.raises(ValueError):
        law.update([0.1, 0.2])
    with pytest.raises(ValueError, match="initial"):
        SwitchingLaw(3, PredictorConfig(initial=3))


def test_buffer_fills_before_the_model_is_asked():
    model = ScriptedRewards(window=3)
    p = Predictor(model, PredictorConfig(initial=2))
    g = lambda r: np.concatenate([r, np.zeros(9)])  # noqa: E731
    assert p.push(g([1, 0, 0])) == 2 and p.rewards is None
    assert p.buffer.shape == (1, 12)
    assert p.push(g([1, 0, 0])) == 2 and not model.windows
    assert p.push(g([0, 1, 0])) == 1
    assert model.windows[-1].shape == (3, 12)
    p.push(g([0, 0, 5]))  # the buffer rolls: the oldest step drops out
    np.testing.assert_array_equal(model.windows[-1][:, :3], [[1, 0, 0], [0, 1, 0], [0, 0, 5]])
    for r in ([0, 0, 6], [0, 0, 7], [0, 0, 8]):  # a whole turn of the ring later, still oldest first
        p.push(g(r))
    np.testing.assert_array_equal(model.windows[-1][:, 2], [6, 7, 8])
    np.testing.assert_array_equal(p.buffer[:, 2], [6, 7, 8])
    assert p.choice == 2
