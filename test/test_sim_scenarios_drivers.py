"""Scenario files and scripted drivers."""
import numpy as np
import pytest

from mbcbf import Obstacle
from mbcbf.sim import (
    DriverParams,
    Scenario,
    ScriptedDriver,
    bundled_scenarios,
    load_scenario,
    load_sim_yaml,
    make_driver,
    random_scenario,
)
from mbcbf.sim.scenarios import RANDOM_KINDS

QUIET = DriverParams(noise_v=0.0, noise_w=0.0, delay=0.0)


def test_bundled_scenarios_cover_the_issue_and_load():
    names = bundled_scenarios()
    for required in ("pass-left", "pass-right", "approach-and-stop", "reverse-away", "moving-obstacle",
                     "two-obstacles"):
        assert required in names
    for name in names:
        sc = load_scenario(name)
        assert sc.name == name and sc.tolerance > 0 and sc.rate > 0 and sc.driver is not None
        make_driver(sc.driver)  # every bundled driver spec is valid
        assert Scenario.from_dict(sc.to_dict()) == sc
    assert any(o.vx or o.vy for o in load_scenario("moving-obstacle").obstacles)
    assert len(load_scenario("two-obstacles").obstacles) == 2


def test_sim_yaml_matches_the_dataclass_defaults():
    from mbcbf.sim import EvalConfig, LabelConfig, SimConfig

    assert load_sim_yaml() == (SimConfig(), DriverParams(), LabelConfig(), EvalConfig())


@pytest.mark.parametrize("data,match", [
    ({"start": [0, 0, 0], "goal": [1, 0], "goall": 1}, "unknown keys"),
    ({"start": [0, 0], "goal": [1, 0]}, "start must be 3"),
    ({"start": [0, 0, 0]}, "'goal' is missing"),
    ({"start": [0, 0, 0], "goal": [1, 0], "tolerance": 0}, "tolerance"),
    ({"start": [0, 0, 0], "goal": [5, 0], "obstacles": [{"x": 0.2, "y": 0}]}, "inside an obstacle"),
    ({"start": [0, 0, 0], "goal": [5, 0], "obstacles": [{"x": 2, "y": 0, "r": 1}]}, "obstacles\\[0\\]"),
])
def test_bad_scenarios_say_what_is_wrong(data, match):
    with pytest.raises(ValueError, match=match):
        Scenario.from_dict(data)


def test_missing_scenario_lists_the_bundled_ones():
    with pytest.raises(ValueError, match="pass-left"):
        load_scenario("no-such-scenario")


@pytest.mark.parametrize("kind", RANDOM_KINDS)
def test_random_scenarios_are_valid_and_seeded(kind):
    a = random_scenario(np.random.default_rng(5), kind=kind)
    b = random_scenario(np.random.default_rng(5), kind=kind)
    assert a == b and a.driver == b.driver
    make_driver(a.driver)


def test_labels_follow_the_intention():
    assert ScriptedDriver("pass-left").label(3.0) == 0
    assert ScriptedDriver("stop-near").label(3.0) == 1
    assert ScriptedDriver("back-away").label(3.0) == 2
    d = ScriptedDriver("change-mind", first="stop-near", then="pass-right", at=2.0)
    assert [d.label(t) for t in (0.0, 1.99, 2.0, 9.0)] == [1, 1, 0, 0]
    with pytest.raises(ValueError, match="change-mind needs 'at'"):
        ScriptedDriver("change-mind", first="stop-near", then="pass-left")
    with pytest.raises(ValueError, match="unknown intention"):
        ScriptedDriver("dance")


def _straight(goal=(8.0, 0.0), obstacles=()):
    return Scenario(start=(0, 0, 0), obstacles=list(obstacles), goal=goal)


def test_pursuit_steers_toward_the_target_and_stops_there():
    d = ScriptedDriver("go-to-goal", QUIET)
    sc = _straight(goal=(5.0, 5.0))
    v, w = d(0.0, (0.0, 0.0, 0.0), sc)
    assert w == pytest.approx(min(QUIET.k_heading * np.pi / 4, QUIET.w_max))
    assert v == pytest.approx(QUIET.speed * np.cos(np.pi / 4))
    v, w = d(0.02, (5.0, 5.0, 0.3), sc)  # at the goal: stand still
    assert v == pytest.approx(0.0, abs=1e-12)


def test_pass_left_and_right_aim_beside_the_obstacle():
    sc = _straight(obstacles=[Obstacle(4.0, 0.0, radius=0.6)])
    _, w_left = ScriptedDriver("pass-left", QUIET)(0.0, (0.0, 0.0, 0.0), sc)
    _, w_right = ScriptedDriver("pass-right", QUIET)(0.0, (0.0, 0.0, 0.0), sc)
    expected = QUIET.k_heading * np.arctan2(0.6 + QUIET.margin, 4.0)
    assert w_left == pytest.approx(expected) and w_right == pytest.approx(-expected)
    # once abeam of the obstacle the driver heads for the goal
    d = ScriptedDriver("pass-left", QUIET)
    _, w = d(0.0, (4.1, 1.0, 0.0), sc)
    assert w == pytest.approx(QUIET.k_heading * np.arctan2(-1.0, 3.9))


def test_back_away_reverses():
    d = ScriptedDriver("back-away", QUIET)
    v, w = d(0.0, (0.0, 0.0, 0.0), _straight(goal=(-3.0, 0.0)))
    assert v == pytest.approx(-QUIET.speed) and w == pytest.approx(0.0)


def test_reaction_delay_acts_on_old_odometry():
    params = DriverParams(noise_v=0.0, noise_w=0.0, delay=0.2)
    slow, ref = ScriptedDriver("go-to-goal", params), ScriptedDriver("go-to-goal", QUIET)
    sc = _straight(goal=(5.0, 5.0))
    states = [(0.0, 0.0, 0.1 * k) for k in range(30)]
    for k, s in enumerate(states):
        got = slow(0.02 * k, s, sc)
        if k >= 10:
            assert got == pytest.approx(ref(0.02 * k, states[k - 10], sc))


def test_noise_is_seeded_and_human_sized():
    sc = _straight()
    def run(seed):
        d = ScriptedDriver("go-to-goal", DriverParams(delay=0.0), seed=seed)
        return np.array([d(0.02 * k, (0.0, 0.0, 0.0), sc) for k in range(3000)])
    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    base = DriverParams()
    assert np.std(a[:, 0]) == pytest.approx(base.noise_v, rel=0.35)
    assert np.std(a[:, 1]) == pytest.approx(base.noise_w, rel=0.35)
    # Ornstein-Uhlenbeck: a step changes the noise by N(0, 2 (1 - a) sigma^2), a = exp(-dt / tau)
    a_ou = np.exp(-0.02 / base.noise_tau)
    step_std = base.noise_w * np.sqrt(2.0 * (1.0 - a_ou))
    assert np.mean(np.abs(np.diff(a[:, 1]))) == pytest.approx(np.sqrt(2.0 / np.pi) * step_std, rel=0.1)


def test_driver_spec_overrides_params():
    d = make_driver({"intention": "pass-left", "speed": 0.5})
    assert d.params.speed == 0.5 and d.params.margin == DriverParams().margin
    with pytest.raises(ValueError, match="unknown DriverParams keys"):
        make_driver({"intention": "pass-left", "sped": 0.5})
    with pytest.raises(ValueError, match="needs an 'intention'"):
        make_driver({})


@pytest.mark.parametrize("reverse", [False, True])
def test_a_slow_reacting_noisy_driver_holds_still_at_its_goal(reverse):
    """With a 0.4 s reaction delay and twice the noise, the pure pursuit overshoots its goal by a few cm; the
    heading error to a point that close is arbitrary, and without ``arrive`` the driver spun on the spot at
    every goal (what a person at the pad does not do; it made up most of the intention errors there)."""
    from mbcbf.plant import unicycle_step
    from mbcbf.sim.config import DriverParams

    def run(arrive):
        params = DriverParams(delay=0.4, noise_v=0.1, noise_w=0.3, arrive=arrive)
        sc = Scenario(start=(0.0, 0.0, np.pi if reverse else 0.0), obstacles=[], goal=(-2.5 if reverse else 2.5, 0.4),
                      duration=14.0)
        drv = make_driver({"intention": "back-away" if reverse else "go-to-goal"}, params, seed=3)
        x, turned, us = np.array(sc.start, float), 0.0, []
        for k in range(700):  # 14 s at 50 Hz
            u = drv(k * 0.02, x, sc)
            us.append(u)
            x = unicycle_step(x, u, 0.02)
            turned += abs(u[1]) * 0.02 if k >= 400 else 0.0  # after 8 s: long arrived
        return np.hypot(x[0] - sc.goal[0], x[1] - sc.goal[1]), turned, np.array(us[400:])

    dist, turned, late = run(DriverParams().arrive)
    assert dist < 0.15 and turned == 0.0 and np.all(late == 0.0)  # arrived and let go of the stick
    dist0, turned0, _ = run(0.0)
    assert dist0 < 0.15 and turned0 > 1.0  # the old pursuit: at the goal, but turning on the spot
