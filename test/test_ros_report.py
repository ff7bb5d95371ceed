"""The demo report's per-leg goal check (mbcbf.ros.report.leg_report) on a hand-built run."""
import numpy as np

from mbcbf.ros.report import leg_report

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
