"""The shipped model: its card's numbers, its accuracy on fresh held-out families, and its reproduction.

In `make test`: one episode of every kind of every part of the training data is simulated again from the model's
metadata and checked against the fingerprint the model keeps of it (mbcbf.intention.training.fingerprint), so a
change anywhere that would change the shipped model's data fails in seconds.

The full reproduction (marked ``reproduce``: `make reproduce`, which .ci/run runs after `make test`) regenerates
the whole training family (config/intention.yaml's simdata) and the driver-style population the metadata lists,
checks every episode's fingerprint, and retrains on one thread (about 10 minutes on the 2-core CI machine): the
first epoch must give the shipped model's first-epoch curves and the result its validation accuracy within 1
percentage point.
"""
import os
from dataclasses import replace

import pytest

from mbcbf.intention.config import FamiliesConfig
from mbcbf.intention.model import load_model
from mbcbf.intention.population import population_of
from mbcbf.intention.training.data_families import HELD_OUT
from mbcbf.intention.training.dataset import WindowSet, make_windows
from mbcbf.intention.training.fingerprint import differences, fingerprints, regenerate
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
    # 0.92: a fifth of the validation episodes are the population's, whose drivers react up to 0.5 s late and press
    # up to 0.6 s early or late (92.62 % for the shipped model; 94.54 % for the one before, on narrower ranges)
    assert meta["n_train"] >= 20000 and meta["val_accuracy"] >= 0.92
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


def first_of_each_kind(names):
    """The lowest-numbered episode of every '<family>/<kind>' in names."""
    first = {}
    for name in names:
        group, i = name.rsplit("-", 2)[0], int(name.rsplit("-", 2)[1])
        if group not in first or i < first[group][0]:
            first[group] = (i, name)
    return sorted(name for _, name in first.values())


def test_first_of_each_kind_is_picked_by_episode_number():
    names = ["base/plan-7-s1007", "base/plan-3-s1003", "population/plan-5-s2005", "base/pass-left-12-s1012"]
    assert first_of_each_kind(names) == ["base/pass-left-12-s1012", "base/plan-3-s1003", "population/plan-5-s2005"]


def test_a_sample_of_the_training_episodes_regenerates_as_trained(shipped):
    """One episode of every kind of every part (base and population), simulated again from the metadata."""
    stored = shipped.meta["episode_fingerprints"]
    assert len(stored) == shipped.meta["train_episodes"] + len(shipped.meta["val_episodes"])
    names = first_of_each_kind(stored)
    assert len(names) >= 12 and {n.split("/")[0] for n in names} == {"base", "population"}
    made = regenerate(shipped, names)
    assert differences({n: stored[n] for n in names}, made) == []


def test_a_changed_episode_is_named_by_the_fingerprint_check():
    stored = {"a": [3, "abc", 1.0, 2.0], "b": [2, "def", 1.0, 1.0], "c": [1, "x", 5.0, 25.0]}
    made = {"a": [3, "abc", 1.0 + 1e-9, 2.0], "b": [2, "def", 1.01, 1.0], "d": [1, "x", 5.0, 25.0]}
    assert differences(stored, made) == ["c: not regenerated", "d: not in the stored fingerprints",
                                         "b: sum 1.01, sum of squares 1.0; stored 1.0, 1.0"]


@pytest.mark.reproduce
def test_reproduction_gives_the_same_accuracy(shipped):
    """The card's commands: the base family (simdata) joined, when the model was trained so, with the driver-style
    population (`mbcbf intent dataset --source families --families population ...`, settings and population ranges
    from its metadata)."""
    cfg = load_config()
    parts = [sim_windows(cfg)]
    for part in shipped.meta["data_info"].get("parts", [])[1:]:
        assert part["source"] == "families" and part["families"] == ["population"]
        fam = FamiliesConfig.from_dict(part["config"])
        parts.append(family_windows(replace(cfg, families=replace(fam, names="population"),
                                            population=population_of(part))))  # the ranges it was drawn from
    ws = WindowSet.concat(parts)
    assert differences(shipped.meta["episode_fingerprints"], fingerprints(ws)) == []
    model, hist, tr, va = fit(ws, cfg)
    assert len(tr) == shipped.meta["n_train"]
    first = shipped.meta["history"]
    assert hist.train_loss[0] == pytest.approx(first["train_loss"][0], rel=1e-4)
    assert hist.val_acc[0] == pytest.approx(first["val_acc"][0], abs=0.002)
    assert model.meta["val_accuracy"] == pytest.approx(shipped.meta["val_accuracy"], abs=0.01)
