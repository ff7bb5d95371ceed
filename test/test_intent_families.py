"""Held-out families (mbcbf.intention.training.data_families), per-family reports and the model card."""
import numpy as np
import pytest

from mbcbf import BackupFilter
from mbcbf.intention.config import DatasetConfig, FeatureConfig, TrainConfig
from mbcbf.intention.features import mirror
from mbcbf.intention.training.data_families import (
    FAMILIES,
    HELD_OUT,
    SCENE_FAMILIES,
    PlanDriver,
    family_case,
    family_names,
    mirror_case,
)
from mbcbf.intention.training.dataset import WindowSet
from mbcbf.intention.training.pipeline import by_family, card_with_section, family_report, model_card, summary
from mbcbf.intention.training.simdata import case_episode
from mbcbf.intention.training.train import train
from mbcbf.sim.config import DriverParams

QUIET = DriverParams(noise_v=0.0, noise_w=0.0)  # no noise: the mirrored run is the mirror image of the run


def test_families_are_named_seeded_and_distinct():
    assert family_names("held-out") == list(HELD_OUT) and "base" not in HELD_OUT
    assert family_names("all") == list(SCENE_FAMILIES) and set(SCENE_FAMILIES) < set(FAMILIES)  # styles: own spec
    with pytest.raises(ValueError, match="unknown"):
        family_names("base,psychic")
    a, b = family_case("big-radius", 3, 7), family_case("big-radius", 3, 7)
    assert a.scenario == b.scenario and a.name.startswith("big-radius/")
    assert all(0.9 <= o.radius <= 1.2 for o in a.scenario.obstacles)
    assert all(0.5 <= o.radius <= 0.8 for i in range(8) for o in family_case("base", i, 7).scenario.obstacles)
    assert family_case("fast", 0, 7).make_driver().params.speed == 1.0
    assert any(o.vy != 0 for o in family_case("moving", 1, 7).scenario.obstacles)
    assert len(family_case("two-obstacles", 1, 7).scenario.obstacles) == 2
    plan = family_case("plans", 1, 7)
    assert isinstance(plan.make_driver(), PlanDriver) and plan.name.startswith("plans/mirrored")


@pytest.mark.parametrize("i", [4, 5])  # approach-and-stop, reverse-away
def test_mirrored_family_episode_is_the_mirror_image(i):
    """A base episode and its mirror (noise-free driver): gamma of the mirror = mirror(gamma), same labels."""
    filt = BackupFilter()
    case = family_case("base", i, 11, duration=3.0, params=QUIET)
    ep = case_episode(case, 11, filt)
    mep = case_episode(mirror_case(case), 11, filt)
    assert mep.name.startswith("mirror/")
    np.testing.assert_array_equal(mep.label, ep.label)
    np.testing.assert_allclose(mep.gamma, mirror(ep.gamma), atol=1e-6)


def _toy_set(names, rng):
    n = 40 * len(names)
    y = rng.integers(0, 3, size=n)
    X = rng.normal(scale=0.3, size=(n, 15, 12)) + (np.array([1.0, 0.0, -1.0])[y][:, None] * np.linspace(0, 3, 15))[
        :, :, None]
    return WindowSet(X.astype(np.float32), y, np.arange(n) // 40, list(names))


def test_family_report_and_card_from_the_real_inputs():
    rng = np.random.default_rng(0)
    names = ["base/a-s1", "fast/b-s1", "plans/c-s1", "mirror/d-s1"]
    ws = _toy_set(names, rng)
    groups = by_family(ws)
    assert list(groups) == ["base", "fast", "plans", "mirror"] and all(len(g) == 40 for g in groups.values())
    tr = _toy_set([f"bag{i}" for i in range(4)], rng)
    tr.info = {"source": "bags", "bags": ["run1.bag", "run2.bag"], "command": "mbcbf intent dataset --source bags"}
    model, hist = train(tr, ws, training=TrainConfig(epochs=2, batch_size=64), dataset=DatasetConfig(),
                        feat=FeatureConfig(), progress=False, meta={"name": "mine.pt", "data": "robot.npz",
                                                                    "data_info": tr.info, "val_data": "val.npz"})
    table, accs = family_report(model, ws)
    assert "| fast | yes |" in table and "| base | no |" in table and "by symmetry" in table
    pooled = ws.subset(np.isin(ws.episode, [1, 2]))  # fast + plans: the never-seen families
    assert accs["held-out (pooled)"] == pytest.approx(np.mean(model.net(
        __import__("torch").from_numpy(model.normalise(pooled.X))).argmax(1).numpy() == pooled.y))
    card = model_card(model, ws, hist, ["mbcbf intent dataset --source bags", "mbcbf intent train --data robot.npz"],
                      curve="out/mine-training.png", val_data="val.npz", calibration="ECE (10 bins): 1.00 %")
    assert "## Calibration on the validation windows\n\nECE (10 bins): 1.00 %" in card
    assert "run1.bag, run2.bag" in card and "Synthetic" not in card
    assert "obstacle point `centre`" in card and "masked" in card
    assert "`mine-training.png`" in card and "separate data set `val.npz`" in card
    assert f"epoch {hist.best_epoch}" in card and "mbcbf intent train --data robot.npz" in card
    card2 = card_with_section(card, "## Accuracy by held-out family", table)
    card3 = card_with_section(card2, "## Accuracy by held-out family", "replaced")
    assert card3.count("## Accuracy by held-out family") == 1 and card3.rstrip().endswith("replaced")
    assert "bags run1.bag, run2.bag" in summary(model)


def test_episode_interval_against_a_hand_made_case():
    from mbcbf.intention.training.pipeline import episode_interval

    # two episodes: 10 windows all right, 30 windows all wrong; resampling episodes gives 0, 0.25 or 1
    correct = np.r_[np.ones(10, bool), np.zeros(30, bool)]
    episode = np.r_[np.zeros(10, int), np.ones(30, int)]
    lo, hi = episode_interval(correct, episode, n_boot=4000)
    assert lo == 0.0 and hi == 1.0  # P(both draws wrong) = P(both right) = 1/4 > 2.5 %
    # many equal episodes: the interval shrinks round the mean and contains it
    correct = np.tile(np.r_[np.ones(9, bool), np.zeros(1, bool)], 50)
    lo, hi = episode_interval(correct, np.repeat(np.arange(50), 10))
    assert lo == hi == pytest.approx(0.9)
    rng = np.random.default_rng(1)
    ok = rng.random(2000) < 0.8
    lo, hi = episode_interval(ok, np.repeat(np.arange(100), 20))
    assert lo < ok.mean() < hi and hi - lo < 0.06
    assert np.isnan(episode_interval(np.zeros(0, bool), np.zeros(0, int))[0])
