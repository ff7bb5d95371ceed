"""The driver metrics (mbcbf.sim.driver_metrics) against hand-computed cases, the bootstrap against the normal
approximation, and the issue-22 families (mbcbf.sim.choice_families)."""
import math

import numpy as np
import pytest

from mbcbf import Obstacle
from mbcbf.obstacles import Segment
from mbcbf.sim.choice_families import CHOICE_FAMILIES, STOP_FAMILIES, STOP_TOLERANCE
from mbcbf.sim.config import DriverMetricsConfig, load_driver_metrics
from mbcbf.sim.driver_metrics import (
    METRIC_KEYS,
    against_share,
    bootstrap_mean,
    command_jerk,
    driver_markdown,
    driver_path,
    driver_stop_point,
    episode_driver_metrics,
    paired_differences,
    paired_markdown,
    path_length,
    steering_deviation,
    summarise_driver,
)
from mbcbf.sim.drivers import make_driver
from mbcbf.sim.episode import Episode
from mbcbf.sim.families import FAMILIES, MOVING_FAMILIES, family_scenarios


def test_path_length_and_the_drivers_open_loop_path():
    assert path_length([[0, 0], [1, 0], [1, 1], [0, 1]]) == pytest.approx(3.0)
    straight = driver_path([0.0, 0.0, 0.0], np.tile([1.0, 0.0], (10, 1)), 0.1)
    assert straight.shape == (11, 3)
    np.testing.assert_allclose(straight[-1], [1.0, 0.0, 0.0], atol=1e-12)
    # a quarter circle: v = 1 m/s, w = pi/2 rad/s for 1 s -> radius 2/pi, ends at (2/pi, 2/pi) heading pi/2
    arc = driver_path([0.0, 0.0, 0.0], np.tile([1.0, math.pi / 2], (50, 1)), 0.02)
    np.testing.assert_allclose(arc[-1], [2 / math.pi, 2 / math.pi, math.pi / 2], atol=1e-9)
    assert path_length(arc) == pytest.approx(1.0, rel=1e-4)  # chords of an arc: just under its length


def test_steering_deviation_by_hand():
    """The robot drives straight at 1 m/s; the driver asks for (1 m/s, 0.5 rad/s) throughout.  Over a 1 s window
    the driver's own pose is an arc of radius 2 through 0.5 rad: D = x_k + (2 sin 0.5, 2 (1 - cos 0.5)), heading
    0.5; the robot is at x_k + (1, 0), heading 0."""
    dt = 0.02
    n = 200
    states = np.zeros((n, 3))
    states[:, 0] = np.arange(n) * dt
    final = np.array([n * dt, 0.0, 0.0])
    u_des = np.tile([1.0, 0.5], (n, 1))
    lat, head = steering_deviation(states, final, u_des, dt, lookahead=1.0, stride=0.1)
    d = np.array([2 * math.sin(0.5), 2 * (1 - math.cos(0.5))])
    r_minus_d = np.array([1.0, 0.0]) - d
    expected_lat = abs(float(np.dot(r_minus_d, [-math.sin(0.5), math.cos(0.5)])))
    assert lat == pytest.approx(expected_lat, rel=1e-9)
    assert head == pytest.approx(0.5, rel=1e-12)
    # a robot that does what the driver asks deviates by nothing
    poses = driver_path([0.0, 0.0, 0.0], u_des, dt)
    lat0, head0 = steering_deviation(poses[:-1], poses[-1], u_des, dt, 1.0, 0.1)
    assert lat0 == pytest.approx(0.0, abs=1e-12) and head0 == pytest.approx(0.0, abs=1e-12)
    assert steering_deviation(states[:10], states[10], u_des[:10], dt, 1.0, 0.1) == (None, None)  # too short


def test_jerk_and_turning_against_by_hand():
    dt = 0.02
    u = np.zeros((11, 2))
    u[1::2, 0] = 0.1  # v toggles 0 <-> 0.1 m/s each step: |dv| / v_max = 0.1 every step
    assert command_jerk(u, dt, v_max=1.0, w_max=1.5) == pytest.approx(0.1 / dt)
    u[:, 1] = np.arange(11) * 0.15  # and w ramps 0.15 rad/s per step: 0.1 of w_max per step
    assert command_jerk(u, dt, 1.0, 1.5) == pytest.approx(math.sqrt(0.02) / dt)
    assert command_jerk(u[:1], dt, 1.0, 1.5) == 0.0
    w_des = np.array([1.0, 1.0, 0.05, -1.0])
    w = np.array([-1.0, 0.05, -1.0, 1.0])  # against, too small a safe turn, too small a driver's turn, against
    share = against_share(np.c_[np.zeros(4), w], np.c_[np.zeros(4), w_des], w_turn=0.1)
    assert share == pytest.approx(0.5)


def _episode(u, u_des, dt=0.02, goal=None):
    poses = driver_path([0.0, 0.0, 0.0], u, dt)
    return Episode.from_arrays(np.arange(len(u)) * dt, poses[:-1], u, u_des, np.zeros(len(u), dtype=int),
                               np.ones(len(u)), goal=goal)


def test_episode_metrics_by_hand():
    """2 s of straight driving at 0.5 m/s while the driver asks 1 m/s: path ratio 1/2, integrated
    intervention 0.5 m/s x 2 s = 1; no turn, no jerk after the start, no deviation across the path
    (the heading deviation is 0), but the robot ends 0.5 m short of the driver's 1 s windows."""
    n, dt = 100, 0.02
    u = np.tile([0.5, 0.0], (n, 1))
    u_des = np.tile([1.0, 0.0], (n, 1))
    ep = _episode(u, u_des, dt)
    m = episode_driver_metrics(ep)
    assert set(m) == set(METRIC_KEYS) | {"path_ratio"}
    # the poses stop one step short of the final state here (from_arrays takes the last pose as final)
    assert m["path_ratio"] == pytest.approx(0.5 * (n - 1) * dt / (1.0 * n * dt))
    assert m["path_error"] == pytest.approx(1.0 - m["path_ratio"])
    assert m["integrated_intervention"] == pytest.approx(0.5 * n * dt)
    assert m["lateral_deviation"] == pytest.approx(0.0, abs=1e-12)
    assert m["heading_deviation"] == pytest.approx(0.0, abs=1e-12)
    assert m["jerk"] == 0.0 and m["switches"] == 0.0 and m["against_share"] == 0.0
    assert m["stop_error"] is None and m["time_to_goal"] is None
    m = episode_driver_metrics(ep, stop_point=(0.0, 0.0))
    assert m["stop_error"] == pytest.approx(0.5 * (n - 1) * dt)
    # a driver who barely asks to move has no path ratio
    short = episode_driver_metrics(_episode(u * 0.0, u_des * 0.001, dt))
    assert short["path_ratio"] is None and short["path_error"] is None


def test_bootstrap_matches_the_normal_interval_and_is_seeded():
    rng = np.random.default_rng(3)
    x = rng.normal(2.0, 1.0, 400)
    mean, lo, hi = bootstrap_mean(x, 4000, 0.95, np.random.default_rng(0))
    half = 1.96 * x.std(ddof=1) / math.sqrt(len(x))
    assert mean == pytest.approx(x.mean())
    assert (hi - lo) / 2 == pytest.approx(half, rel=0.1)
    assert lo < x.mean() < hi
    assert bootstrap_mean(x, 4000, 0.95, np.random.default_rng(0)) == (mean, lo, hi)
    assert bootstrap_mean([1.5, None, 1.5], 100, 0.95, np.random.default_rng(0)) == (1.5, 1.5, 1.5)
    assert all(math.isnan(v) for v in bootstrap_mean([None], 100, 0.95, np.random.default_rng(0)))


def _rows(diff):
    rng = np.random.default_rng(1)
    rows = []
    for i in range(20):
        base = {k: float(rng.uniform(1, 2)) for k in METRIC_KEYS}
        rows.append(dict(base, family="f", selector="b", index=i))
        noise = 0.01 if i % 2 else -0.01  # the differences' mean is exactly diff; their spread straddles it
        rows.append(dict({k: v + diff + noise for k, v in base.items()}, family="f", selector="a", index=i))
    return rows


def test_paired_differences_and_tables():
    better = paired_differences(_rows(-0.5), "a", "b")
    assert {d["verdict"] for d in better} == {"a better"}
    assert all(d["diff"] == pytest.approx(-0.5, abs=0.01) and d["pairs"] == 20 for d in better)
    assert {d["verdict"] for d in paired_differences(_rows(0.5), "a", "b")} == {"b better"}
    assert {d["verdict"] for d in paired_differences(_rows(0.0), "a", "b")} == {"within interval"}
    text = paired_markdown(better)
    assert "**-0.5" in text and text.count("\n") == 5
    summary = summarise_driver(_rows(0.0))
    assert [r["selector"] for r in summary] == ["b", "a"] and summary[0]["episodes"] == 20
    assert all(summary[0][f"{k}_lo"] <= summary[0][k] <= summary[0][f"{k}_hi"] for k in METRIC_KEYS)
    assert driver_markdown(summary).count("\n") == 4


def test_config_section_is_read():
    assert load_driver_metrics() == DriverMetricsConfig()
    with pytest.raises(ValueError, match="confidence"):
        DriverMetricsConfig(confidence=1.0)


def test_choice_families_registered_seeded_and_stop_goal_is_the_drivers_stop_point():
    assert set(CHOICE_FAMILIES) <= set(FAMILIES)
    assert not set(STOP_FAMILIES) & set(MOVING_FAMILIES)
    for name in CHOICE_FAMILIES:
        a = family_scenarios(name, 6, seed=0)
        assert a[:2] == family_scenarios(name, 2, seed=0) and all(sc.name == name for sc in a)
    for name in STOP_FAMILIES:
        for sc in family_scenarios(name, 6, seed=2):
            assert sc.tolerance == STOP_TOLERANCE and sc.driver["intention"] == "stop-near"
            drv = make_driver(sc.driver)
            np.testing.assert_allclose(drv.stop_point(sc), sc.goal, atol=1e-12)
            o = sc.obstacles[0]
            assert math.hypot(sc.goal[0] - o.x, sc.goal[1] - o.y) == pytest.approx(o.radius + sc.driver["margin"])
    for sc in family_scenarios("back-away-fast", 6):
        assert sc.driver["intention"] == "back-away" and sc.goal[0] < 0 and sc.driver["speed"] == 1.0
        assert sc.obstacles[0].x - sc.obstacles[0].radius <= 0.4 + 1e-9  # the cone is close ahead
    for sc in family_scenarios("stop-then-pass", 6):
        drv = make_driver(sc.driver)
        assert drv.label(0.0) == 1 and drv.label(sc.driver["at"] + 0.01) == 0


def test_driver_stop_point_only_for_a_stop_near_driver():
    sc = family_scenarios("stop-fast", 1)[0]
    ep = _episode(np.tile([0.5, 0.0], (10, 1)), np.tile([0.5, 0.0], (10, 1)))
    object.__setattr__(ep, "scenario", sc)
    p = driver_stop_point(ep, make_driver(sc.driver))
    np.testing.assert_allclose(p, sc.goal, atol=1e-12)
    assert driver_stop_point(ep, make_driver({"intention": "back-away"})) is None
    assert driver_stop_point(ep, lambda t, x, s: (0.0, 0.0)) is None  # no label: no stop point
    other = make_driver({"intention": "stop-near"})
    assert other.stop_point(type(sc)(start=(0, 0, 0), obstacles=[], goal=(1, 0))) is None
    o = Obstacle(3.0, 0.0, radius=0.5)
    np.testing.assert_allclose(other.stop_point(type(sc)(start=(0, 0, 0), obstacles=[o], goal=(1, 0))),
                               [3.0 - 0.5 - other.params.margin, 0.0])
    # Walls are not what a stop-near driver stops at: the stop point is in front of the disc, as it steers
    # (a building scene once crashed here, a Segment has no centre).
    wall = Segment(1.0, -1.0, 1.0, 1.0, margin=0.1)
    np.testing.assert_allclose(other.stop_point(type(sc)(start=(0, 0, 0), obstacles=[wall, o], goal=(1, 0))),
                               [3.0 - 0.5 - other.params.margin, 0.0])
    assert other.stop_point(type(sc)(start=(0, 0, 0), obstacles=[wall], goal=(1, 0))) is None
    fixed = make_driver({"intention": "stop-near", "stop_at": [1.5, -0.5]})  # a scene's own stop point
    np.testing.assert_allclose(fixed.stop_point(type(sc)(start=(0, 0, 0), obstacles=[wall], goal=(1, 0))), [1.5, -0.5])
    with pytest.raises(ValueError, match="stop_at only applies"):
        make_driver({"intention": "go-to-goal", "stop_at": [1.0, 0.0]})
    with pytest.raises(ValueError, match="stop_at"):
        make_driver({"intention": "stop-near", "stop_at": [1.0, float("nan")]})


def test_eval_writes_the_driver_tables(tmp_path):
    """A short closed-loop eval: every row carries the driver metrics; driver.md, driver.csv, driver.png."""
    from mbcbf.sim.evaluation import run_eval, write_tables

    rows = run_eval(1, ["least-intervention", "oracle"], families=["stop-fast"], duration=4.0, progress=False)
    assert all(set(METRIC_KEYS) <= set(r) for r in rows)
    oracle = [r for r in rows if r["selector"] == "oracle"][0]
    assert oracle["request_accuracy"] == 1.0 and oracle["stop_error"] is not None
    paths = write_tables(rows, tmp_path)
    text = (tmp_path / "driver.md").read_text()
    assert "Paired: oracle - least-intervention" in text and "| stop-fast | oracle | 1 |" in text
    assert "## What the driver feels" in (tmp_path / "summary.md").read_text()  # in the eval summary too
    assert (tmp_path / "driver.png").stat().st_size > 0 and paths["driver_csv"].endswith("driver.csv")
    # the episodes.csv reads back to the same driver tables (mbcbf eval --from-episodes)
    from mbcbf.sim.evaluation import read_episodes, write_driver_tables

    again = read_episodes(paths["episodes"])
    assert [(r["family"], r["selector"], r["index"]) for r in again] == \
        [(r["family"], r["selector"], r["index"]) for r in rows]
    for a, b in zip(again, rows):
        for key in METRIC_KEYS:
            assert (a[key] is None) == (b[key] is None) and (a[key] is None or a[key] == pytest.approx(b[key]))
    write_driver_tables(again, tmp_path / "again")
    assert (tmp_path / "again" / "driver.md").read_text() == text
