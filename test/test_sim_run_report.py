"""The demo report's per-leg goal check (mbcbf.sim.run_report.leg_report) on a hand-built run."""
import numpy as np

from mbcbf.sim.run_report import leg_report

LEGS = [{"intention": "go-to-goal", "goal": [2.0, 0.0], "duration": 2.0},
        {"intention": "back-away", "goal": [0.0, 0.0], "duration": 1.0}]


def test_each_leg_is_judged_in_its_own_window_and_the_plan_loops():
    t = np.arange(0.0, 5.5, 0.01) + 100.0  # the run starts at bag time 100 s; the plan at 100.5 s
    x = np.interp(t, [100.0, 100.5, 102.5, 103.5, 105.5], [0.0, 0.0, 2.0, 1.0, 1.5])  # leg 1 stops 1 m short
    states = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    legs = leg_report(t, states, LEGS, t0=100.5, tolerance=0.3)
    assert [leg["leg"] for leg in legs] == [0, 1, 2]
    assert [leg["intention"] for leg in legs] == ["go-to-goal", "back-away", "go-to-goal"]
    assert [leg["start"] for leg in legs] == [0.5, 2.5, 3.5]
    assert legs[0]["reached"] and abs(legs[0]["closest"]) < 0.011
    assert not legs[1]["reached"] and abs(legs[1]["closest"] - 1.0) < 0.011  # (0, 0) is only passed in leg 0
    assert [leg["complete"] for leg in legs] == [True, True, False]
    assert not legs[2]["reached"]


def test_no_legs_no_report():
    t = np.linspace(0.0, 1.0, 11)
    assert leg_report(t, np.zeros((11, 3)), [], 0.0, 0.3) == []


def test_the_report_reads_only_the_run_log_files(tmp_path):
    """mbcbf.sim.run_report.write from mbcbf.ros.run_log's two files (no bag, no ROS): metrics with the legs."""
    import json

    import yaml

    from mbcbf.sim.run_report import ARRAYS, CONFIG, write

    n = 200
    t = 100.0 + np.arange(n) * 0.02
    x = np.minimum(np.arange(n) * 0.02, 2.0)  # reaches leg 0's goal (2, 0) within its 2 s
    states = np.stack([x, np.zeros(n), np.zeros(n)], axis=1)
    u = np.tile([0.5, 0.0], (n, 1))
    np.savez(tmp_path / ARRAYS, t=t, states=states, u=u, u_des=u, backup=np.zeros(n, int), h=3.0 - x,
             requested=np.zeros(n, int), fallback=np.array([""] * n), solve_time=np.full(n, 1e-4),
             label=np.zeros(n, int), label_t0=np.array(100.0), stop_steps=np.array(7))
    config = {"obstacles": [{"x": 3.0, "y": 0.0, "vx": 0.0, "vy": 0.0, "radius": 0.6}], "v_max": 1.0, "w_max": 1.5,
              "params": {"scripted_joy": {"legs": LEGS[:1]}}}
    (tmp_path / CONFIG).write_text(yaml.safe_dump(config))
    paths = write(str(tmp_path))
    metrics = json.loads(open(paths["metrics"]).read())
    assert metrics["stop_steps"] == 7 and metrics["legs"][0]["reached"]
    assert "blocked_rule" in metrics
    assert len(metrics["backup_share"]) == 3  # no backup names in the log: the paper's three at least
    config["backups"] = ["turn_away", "straight_away", "turn_toward_reverse", "stop", "sidestep"]
    (tmp_path / CONFIG).write_text(yaml.safe_dump(config))
    metrics = json.loads(open(write(str(tmp_path))["metrics"]).read())
    assert metrics["backup_share"] == [1.0, 0.0, 0.0, 0.0, 0.0]  # every backup of the filter, used or not


def test_the_run_log_names_the_filters_backups():
    """config.yaml carries the node's backup set (params over config/default.yaml), so the plots show each one."""
    from mbcbf.ros.run_log import effective_config

    building = ["turn_away", "straight_away", "turn_toward_reverse", "stop", "sidestep"]
    assert effective_config({"safety_filter": {"filter": {"backups": building}}})["backups"] == building
    assert effective_config({})["backups"] == ["turn_away", "straight_away", "turn_toward_reverse", "stop"]
