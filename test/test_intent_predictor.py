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

    def normalise(self, gamma):  # identity: the windows the Predictor hands over are the raw steps
        return np.asarray(gamma, dtype=np.float32)

    def rewards_normalised(self, window):  # what Predictor.push calls (its buffer is kept normalised)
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


def test_push_gives_the_rewards_of_the_full_torch_network_on_its_buffer():
    """The run-time path (normalised buffer, numpy decoder, subnormals flushed during the LSTM) against
    LstmDnn.forward on the raw buffer; includes an off-distribution step held constant, which saturates
    the LSTM (the subnormal case).  Afterwards the thread computes subnormals again."""
    import torch

    from mbcbf.intention.model import load_model
    from mbcbf.intention.training.selector import DEFAULT_MODEL

    model = load_model(DEFAULT_MODEL)
    p = Predictor(model, PredictorConfig(hysteresis=0.05, hold_steps=2))
    law = SwitchingLaw(model.n_backups, PredictorConfig(hysteresis=0.05, hold_steps=2))
    rng = np.random.default_rng(3)
    spread = np.where(np.isfinite(model.std), model.std, 1.0)  # dead features (std inf) get noise too
    steps = [rng.normal(size=12) * spread + model.mean for _ in range(40)]
    steps += [rng.normal(size=12)] * 30 + [rng.normal(size=12) * spread + model.mean for _ in range(20)]
    n = 0
    for g in steps:
        kappa = p.push(g)
        if p.rewards is None:
            continue
        x = torch.from_numpy(((p.buffer - model.mean) / model.std).astype(np.float32)[None])
        with torch.no_grad():
            ref = torch.sigmoid(model.net(x))[0].numpy()
        np.testing.assert_allclose(p.rewards, ref, rtol=0, atol=1e-6)
        assert kappa == law.update(ref)
        n += 1
    assert n == len(steps) - model.window + 1
    assert np.float32(1e-37) * np.float32(1e-3) > 0  # flush-to-zero is off again
