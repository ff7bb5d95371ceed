"""The shipped model: its card's numbers, its accuracy on fresh held-out families, and its reproduction.

The reproduction regenerates the training family (config/intention.yaml's simdata) and the driver-style
population the model's metadata lists, and retrains on one thread (about 15 minutes on the 2-core CI machine);
it must match the shipped model's validation accuracy within 1 percentage point.
"""
import os
from dataclasses import replace

import pytest

from mbcbf.intention.config import FamiliesConfig
from mbcbf.intention.model import load_model
from mbcbf.intention.training.data_families import HELD_OUT
from mbcbf.intention.training.dataset import WindowSet, make_windows
from mbcbf.intention.training.pipeline import family_report, family_windows, fit, load_config, sim_windows
from mbcbf.intention.training.selector import DEFAULT_MODEL
from mbcbf.intention.training.simdata import family_episodes

CARD = os.path.splitext(DEFAULT_MODEL)[0] + ".md"
pytestmark = pytest.mark.skipif(not os.path.isfile(DEFAULT_MODEL), reason="no shipped model")


@pytest.fixture(scope="module")
def shipped():
    return load_model(DEFAULT_MODEL)


def test_card_matches_the_model(shipped):
    meta = shipped.meta
    assert meta["n_train"] >= 20000 and meta["val_accuracy"] >= 0.93
    assert meta["data_info"]["source"] == "sim" and shipped.features.frame == "robot"
    text = open(CARD).read()
    assert f"{meta['val_accuracy'] * 100:.2f} %" in text and str(meta["n_train"]) in text
    assert "mbcbf intent train" in text and "mbcbf intent dataset --source sim" in text
    assert "## Accuracy by held-out family" in text and "--source families" in text
    fam = meta["family_accuracy"]  # stored by `mbcbf intent eval --card ... --store`
    assert set(HELD_OUT) <= set(fam)
    assert f"**{fam['held-out (pooled)'] * 100:.2f} %**" in text
    assert text.count("ECE (10 equal-width confidence bins)") >= 2  # held-out families and validation windows
    assert "## Accuracy by held-out driver style" in text and "held-out styles" not in fam  # not stored as families
    assert "intent-lstm-reliability.png" in text and os.path.isfile(CARD.replace(".md", "-reliability.png"))


def test_accuracy_on_fresh_held_out_families(shipped):
    """One fresh episode of every held-out family (seeds the card's evaluation never used)."""
    cfg = load_config()
    names = [f for f in HELD_OUT if f != "plans"]
    eps = family_episodes(names, 2, 90000, shipped.dataset, shipped.features)
    eps += family_episodes(["plans"], 1, 90001, shipped.dataset, shipped.features)  # the shipped plan
    ws = make_windows(eps, shipped.dataset)
    table, accs = family_report(shipped, ws)
    print(table)
    assert cfg.features == shipped.features
    assert len(ws) > 800
    assert accs["held-out (pooled)"] >= 0.9


def test_reproduction_gives_the_same_accuracy(shipped):
    """The card's commands: the base family (simdata) joined, when the model was trained so, with the driver-style
    population (`mbcbf intent dataset --source families --families population ...`, settings from its metadata)."""
    cfg = load_config()
    parts = [sim_windows(cfg)]
    for part in shipped.meta["data_info"].get("parts", [])[1:]:
        assert part["source"] == "families" and part["families"] == ["population"]
        fam = FamiliesConfig.from_dict(part["config"])
        parts.append(family_windows(replace(cfg, families=replace(fam, names="population"))))
    ws = WindowSet.concat(parts)
    model, hist, tr, va = fit(ws, cfg)
    assert len(tr) == shipped.meta["n_train"]
    assert model.meta["val_accuracy"] == pytest.approx(shipped.meta["val_accuracy"], abs=0.01)
