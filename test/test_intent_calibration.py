"""Calibration (ECE, reliability) and the deferral threshold rule, on hand-made probabilities with known
answers, and the estimator's deferral to least intervention on a simulated run of the shipped model."""
import os

import numpy as np
import pytest

from mbcbf.intention.calibration import (
    choose_threshold,
    expected_calibration_error,
    probabilities_from_rewards,
    reliability,
    softmax,
    top_probability,
)
from mbcbf.intention.config import PredictorConfig


def _rows(conf: float, n: int, right: int):
    """n windows of confidence conf on backup 0 (the rest split over 1, 2); the first ``right`` labelled 0."""
    p = np.tile([conf, (1 - conf) / 2, (1 - conf) / 2], (n, 1))
    y = np.array([0] * right + [1] * (n - right))
    return p, y


def _join(*parts):
    return np.concatenate([p for p, _ in parts]), np.concatenate([y for _, y in parts])


def test_ece_of_hand_made_probabilities():
    # 4 windows at 0.95 with 3 right (gap 0.20), 2 at 0.55 with 1 right (gap 0.05): ECE = 4/6 0.2 + 2/6 0.05
    p, y = _join(_rows(0.95, 4, 3), _rows(0.55, 2, 1))
    assert expected_calibration_error(p, y) == pytest.approx(4 / 6 * 0.20 + 2 / 6 * 0.05, abs=1e-12)
    table = reliability(p, y)
    assert table.count.tolist() == [0, 0, 0, 0, 0, 2, 0, 0, 0, 4]
    assert table.accuracy[9] == pytest.approx(0.75) and table.confidence[5] == pytest.approx(0.55)


def test_calibrated_probabilities_have_zero_ece_and_bins_are_right_closed():
    p, y = _join(_rows(0.8, 10, 8), _rows(0.6, 5, 3))  # 0.6 falls in (0.5, 0.6]
    assert expected_calibration_error(p, y) == pytest.approx(0.0, abs=1e-12)
    assert reliability(p, y).count[5] == 5
    # one bin: |overall accuracy - mean confidence|
    assert expected_calibration_error(p, y, n_bins=1) == pytest.approx(abs(11 / 15 - (8 + 3) / 15), abs=1e-12)


def test_ece_matches_a_brute_force_loop():
    rng = np.random.default_rng(3)
    p = softmax(rng.normal(size=(500, 3)) * 2)
    y = rng.integers(0, 3, 500)
    conf, ok = p.max(1), p.argmax(1) == y
    ref = 0.0
    for b in range(15):
        lo, hi = b / 15, (b + 1) / 15
        inside = [i for i in range(500) if (lo < conf[i] <= hi) or (b == 0 and conf[i] == 0)]
        if inside:
            ref += len(inside) / 500 * abs(ok[inside].mean() - conf[inside].mean())
    assert expected_calibration_error(p, y, n_bins=15) == pytest.approx(ref, abs=1e-12)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="sum to 1"):
        reliability(np.array([[0.5, 0.6, 0.1]]), np.array([0]))
    with pytest.raises(ValueError, match="labels"):
        reliability(np.array([[0.5, 0.5]]), np.array([2]))
    with pytest.raises(ValueError, match="n_bins"):
        reliability(np.array([[0.5, 0.5]]), np.array([0]), n_bins=0)
    with pytest.raises(ValueError, match="defer_below"):
        PredictorConfig(defer_below=1.5)


def test_probabilities_from_rewards_are_the_softmax_of_the_logits():
    logits = np.array([[2.0, -1.0, 0.5], [-3.0, 4.0, 0.0]])
    rewards = 1.0 / (1.0 + np.exp(-logits))
    np.testing.assert_allclose(probabilities_from_rewards(rewards), softmax(logits), rtol=1e-9)
    assert [top_probability(r) for r in rewards] == pytest.approx(softmax(logits).max(axis=1).tolist(), rel=1e-9)


def test_threshold_rule_picks_the_highest_threshold_whose_deferred_windows_are_mostly_wrong():
    # 2 windows at 0.4 (both wrong), 3 at 0.6 (all right), 15 at 0.9 (all right).
    p, y = _join(_rows(0.4, 2, 0), _rows(0.6, 3, 3), _rows(0.9, 15, 15))
    t = choose_threshold(p, y)
    # t in (0.40, 0.60] defers the two wrong ones (accuracy 0); above 0.60 it defers 5 with 3 right (0.6 > 0.5)
    assert t.threshold == pytest.approx(0.60)
    assert t.deferred == pytest.approx(2 / 20) and t.deferred_accuracy == 0.0 and t.kept_accuracy == 1.0
    # with the 0.6 windows wrong too, deferring up to 0.9 gives up 5 wrong windows: 25 % of them, more than
    # max_deferred (20 %) allows, so 0.60 again; with max_deferred 30 % it is 0.90
    p2, y2 = _join(_rows(0.4, 2, 0), _rows(0.6, 3, 0), _rows(0.9, 15, 15))
    assert choose_threshold(p2, y2).threshold == pytest.approx(0.60)
    t2 = choose_threshold(p2, y2, max_deferred=0.3)
    assert t2.threshold == pytest.approx(0.90) and t2.deferred == pytest.approx(0.25)
    # a model that is right wherever it is unsure: never defer
    p3, y3 = _join(_rows(0.4, 2, 2), _rows(0.9, 10, 9))
    assert choose_threshold(p3, y3).threshold == 0.0


def _defer_run(filt, defer_below):
    from mbcbf.intention.training.selector import DEFAULT_MODEL, LearnedSelector, cached_model
    from mbcbf.sim import random_scenario, run_episode

    sel = LearnedSelector(cached_model(DEFAULT_MODEL), PredictorConfig(defer_below=defer_below))
    est, seen = sel.estimator, []
    inner_choose = sel.choose

    def choose(*args):
        before = est.gamma
        request = inner_choose(*args)
        if est.gamma is not before and est.rewards is not None:
            ref = softmax(est.model.logits(est.predictor.buffer[None]))[0].max()  # the window the model just read
            seen.append((est.confidence, ref, est.kappa, request))
        return request

    sel.choose = choose
    sc = random_scenario(np.random.default_rng(11), duration=8.0, kind="change-mind")
    run_episode(sc, selector=sel, seed=11, filt=filt)
    return seen


@pytest.mark.skipif(not os.path.isfile(os.path.join(os.path.dirname(__file__), "..", "models", "intent-lstm.pt")),
                    reason="no shipped model")
def test_the_estimator_defers_to_least_intervention_below_the_threshold(filt):
    never = _defer_run(filt, 0.0)
    conf = np.array([c for c, _, _, _ in never])
    np.testing.assert_allclose(conf, [r for _, r, _, _ in never], atol=1e-5)  # softmax of the torch logits
    assert all(req == k for _, _, k, req in never)
    mid = float(np.quantile(conf, 0.3))
    some = _defer_run(filt, mid)
    deferred = [req == "least-intervention" for _, _, _, req in some]
    assert deferred == [c < mid for c, _, _, _ in some] and any(deferred) and not all(deferred)
    assert all(req == k for c, _, k, req in some if c >= mid)


def test_validation_episodes_are_regenerated_from_the_metadata(filt):
    from mbcbf.intention.config import DatasetConfig, FeatureConfig, SimDataConfig
    from mbcbf.intention.training.data_families import family_case
    from mbcbf.intention.training.simdata import case_episode, episode_index, validation_episodes

    sim = SimDataConfig(episodes=30, seed=1000)
    meta = {"data_info": {"source": "sim", "simdata": sim.to_dict()},
            "val_episodes": ["base/approach-and-stop-1-s1001", "base/plan-4-s1004"]}
    eps = validation_episodes(meta, DatasetConfig(), FeatureConfig())
    assert [e.name for e in eps] == meta["val_episodes"] and episode_index("base/plan-4-s1004") == 4
    ref = case_episode(family_case("base", 1, 1000, sim.duration, sim.kinds), 1001, filt)
    np.testing.assert_array_equal(eps[0].gamma, ref.gamma)
    np.testing.assert_array_equal(eps[0].label, ref.label)
    with pytest.raises(ValueError, match="is not the model's"):  # episode 1 is of another kind
        validation_episodes({**meta, "val_episodes": ["base/reverse-away-1-s1001"]}, DatasetConfig(), FeatureConfig())
    with pytest.raises(ValueError, match="joined"):
        validation_episodes({**meta, "data_info": {**meta["data_info"], "parts": [{}, {}]}}, DatasetConfig(),
                            FeatureConfig())
    with pytest.raises(ValueError, match="not '<family>"):
        episode_index("robot.bag")
