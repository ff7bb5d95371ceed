"""Windows, label latency, labels from presses and the split by episode (mbcbf.intention.training.dataset)."""
import numpy as np
import pytest

from mbcbf.intention.config import DatasetConfig
from mbcbf.intention.training.dataset import (
    Episode,
    WindowSet,
    labels_from_presses,
    make_windows,
    normalisation,
    shift_labels,
    split_by_episode,
    zoh_indices,
)


def _episode(name, n, labels=None, offset=0.0):
    t = np.arange(n) / 20.0
    gamma = np.tile(np.arange(n, dtype=float)[:, None] + offset, (1, 12))  # row k holds k everywhere
    return Episode(name, t, gamma, np.asarray(labels if labels is not None else np.zeros(n), dtype=np.int64))


def test_shift_labels_back_in_time():
    lab = np.array([0, 0, 0, 1, 1, 2])
    np.testing.assert_array_equal(shift_labels(lab, 0), lab)
    np.testing.assert_array_equal(shift_labels(lab, 2), [0, 1, 1, 2, 2, 2])
    np.testing.assert_array_equal(shift_labels(lab, 10), [2] * 6)
    with pytest.raises(ValueError):
        shift_labels(lab, -1)


def test_window_takes_the_next_shifted_label():
    labels = [0] * 20 + [1] * 10
    ep = _episode("a", 30, labels)
    cfg = DatasetConfig(window=15, latency=0.1, rate=20.0)  # 2 steps
    ws = make_windows([ep], cfg)
    # windows end at e = 14 .. 28; label = label[e + 1 + 2] (held at the end)
    ends = np.arange(14, 29)
    np.testing.assert_array_equal(ws.X[:, -1, 0], ends)
    np.testing.assert_array_equal(ws.X[:, 0, 0], ends - 14)
    expected = np.array(labels)[np.minimum(ends + 3, 29)]
    np.testing.assert_array_equal(ws.y, expected)
    assert ws.y[17 - 14] == 1 and ws.y[16 - 14] == 0  # the switch at step 20 shows up at the window ending at 17


def test_unlabelled_windows_are_dropped_and_stride():
    ep = _episode("a", 40, [-1] * 25 + [2] * 15)
    ws = make_windows([ep], DatasetConfig(latency=0.0, stride=2))
    assert set(ws.y.tolist()) == {2}
    assert np.all(ws.X[:, -1, 0] + 1 >= 25)
    assert np.all(np.diff(ws.X[:, -1, 0]) == 2)


def test_labels_from_presses_are_held():
    t = np.arange(10) * 0.1
    lab = labels_from_presses(t, [0.25, 0.6, 0.35], [1, 2, 0])
    np.testing.assert_array_equal(lab, [-1, -1, -1, 1, 0, 0, 2, 2, 2, 2])
    np.testing.assert_array_equal(labels_from_presses(t[:2], [], [], initial=0), [0, 0])


def test_zoh_indices():
    t = np.array([0.0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.13])
    np.testing.assert_array_equal(zoh_indices(t, 20.0), [0, 2, 5])


def test_split_by_episode_keeps_episodes_whole():
    eps = [_episode(f"e{i}", 30 + i, np.full(30 + i, i % 3), offset=1000 * i) for i in range(10)]
    ws = make_windows(eps, DatasetConfig())
    with pytest.warns(UserWarning, match="only 3 of 10 episodes"):
        tr, va = split_by_episode(ws, 0.3, seed=4)
    assert len(tr) + len(va) == len(ws)
    assert set(tr.episode.tolist()).isdisjoint(va.episode.tolist())
    assert len(set(va.episode.tolist())) == 3
    # every window of a validation episode is in the validation set
    for k in set(va.episode.tolist()):
        assert np.sum(va.episode == k) == np.sum(ws.episode == k)
    tr2, va2 = split_by_episode(ws, 0.3, seed=4, min_val_episodes=3)  # no warning at the threshold
    np.testing.assert_array_equal(va.episode, va2.episode)


@pytest.mark.parametrize("n_eps", [1, 2])
def test_split_never_raises_the_validation_share(n_eps):
    """0.2 of 2 episodes is no episode: a clear error, never a silent 50 % split."""
    eps = [_episode(f"e{i}", 30, np.full(30, i % 3), offset=1000 * i) for i in range(n_eps)]
    with pytest.raises(ValueError, match="too few episodes.*--val-data"):
        split_by_episode(make_windows(eps), 0.2)


def test_normalisation_and_save_load(tmp_path):
    ws = make_windows([_episode("a", 20), _episode("b", 25)], DatasetConfig(latency=0.0))
    mean, std = normalisation(ws.X)
    flat = ws.X.reshape(-1, 12)
    np.testing.assert_allclose(mean, flat.mean(axis=0), rtol=1e-6)
    np.testing.assert_allclose(std, flat.std(axis=0), rtol=1e-6)
    ws.info = {"source": "test", "n": 2}
    ws.save(tmp_path / "w.npz")
    back = WindowSet.load(tmp_path / "w.npz")
    np.testing.assert_array_equal(back.X, ws.X)
    assert back.episodes == ["a", "b"] and back.info == ws.info


def test_label_latency_is_recorded_and_a_mismatch_is_never_silent(tmp_path, capsys):
    """Data sets say which label latency they were made with: training refuses labels made with another
    latency than its config (the model would record a convention its labels do not have); eval says so."""
    from dataclasses import replace

    from mbcbf.cli import main
    from mbcbf.intention.model import save_model
    from mbcbf.intention.training import pipeline
    from mbcbf.intention.training.train import train

    cfg = pipeline.load_config()
    eps = [_episode(f"e{i}", 40, labels=(np.arange(40) >= 20 + i).astype(int)) for i in range(10)]
    lat1 = replace(cfg, dataset=replace(cfg.dataset, rate=20.0, latency=0.1))
    ws = make_windows(eps, lat1.dataset)
    ws.info = {"source": "test", **pipeline._made_with(lat1)}
    assert pipeline.label_latency(ws) == pytest.approx(0.1)
    assert pipeline.check_latency(0.1, ws) is None and "0.1 s" in pipeline.check_latency(0.0, ws)
    old = ws.subset(np.ones(len(ws), bool))
    old.info = {"source": "test"}  # made before the latency was recorded: nothing to compare
    assert pipeline.label_latency(old) is None and pipeline.check_latency(0.0, old) is None
    lat0 = replace(lat1, dataset=replace(lat1.dataset, latency=0.0))
    with pytest.raises(ValueError, match="latency 0.1 s.*says 0 s"):
        pipeline.fit(ws, lat0)
    other = make_windows(eps, lat0.dataset)
    other.info = {"source": "test", **pipeline._made_with(lat0)}
    with pytest.raises(ValueError, match="different latencies"):
        pipeline.label_latency(WindowSet.concat([ws, other]))
    # eval of a latency-0 model on latency-0.1 labels: it runs, and warns
    tr, va = split_by_episode(other, 0.2, min_val_episodes=0)
    model, _ = train(tr, va, training=replace(cfg.training, epochs=1), dataset=lat0.dataset, feat=cfg.features,
                     progress=False)
    save_model(model, str(tmp_path / "m.pt"))
    ws.save(str(tmp_path / "lat1.npz"))
    capsys.readouterr()
    assert main(["intent", "eval", "--model", str(tmp_path / "m.pt"), "--data", str(tmp_path / "lat1.npz")]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "latency 0.1 s" in err and "says 0 s" in err
    other.save(str(tmp_path / "lat0.npz"))
    assert main(["intent", "eval", "--model", str(tmp_path / "m.pt"), "--data", str(tmp_path / "lat0.npz")]) == 0
    assert "latency" not in capsys.readouterr().err

