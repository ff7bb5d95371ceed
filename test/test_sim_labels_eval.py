"""Hindsight labels, the evaluation table, the plots and the CLI."""
import csv
import json

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.reasons import Fallback
from mbcbf.sim import Episode, LabelConfig, Scenario, World, load_scenario, make_driver, run_episode
from mbcbf.sim.evaluation import markdown_table, run_eval, summarise, write_tables
from mbcbf.sim.labels import choose_label, rollout_costs
from mbcbf.sim.plots import write_report

MISSED = (Fallback.OTHER_BACKUP, Fallback.BACKUP_INPUT, Fallback.RECOVER, Fallback.BEST_FLOW)  # not FALLBACKS


@pytest.fixture(scope="module")
def filt():
    return BackupFilter()


def test_choose_label_rule():
    assert choose_label([0.5, 0.1, 0.3], own_label=0, active=2, tie_tol=0.02) == 1
    assert choose_label([0.0, 0.0, 0.0], own_label=2, active=0, tie_tol=0.02) == 2  # all tie: the intention
    assert choose_label([0.3, 0.0, 0.01], own_label=0, active=2, tie_tol=0.02) == 2  # tie of 1, 2: the active
    assert choose_label([0.3, 0.0, 0.01], own_label=-1, active=0, tie_tol=0.02) == 1


def test_rollout_costs_match_a_hand_rollout(filt):
    """cost_i equals mean |u - u_des| + fallback_cost * missed share of a plain closed loop."""
    from mbcbf import Supervisor

    sc = load_scenario("approach-and-stop")
    cfg = LabelConfig(horizon=1.0)
    start = np.array([2.0, 0.0, 0.0])
    drv = make_driver(sc.driver, seed=1)
    costs = rollout_costs(sc, drv, filt, World(start, sc.dt), 0.0, 1, cfg)
    for i in range(3):
        d, x, sup = make_driver(sc.driver, seed=1), start.copy(), Supervisor(filt, initial=1, unblock=False)
        total, missed = 0.0, 0
        for k in range(50):
            t = k * sc.dt
            res = sup.step(x, d(t, x, sc), sc.obstacles_at(t), i, t=t)
            total += np.linalg.norm(res.u - res.u_des)
            missed += res.backup != i or res.fallback in MISSED
            x = World(x, sc.dt).step(res.u)
        assert costs[i] == pytest.approx(total / 50 + cfg.fallback_cost * missed / 50)
    assert costs[0] > costs[1] + cfg.tie_tol  # heading at the cone, k_b0 has to turn away
    assert costs.shape == (filt.n_backups,) and np.all(np.isinf(costs[3:]))  # k_b3 stop is never a label


def test_hindsight_labels_in_an_episode(filt):
    ep = run_episode(load_scenario("approach-and-stop"), selector="oracle", seed=0, filt=filt, duration=3.0,
                     hindsight=LabelConfig(horizon=1.0, every=0.5))
    assert ep.hindsight.shape == ep.t.shape
    assert set(np.unique(ep.hindsight)) <= {1, 2}  # never k_b0 on the way to a stop at the cone
    far = run_episode(Scenario(start=(0, 0, 0), obstacles=[Obstacle(30.0, 30.0)], goal=(3, 0), duration=1.0,
                               driver={"intention": "back-away"}), filt=filt, hindsight=LabelConfig(every=0.5))
    assert np.all(far.hindsight == 2)  # nothing intervenes: the driver's intention


def test_hindsight_selector_reaches_what_k_b0_cannot(filt):
    sc = load_scenario("approach-and-stop")
    ep = run_episode(sc, selector="hindsight", seed=3, filt=filt, duration=8.0)
    assert ep.reached_goal and ep.min_h >= -1e-3 and ep.selector == "hindsight"
    paper = BackupFilter(FilterConfig(input_weight=(1.0, 1.0)))  # W = I: k_b0 brakes and turns away
    assert not run_episode(sc, selector=0, seed=3, filt=paper, duration=8.0).reached_goal


def test_eval_table_and_figure(filt, tmp_path):
    rows = run_eval(3, [0, "least-intervention"], seed=11, duration=12.0, progress=False)
    assert len(rows) == 6 and all(r["min_h"] >= -1e-3 for r in rows)
    summary = summarise(rows)
    assert [s["selector"] for s in summary] == ["k_b0", "least-intervention"]
    for s in summary:
        sel_rows = [r for r in rows if r["selector"] == s["selector"]]
        assert s["reach_rate"] == pytest.approx(np.mean([r["reached_goal"] for r in sel_rows]))
        assert s["min_h"] == pytest.approx(min(r["min_h"] for r in sel_rows))
    # every selector met the same scenarios
    assert [r["kind"] for r in rows if r["selector"] == "k_b0"] == [r["kind"] for r in rows
                                                                      if r["selector"] == "least-intervention"]
    paths = write_tables(rows, tmp_path)
    with open(paths["csv"]) as fh:
        table = list(csv.DictReader(fh))
    assert [t["selector"] for t in table] == ["k_b0", "least-intervention"]
    assert "| least-intervention | 3 |" in markdown_table(summary)
    assert (tmp_path / "reach.png").stat().st_size > 5000


def test_write_report_from_recorded_arrays(tmp_path):
    n = 100
    t = np.arange(n) * 0.1 + 5.0
    states = np.stack([0.05 * np.arange(n), np.zeros(n), np.zeros(n)], axis=1)
    u = np.tile([0.5, 0.0], (n, 1))
    ep = Episode.from_arrays(t, states, u, u * 1.1, np.repeat([0, 1], n // 2), np.linspace(3, 1, n),
                             obstacles=[Obstacle(7.0, 0.5)], goal=(4.9, 0.0), flow_steps=[0, 60],
                             flows=np.zeros((2, 3, 61, 3)))
    assert ep.reached_goal and ep.time_to_goal == pytest.approx(9.2)  # x = 0.05 k >= 4.9 - 0.3, t rebased to 0
    paths = write_report(ep, tmp_path / "rec")
    m = json.loads(open(paths["metrics"]).read())
    assert m["switches"] == 1 and m["backup_share"] == [0.5, 0.5, 0.0]
    for key in ("trajectory", "safety", "backup"):
        assert open(paths[key], "rb").read(4) == b"\x89PNG"


def test_recorded_run_counts_every_backup_it_used(tmp_path):
    """A ROS run that used k_b3 (stop) gets four backups in its plots and shares (the demo's legend lacked it)."""
    n = 40
    states = np.stack([0.05 * np.arange(n), np.zeros(n), np.zeros(n)], axis=1)
    used = np.repeat([1, 3], n // 2)
    ep = Episode.from_arrays(np.arange(n) * 0.02, states, np.zeros((n, 2)), np.zeros((n, 2)), used, np.ones(n))
    assert ep.n_backups == 4
    m = json.loads(open(write_report(ep, tmp_path)["metrics"]).read())
    assert m["backup_share"] == [0.0, 0.5, 0.0, 0.5]
    flows = np.zeros((1, 5, 61, 3))
    assert Episode.from_arrays(np.arange(n) * 0.02, states, np.zeros((n, 2)), np.zeros((n, 2)), used, np.ones(n),
                               flow_steps=[0], flows=flows).n_backups == 5
    zeros = np.zeros(n, int)
    assert Episode.from_arrays(np.arange(n) * 0.02, states, np.zeros((n, 2)), np.zeros((n, 2)), zeros,
                               np.ones(n)).n_backups == 3  # the paper's three at least


def test_report_of_a_run_without_goal_starting_in_the_buffer(tmp_path):
    n = 20
    states = np.zeros((n, 3))
    ep = Episode.from_arrays(np.arange(n) * 0.02, states, np.zeros((n, 2)), np.zeros((n, 2)), np.zeros(n, int),
                             np.full(n, -0.1), obstacles=[Obstacle(0.5, 0.0)])
    assert not ep.reached_goal and ep.time_to_goal is None and ep.min_h == pytest.approx(-0.1)
    paths = write_report(ep, tmp_path)
    assert json.loads(open(paths["metrics"]).read())["min_h"] == pytest.approx(-0.1)


def test_cli_sim_and_eval(tmp_path, capsys):
    from mbcbf.cli import main

    assert main(["sim", "pass-left", "--selector", "0", "--seed", "1", "--out", str(tmp_path / "s")]) == 0
    m = json.loads((tmp_path / "s" / "metrics.json").read_text())
    assert m["reached_goal"] and m["selector"] == "k_b0" and m["min_h"] >= -1e-3
    assert main(["eval", "--n", "1", "--selectors", "2", "--duration", "5", "--no-progress",
                 "--out", str(tmp_path / "e")]) == 0
    summary = (tmp_path / "e" / "summary.md").read_text()
    outcome = summary.split("## What the driver feels")[0]  # the outcome table; the driver tables follow it
    assert outcome.count("| k_b2 |") == 1 and "## What the driver feels" in summary
    assert "k_b2" in capsys.readouterr().out
