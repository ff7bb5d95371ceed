"""Episode fingerprints (mbcbf.intention.training.fingerprint) and what `mbcbf intent train` keeps in a model's
metadata for its reproduction: the per-epoch curves and one fingerprint per training and validation episode."""
import hashlib

import numpy as np

from mbcbf.intention.config import TrainConfig
from mbcbf.intention.training.dataset import WindowSet
from mbcbf.intention.training.fingerprint import differences, fingerprints
from mbcbf.intention.training.train import CURVES, train


def _set(rng, n, names, episode0=0):
    y = rng.integers(0, 3, size=n)
    X = (rng.normal(size=(n, 15, 12)) + y[:, None, None]).astype(np.float32)
    return WindowSet(X, y, episode0 + np.arange(n) // 10, names)


def test_fingerprint_of_an_episode_worked_out_by_hand():
    X = np.zeros((3, 15, 12), np.float32)
    X[0, 0, 0], X[1, 2, 3], X[2, 14, 11] = 1.5, -2.0, 0.25
    ws = WindowSet(X, np.array([2, 0, 1]), np.array([1, 1, 0]), ["first", "second"])
    fp = fingerprints(ws)
    assert fp["first"] == [1, hashlib.sha256(np.array([1], np.int64).tobytes()).hexdigest()[:12], 0.25, 0.0625]
    assert fp["second"] == [2, hashlib.sha256(np.array([2, 0], np.int64).tobytes()).hexdigest()[:12], -0.5, 6.25]


def test_a_relabelled_or_moved_window_changes_the_fingerprint():
    rng = np.random.default_rng(1)
    ws = _set(rng, 40, [f"e{i}" for i in range(4)])
    fp = fingerprints(ws)
    relabel = WindowSet(ws.X, ws.y.copy(), ws.episode, ws.episodes)
    relabel.y[13] = (relabel.y[13] + 1) % 3
    assert differences(fp, fingerprints(relabel)) == [f"e1: 10 windows / labels {fingerprints(relabel)['e1'][1]}, "
                                                      f"stored 10 / {fp['e1'][1]}"]
    moved = WindowSet(ws.X.copy(), ws.y, ws.episode, ws.episodes)
    moved.X[25, 3, 4] += 0.05  # one feature of one window
    assert [line.split(":")[0] for line in differences(fp, fingerprints(moved))] == ["e2"]
    rounded = WindowSet(ws.X.copy(), ws.y, ws.episode, ws.episodes)
    rounded.X[25] = np.nextafter(rounded.X[25], np.float32(np.inf))  # the last bit of a window: another CPU's rounding
    assert differences(fp, fingerprints(rounded)) == []
    assert differences(fp, fingerprints(ws.subset(ws.episode != 3))) == ["e3: not regenerated"]


def test_training_keeps_the_curves_and_every_episodes_fingerprint():
    rng = np.random.default_rng(2)
    names = [f"e{i}" for i in range(12)]
    tr, va = _set(rng, 80, names), _set(rng, 40, names, episode0=8)
    model, hist = train(tr, va, training=TrainConfig(epochs=3, batch_size=32), progress=False)
    meta = model.meta
    assert set(meta["history"]) == set(CURVES)
    for k in CURVES:
        assert meta["history"][k] == list(getattr(hist, k))
    assert meta["episode_fingerprints"] == {**fingerprints(tr), **fingerprints(va)}
    assert sorted(meta["episode_fingerprints"]) == sorted(names)
