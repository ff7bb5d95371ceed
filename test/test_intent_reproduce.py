"""The shipped model: its card's numbers, its accuracy on fresh held-out episodes, and its reproduction.

The reproduction regenerates the synthetic data set and retrains for 30 epochs on one thread
(a few minutes on the 2-core CI machine) and must match the shipped model's validation accuracy
within 1 percentage point.
"""
import os
from dataclasses import replace

import pytest

from mbcbf.intention.dataset import make_windows
from mbcbf.intention.model import load_model
from mbcbf.intention.pipeline import fit, load_config, report, sim_windows
from mbcbf.intention.selector import DEFAULT_MODEL
from mbcbf.intention.simdata import sim_episodes
from mbcbf.intention.train import evaluate_model

CARD = os.path.splitext(DEFAULT_MODEL)[0] + ".md"
pytestmark = pytest.mark.skipif(not os.path.isfile(DEFAULT_MODEL), reason="no shipped model")


@pytest.fixture(scope="module")
def shipped():
    return load_model(DEFAULT_MODEL)


def test_card_matches_the_model(shipped):
    meta = shipped.meta
    assert meta["n_train"] >= 19000
    assert meta["val_accuracy"] >= 0.97
    assert meta["epochs"] == 30
    text = open(CARD).read()
    assert f"{meta['val_accuracy'] * 100:.2f} %" in text
    assert str(meta["n_train"]) in text
    assert "mbcbf intent train" in text and "mbcbf intent dataset" in text


def test_accuracy_on_fresh_held_out_episodes(shipped):
    """Episodes with seeds the training never saw (one cycle of every scenario kind)."""
    cfg = load_config()
    simdata = replace(cfg.simdata, seed=90000, episodes=len(cfg.simdata.schedule()))
    ws = make_windows(sim_episodes(simdata, cfg.dataset, shipped.features), shipped.dataset)
    acc, C = evaluate_model(shipped, ws)
    print(report(shipped, ws))
    assert len(ws) > 2000
    assert acc >= 0.97
    assert C.sum(axis=1).min() > 300  # every backup is represented


def test_reproduction_gives_the_same_accuracy(shipped):
    cfg = load_config()
    ws = sim_windows(cfg)
    model, hist, tr, va = fit(ws, cfg)
    assert len(tr) >= 19000
    assert hist.val_acc[-1] == pytest.approx(shipped.meta["val_accuracy"], abs=0.01)
