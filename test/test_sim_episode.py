"""Closed-loop episodes: reproducible, safe, and the obvious scenarios behave."""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, barrier
from mbcbf.plant import unicycle_step
from mbcbf.sim import Scenario, bundled_scenarios, load_scenario, register_selector, run_episode
from mbcbf.sim import selectors as selectors_mod

SELECTORS = (0, 1, 2, "least-intervention", "oracle")


@pytest.fixture(scope="module")
def filt():
    return BackupFilter()


@pytest.fixture(scope="module")
def episodes(filt):
    """Every bundled scenario under every selector, seed 3, at most 16 s (all goals lie within 15 s)."""
    return {(name, sel): run_episode(load_scenario(name), selector=sel, seed=3, filt=filt,
                                     duration=min(load_scenario(name).duration, 16.0))
            for name in bundled_scenarios() for sel in SELECTORS}


def test_min_h_nonnegative_in_every_episode(episodes):
    bad = {k: ep.min_h for k, ep in episodes.items() if not ep.min_h >= -1e-3}
    assert not bad, f"h < -1e-3 in {bad}"


def test_recorded_arrays_are_consistent(episodes):
    ep = episodes[("two-obstacles", "least-intervention")]
    n = len(ep.t)
    assert ep.states.shape == (n, 3) and ep.u.shape == (n, 2) and ep.u_des.shape == (n, 2)
    for arr in (ep.backup, ep.requested, ep.h, ep.intervention, ep.fallback, ep.label, ep.solve_time):
        assert arr.shape == (n,)
    np.testing.assert_allclose(ep.t, np.arange(n) / ep.scenario.rate)
    # the recorded h is the barrier at the recorded state and time
    k = n // 2
    assert ep.h[k] == pytest.approx(barrier(ep.states[k], ep.scenario.obstacles, ep.t[k]))
    # the plant follows the recorded safe input exactly (no noise, no lag)
    np.testing.assert_allclose(unicycle_step(ep.states[k], ep.u[k], ep.scenario.dt)[:2], ep.states[k + 1][:2],
                               atol=1e-12)
    np.testing.assert_allclose(ep.intervention, np.linalg.norm(ep.u - ep.u_des, axis=1), atol=1e-12)
    assert np.all(np.abs(ep.u[:, 0]) <= ep.v_max + 1e-9) and np.all(np.abs(ep.u[:, 1]) <= ep.w_max + 1e-9)
    assert len(ep.flow_steps) and ep.flows.shape[1:] == (ep.n_backups, 61, 3)


def test_same_seed_same_episode_other_seed_other_noise(filt):
    sc = load_scenario("pass-right")
    a, b = (run_episode(sc, selector="least-intervention", seed=7, filt=filt) for _ in range(2))
    c = run_episode(sc, selector="least-intervention", seed=8, filt=filt)
    for key in ("t", "states", "u", "u_des", "backup", "h"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    assert not np.array_equal(a.u_des[:50], c.u_des[:50])


def test_odometry_noise_and_lag_are_seeded(filt):
    from mbcbf.sim import SimConfig

    sim = SimConfig(odom_noise_xy=0.02, odom_noise_theta=0.01, actuation_lag=0.1)
    sc = load_scenario("pass-left")
    a, b = (run_episode(sc, selector=0, seed=2, filt=filt, sim=sim, duration=4.0) for _ in range(2))
    clean = run_episode(sc, selector=0, seed=2, filt=filt, duration=4.0)
    assert np.array_equal(a.states, b.states) and not np.array_equal(a.states, clean.states)


def test_pass_left_reaches_its_goal_with_k_b0(episodes):
    ep = episodes[("pass-left", 0)]
    assert ep.reached_goal and set(np.unique(ep.backup)) == {0} and ep.n_fallbacks == 0
    assert np.all(ep.states[np.abs(ep.states[:, 0] - 4.0) < 0.3, 1] > 0.0)  # it passed on the left
    assert np.hypot(*(ep.final_state[:2] - ep.scenario.goal)) <= ep.scenario.tolerance
    assert ep.time_to_goal == pytest.approx(len(ep.t) * ep.scenario.dt)


def test_pass_right_passes_on_the_right(episodes):
    ep = episodes[("pass-right", 0)]
    assert ep.reached_goal and np.all(ep.states[np.abs(ep.states[:, 0] - 4.0) < 0.3, 1] < 0.0)


def test_approach_and_stop_needs_the_straight_backup(episodes):
    assert episodes[("approach-and-stop", 1)].reached_goal
    assert episodes[("approach-and-stop", "oracle")].reached_goal
    # With the paper's W = I, k_b0 brakes and turns the robot away before the stop point (the default
    # W = diag(1, 0.02) steers round instead, so there k_b0 gets there too).
    paper = BackupFilter(FilterConfig(input_weight=(1.0, 1.0)))
    assert not run_episode(load_scenario("approach-and-stop"), selector=0, seed=3, filt=paper,
                           duration=8.0).reached_goal


def test_reverse_away_uses_k_b2_without_fallback(episodes):
    ep = episodes[("reverse-away", 2)]
    assert ep.reached_goal and ep.n_fallbacks == 0 and np.all(ep.u[:, 0] <= 1e-9)
    assert episodes[("reverse-away", 0)].n_fallbacks > 0  # facing the cone close by: outside C_E^0


def test_change_mind_switches_backup_with_the_oracle(episodes):
    # Whether the goal is then reached depends on the seed: heading at the cone after the stop, k_b0's
    # flow sits on its tanh knife edge and the filter can pin w (see the SIM report); not asserted here.
    ep = episodes[("change-mind", "oracle")]
    at = ep.scenario.driver["at"]
    assert set(ep.label[ep.t < at]) == {1} and set(ep.label[ep.t >= at]) == {0}
    assert set(ep.backup[ep.t < at]) == {1} and ep.backup[-1] == 0 and ep.switches >= 1


def test_least_intervention_intervenes_least(episodes):
    """Closed loop, every bundled scenario: least intervention changes the driver's command, on average over the
    run, no more than any fixed backup or the oracle does, and clearly less where one backup does not fit the
    whole run (change-mind: the driver stops, then passes).  Measured at seed 3 (mean |u - u_des|): change-mind
    0.0034 vs 0.0155 for the next best (k_b0), two-obstacles 0.0004 vs 0.0030 (k_b2); the other scenarios tie
    with a fixed backup within 4e-5, which the 1e-4 slack absorbs."""
    means = {}
    for name in bundled_scenarios():
        li = episodes[(name, "least-intervention")]
        assert li.reached_goal, name
        means[name] = {sel: float(episodes[(name, sel)].intervention.mean()) for sel in SELECTORS}
        for sel in (0, 1, 2, "oracle"):
            assert means[name]["least-intervention"] <= means[name][sel] + 1e-4, (name, sel, means[name])
    cm = means["change-mind"]
    assert cm["least-intervention"] < 0.5 * min(cm[0], cm[1], cm[2], cm["oracle"]), cm


def test_moving_obstacle_is_avoided(episodes):
    ep = episodes[("moving-obstacle", "least-intervention")]
    assert ep.reached_goal and ep.min_h >= 0.0


def test_learned_without_estimator_raises_a_clear_error(filt, monkeypatch):
    monkeypatch.setattr(selectors_mod, "_REGISTRY", {})
    with pytest.raises(ValueError, match="needs the intention estimator"):
        run_episode(load_scenario("pass-left"), selector="learned", filt=filt)


def test_registered_and_object_selectors(filt, monkeypatch):
    class Alternate:
        name = "alternate"
        def __init__(self):
            self.calls = 0
        def reset(self):
            self.calls = 0
        def choose(self, t, state, u_des, obstacles, last):
            assert last is None if self.calls == 0 else last.u.shape == (2,)
            self.calls += 1
            return 1 if int(t) % 2 else 2

    monkeypatch.setattr(selectors_mod, "_REGISTRY", {})
    register_selector("learned", lambda ctx, **opt: Alternate())
    sc = load_scenario("pass-left")
    ep = run_episode(sc, selector="learned", seed=0, filt=filt, duration=3.0)
    assert ep.selector == "learned" and set(ep.requested) == {1, 2}
    obj = Alternate()
    ep2 = run_episode(sc, selector=obj, seed=0, filt=filt, duration=3.0)
    assert obj.calls == len(ep2.t) and ep2.selector == "alternate"
    np.testing.assert_array_equal(ep.u, ep2.u)


@pytest.mark.parametrize("bad,match", [(5, "0..3"), ("nope", "unknown selector"), (object(), "selector must be")])
def test_bad_selector(filt, bad, match):
    with pytest.raises(ValueError, match=match):
        run_episode(load_scenario("pass-left"), selector=bad, filt=filt, duration=0.1)


def test_plain_function_driver_and_bad_commands(filt):
    sc = Scenario(start=(0, 0, 0), obstacles=[Obstacle(3.0, 0.0)], goal=(6.0, 0.0), duration=6.0)
    ep = run_episode(sc, driver=lambda t, x, s: (1.0, 0.0), selector="least-intervention", filt=filt)
    assert ep.min_h >= -1e-3 and np.all(ep.label == -1)
    assert ep.intervention.max() > 0.1  # driving straight at the cone is filtered
    with pytest.raises(ValueError, match="finite"):
        run_episode(sc, driver=lambda t, x, s: (float("nan"), 0.0), filt=filt)
    with pytest.raises(ValueError, match="no driver"):
        run_episode(sc, filt=filt)
