"""LstmDnn shapes, the model file (round trip, corrupt/missing files) and a small training run."""
import numpy as np
import pytest
import torch

from mbcbf.intention.config import DatasetConfig, FeatureConfig, ModelConfig, TrainConfig
from mbcbf.intention.model import IntentModel, LstmDnn, ModelLoadError, load_model, save_model
from mbcbf.intention.training.dataset import WindowSet
from mbcbf.intention.training.train import confusion_matrix, evaluate_model, train


def _model(seed=0):
    torch.manual_seed(seed)
    return IntentModel(LstmDnn(), np.arange(12.0), np.full(12, 2.0), FeatureConfig(), DatasetConfig(), {"k": 1})


def test_paper_architecture_and_shapes():
    net = LstmDnn(ModelConfig())
    assert net.lstm.num_layers == 2 and net.lstm.hidden_size == 100 and net.lstm.dropout == pytest.approx(0.1)
    linears = [m for m in net.decoder if isinstance(m, torch.nn.Linear)]
    assert [m.out_features for m in linears] == [50, 25, 3]
    drops = [m.p for m in net.decoder if isinstance(m, torch.nn.Dropout)]
    assert drops == [0.2, 0.2]
    assert net(torch.zeros(7, 15, 12)).shape == (7, 3)
    r = _model().rewards(np.zeros((15, 12)))
    assert r.shape == (3,) and np.all((r > 0) & (r < 1))
    with pytest.raises(ValueError, match="shape"):
        _model().rewards(np.zeros((14, 12)))


def test_rewards_are_sigmoid_of_normalised_logits():
    m = _model()
    w = np.random.default_rng(0).normal(size=(15, 12))
    with torch.no_grad():
        logits = m.net.eval()(torch.tensor(((w - np.arange(12.0)) / 2.0)[None], dtype=torch.float32))[0].numpy()
    np.testing.assert_allclose(m.rewards(w), 1 / (1 + np.exp(-logits)), rtol=1e-5)


def test_save_load_round_trip(tmp_path):
    m = _model()
    save_model(m, str(tmp_path / "m.pt"))
    back = load_model(str(tmp_path / "m.pt"))
    w = np.random.default_rng(1).normal(size=(15, 12))
    np.testing.assert_allclose(back.rewards(w), m.rewards(w), rtol=1e-6)
    np.testing.assert_array_equal(back.mean, m.mean)
    assert back.meta == {"k": 1} and back.window == 15


def test_missing_corrupt_and_foreign_files(tmp_path):
    with pytest.raises(ModelLoadError, match="not found"):
        load_model(str(tmp_path / "nope.pt"))
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"this is not a model")
    with pytest.raises(ModelLoadError, match="corrupt"):
        load_model(str(bad))
    good = tmp_path / "good.pt"
    save_model(_model(), str(good))
    cut = tmp_path / "cut.pt"
    cut.write_bytes(good.read_bytes()[:2000])
    with pytest.raises(ModelLoadError, match="corrupt"):
        load_model(str(cut))
    other = tmp_path / "other.pt"
    torch.save({"format": "something-else"}, str(other))
    with pytest.raises(ModelLoadError, match="format"):
        load_model(str(other))
    assert issubclass(ModelLoadError, ValueError)


def _toy(n, rng, episode0=0):
    """Class = sign pattern of feature 0's trend: rising (0), flat (1), falling (2)."""
    y = rng.integers(0, 3, size=n)
    slope = np.array([1.0, 0.0, -1.0])[y]
    X = rng.normal(scale=0.3, size=(n, 15, 12)) + (slope[:, None] * np.linspace(0, 3, 15))[:, :, None]
    return WindowSet(X.astype(np.float32), y, episode0 + np.arange(n) // 20, [f"e{i}" for i in range(10000)])


def test_training_learns_a_separable_toy_problem():
    rng = np.random.default_rng(0)
    tr, va = _toy(600, rng), _toy(200, rng, episode0=1000)
    model, hist = train(tr, va, training=TrainConfig(epochs=4, batch_size=64, lr=3e-3), progress=False)
    assert len(hist.val_acc) == 4 and hist.val_acc[-1] > 0.95
    assert hist.train_loss[-1] < hist.train_loss[0]
    acc, C = evaluate_model(model, va)
    assert acc == pytest.approx(hist.val_acc[hist.best_epoch - 1])
    assert C.sum() == len(va) and np.trace(C) == round(acc * len(va))
    # seeded: a second run gives the same curves
    _, hist2 = train(tr, va, training=TrainConfig(epochs=4, batch_size=64, lr=3e-3), progress=False)
    np.testing.assert_allclose(hist2.val_loss, hist.val_loss, rtol=1e-6)


def test_best_checkpoint_is_kept_and_training_stops_early():
    """Validation labels that contradict training: validation loss grows as training learns, so the kept weights
    are those of the best epoch (their validation loss, recomputed, is the curve's minimum) and training stops
    ``patience`` epochs after it."""
    from mbcbf.intention.training.train import evaluate

    rng = np.random.default_rng(2)
    tr, va = _toy(600, rng), _toy(200, rng, episode0=1000)
    va.y = (va.y + 1) % 3  # the wrong class everywhere
    cfg = TrainConfig(epochs=30, batch_size=64, lr=3e-3, patience=3)
    model, hist = train(tr, va, training=cfg, progress=False)
    assert hist.stopped_early and len(hist.val_loss) == hist.best_epoch + 3 < 30
    assert hist.val_loss[-1] > min(hist.val_loss)
    Xn = torch.from_numpy(model.normalise(va.X))
    loss, acc, _ = evaluate(model.net, Xn, torch.from_numpy(va.y))
    assert loss == pytest.approx(min(hist.val_loss), rel=1e-5)
    assert model.meta["best_epoch"] == hist.best_epoch and model.meta["val_accuracy"] == pytest.approx(acc)


def test_no_validation_windows_warns_and_keeps_the_last_epoch():
    rng = np.random.default_rng(3)
    tr = _toy(200, rng)
    with pytest.warns(UserWarning, match="no validation windows"):
        _, hist = train(tr, tr.subset(np.zeros(len(tr), bool)), training=TrainConfig(epochs=2), progress=False)
    assert hist.best_epoch == 2


def test_confusion_matrix():
    C = confusion_matrix(np.array([0, 0, 1, 2, 2]), np.array([0, 1, 1, 2, 0]), 3)
    np.testing.assert_array_equal(C, [[1, 1, 0], [0, 1, 0], [1, 0, 1]])


def test_dead_features_normalise_to_zero_and_old_files_too(tmp_path):
    """A feature constant in training (z, zdot, side slip of the planar sim) gets std inf: whatever value a real
    robot's odometry gives it, the network sees 0 (its weights never saw anything else).  Files written before
    stored the 1e-3 floor; they load the same way."""
    from mbcbf.intention.training.dataset import normalisation

    X = np.random.default_rng(0).normal(size=(40, 15, 12))
    X[..., [2, 6]] = 0.0
    X[..., 5] = 1e-5 * np.random.default_rng(1).normal(size=(40, 15))
    mean, std = normalisation(X)
    assert np.all(np.isinf(std[[2, 5, 6]])) and np.all(np.isfinite(np.delete(std, [2, 5, 6])))
    old_std = np.where(np.isinf(std), 1e-3, std)  # what the file format held before
    for m in (IntentModel(LstmDnn(), mean, std, FeatureConfig(), DatasetConfig()),
              IntentModel(LstmDnn(), mean, old_std, FeatureConfig(), DatasetConfig())):
        w = X[0].copy()
        shifted = w.copy()
        shifted[:, 2] += 0.3
        shifted[:, 5] += 0.02
        shifted[:, 6] += 0.05
        assert np.all(m.normalise(shifted)[:, [2, 5, 6]] == 0.0)
        np.testing.assert_array_equal(m.rewards(shifted), m.rewards(w))
        w[:, 0] += 0.5  # a live feature still counts
        assert not np.array_equal(m.rewards(w), m.rewards(X[0]))
    save_model(m, str(tmp_path / "m.pt"))
    assert np.all(np.isinf(load_model(str(tmp_path / "m.pt")).std[[2, 5, 6]]))
    assert m.dead.tolist() == [2, 5, 6]
