"""The "learned" selector inside mbcbf.sim's episodes, and its failure modes."""
import numpy as np
import pytest

from mbcbf.intention.model import ModelLoadError
from mbcbf.intention.training.selector import DEFAULT_MODEL, LearnedSelector
from mbcbf.sim import SelectorContext, make_selector, random_scenario, run_episode


class Requests:
    """Wraps a selector and keeps what it requested (the supervisor's own law may change what it runs)."""

    def __init__(self, inner):
        self.inner, self.initial, self.requests = inner, inner.initial, []

    def reset(self):
        self.inner.reset()

    def choose(self, *args):
        self.requests.append(self.inner.choose(*args))
        return self.requests[-1]


def _learned(filt):
    return Requests(make_selector("learned", SelectorContext(filt)))


pytestmark = pytest.mark.skipif(not __import__("os").path.isfile(DEFAULT_MODEL), reason="no shipped model")


def test_learned_requests_the_reversing_backup_when_backing_away(filt):
    sc = random_scenario(np.random.default_rng(7), duration=6.0, kind="reverse-away")
    assert run_episode(sc, selector="learned", seed=7, filt=filt).selector == "learned"
    sel = _learned(filt)
    ep = run_episode(sc, selector=sel, seed=7, filt=filt)
    assert ep.min_h >= -1e-3
    model = sel.inner.estimator.model
    window_steps = int(round(model.window / model.dataset.rate * sc.rate))  # until the buffer is full: initial
    assert np.mean([r == 2 for r in sel.requests[window_steps:]]) > 0.9
    assert ep.reached_goal


def test_learned_goes_forward_when_passing(filt):
    sc = random_scenario(np.random.default_rng(3), duration=15.0, kind="pass-left")
    sel = _learned(filt)
    ep = run_episode(sc, selector=sel, seed=3, filt=filt)
    assert ep.min_h >= -1e-3
    model = sel.inner.estimator.model
    window_steps = int(round(model.window / model.dataset.rate * sc.rate))  # until the buffer is full: the warm-up
    assert np.mean([r == 0 for r in sel.requests[window_steps:]]) > 0.9


def test_warmup_requests_least_intervention_until_the_window_is_full(filt):
    """predictor.warmup: "least-intervention" until the LSTM's window holds H + 1 steps, then kappa;
    "initial": the initial backup until then."""
    from mbcbf import LEAST_INTERVENTION
    from mbcbf.intention import runtime

    assert runtime.LEAST_INTERVENTION == LEAST_INTERVENTION
    sc = random_scenario(np.random.default_rng(7), duration=4.0, kind="reverse-away")
    for warmup, first in (("least-intervention", LEAST_INTERVENTION), ("initial", 0)):
        sel = Requests(make_selector("learned", SelectorContext(filt), predictor={"warmup": warmup, "initial": 0}))
        run_episode(sc, selector=sel, seed=7, filt=filt)
        model = sel.inner.estimator.model
        full = int(round((model.window - 1) / model.dataset.rate * sc.rate))  # the window's last step
        assert set(sel.requests[:full - 5]) == {first}
        assert all(isinstance(r, int) for r in sel.requests[full + 5:])


def test_missing_model_is_a_clear_error_and_the_fallback_is_explicit(filt, tmp_path):
    ctx = SelectorContext(filt)
    with pytest.raises(ModelLoadError, match="not found"):
        make_selector("learned", ctx, model=str(tmp_path / "missing.pt"))
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"\x00garbage")
    with pytest.raises(ModelLoadError, match="corrupt"):
        make_selector("learned", ctx, model=str(bad))
    with pytest.warns(UserWarning, match="least-intervention"):
        sel = make_selector("learned", ctx, model=str(bad), on_error="least-intervention")
    assert sel.choose(0.0, [0, 0, 0], [0, 0], [], None) == "least-intervention"
    assert isinstance(make_selector("learned", ctx), LearnedSelector)


def test_recorder_features_match_the_episode_arrays(filt):
    """The recorded gamma_t is features() of what the run-time selector sees at that control step."""
    from mbcbf.intention.features import features
    from mbcbf.intention.runtime import sim_odometry
    from mbcbf.intention.training.simdata import FeatureRecorder
    from mbcbf.sim.selectors import FixedSelector

    sc = random_scenario(np.random.default_rng(5), duration=3.0, kind="pass-right")
    rec = FeatureRecorder(FixedSelector(1))
    ep = run_episode(sc, selector=rec, seed=5, filt=filt)
    out = rec.episode("x")
    assert len(out.t) == int(3.0 * 20) and np.all(out.label == 1)
    for k_feat in (0, 7, 31):
        k = int(round(out.t[k_feat] * sc.rate))  # the control step of that feature step
        assert ep.t[k] == pytest.approx(out.t[k_feat])
        pose, vel = sim_odometry(ep.states[k], ep.u[k - 1] if k else np.zeros(2))
        expected = features(pose, vel, ep.u_des[k], sc.obstacles_at(ep.t[k]))
        np.testing.assert_allclose(out.gamma[k_feat], expected, atol=1e-12)


def test_hindsight_labels_are_what_the_recorded_run_requested(filt):
    from mbcbf.intention.training.simdata import sim_episode

    sc = random_scenario(np.random.default_rng(11), duration=2.0, kind="reverse-away")
    ep = sim_episode(sc, 11, filt, labels="hindsight")
    assert len(ep.t) == 40 and set(ep.label.tolist()) <= {0, 1, 2}
    with pytest.raises(ValueError, match="labels"):
        sim_episode(sc, 11, filt, labels="psychic")


def test_learned_reaches_as_many_goals_as_the_best_single_backup_and_least_intervention():
    """Issue 4's eval target on mbcbf eval's first seeded scenarios, with the shipped config."""
    from mbcbf.sim.evaluation import run_eval, summarise

    rows = summarise(run_eval(12, [0, 1, 2, "least-intervention", "learned"], seed=0, progress=False))
    by = {r["selector"]: r for r in rows}
    learned = by["learned"]
    best_single = max(by[name]["reach_rate"] for name in ("k_b0", "k_b1", "k_b2"))
    assert learned["reach_rate"] >= best_single
    assert learned["reach_rate"] >= by["least-intervention"]["reach_rate"]
    assert all(r["min_h"] >= -1e-3 for r in rows)


def test_a_model_trained_with_another_goal_horizon_is_refused(filt):
    """x_g's horizon is the filter's filter.unblock.horizon only: a model whose features used another is refused
    (by name and with both values), and on_error="least-intervention" falls back instead."""
    from mbcbf import BackupFilter, FilterConfig

    other = BackupFilter(FilterConfig(unblock={"horizon": 1.5}))
    with pytest.raises(ModelLoadError, match=r"x_g at 1 s.*filter\.unblock\.horizon of config/default\.yaml is 1\.5 s"):
        make_selector("learned", SelectorContext(other))
    with pytest.warns(UserWarning, match="retrain"):
        sel = make_selector("learned", SelectorContext(other), on_error="least-intervention")
    assert sel.choose(0.0, [0, 0, 0], [0, 0], [], None) == "least-intervention"
