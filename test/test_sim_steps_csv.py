"""steps.csv (mbcbf.sim.record.write_steps): one row per control step of a run, written by `mbcbf sim` and the demo's
report beside metrics.json -- the values are the episode's own arrays, and the never-block law's reason is the one the
supervisor returned at that step."""
import csv

import numpy as np
import pytest

from mbcbf.reasons import Fallback, Unblock
from mbcbf.sim.plots import write_report
from mbcbf.sim.record import STEP_COLUMNS, Episode, write_steps


def _rows(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == STEP_COLUMNS
    return rows[1:]


@pytest.fixture(scope="module")
def lab_20():
    """The first 7 s of YAML lab 20 of seed 0 with the building profile, the supervisor's results recorded beside
    the episode (least intervention; the never-block law switches, and assists from 4.5 s)."""
    import mbcbf.supervisor as sup_mod
    from mbcbf.config import repo_path
    from mbcbf.sim.config import SIM_YAML, load_buildings, load_sim_yaml
    from mbcbf.sim.episode import run_episode
    from mbcbf.sim.families import family_episode
    from mbcbf.sim.settings import filter_config_of

    overlay = repo_path("config", "scene_building.yaml")
    sim, drivers, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("lab/20", 0, 25.0, load_buildings(SIM_YAML, overlay))
    results, step = [], sup_mod.Supervisor.step

    def recording(self, *args, **kwargs):
        res = step(self, *args, **kwargs)
        results.append(res)
        return res

    mp = pytest.MonkeyPatch()
    mp.setattr(sup_mod.Supervisor, "step", recording)
    try:
        ep = run_episode(scenario, selector="least-intervention", seed=seed, sim=sim, driver_params=drivers,
                         filter_config=filter_config_of(None, overlay), duration=7.0)
    finally:
        mp.undo()
    return ep, results


def test_each_row_is_the_episode_s_step(lab_20, tmp_path):
    ep, results = lab_20
    write_steps(ep, tmp_path / "steps.csv")
    rows = _rows(tmp_path / "steps.csv")
    assert len(rows) == len(ep.t) == len(results) == 350
    col = {name: i for i, name in enumerate(STEP_COLUMNS)}
    num = np.array([[float(r[col[c]]) for c in ("t", "x", "y", "theta", "v", "w", "v_des", "w_des", "h",
                                                  "intervention", "solve_ms")] for r in rows])
    want = np.column_stack([ep.t, ep.states, ep.u, ep.u_des, ep.h, ep.intervention, ep.solve_time * 1e3])
    np.testing.assert_allclose(num, want, atol=1e-4)
    assert [int(r[col["backup"]]) for r in rows] == list(ep.backup)
    assert [int(r[col["requested"]]) for r in rows] == list(ep.requested)
    assert [int(r[col["label"]]) for r in rows] == list(ep.label)
    assert [r[col["fallback"]] for r in rows] == [str(f) for f in ep.fallback]
    assert {r[col["fallback"]] for r in rows} <= {f.value for f in Fallback}
    # the law's reason per step is the supervisor's own, and this stretch has both kinds of acts
    assert [r[col["unblocked"]] for r in rows] == [res.unblocked.value for res in results]
    reasons = [r[col["unblocked"]] for r in rows]
    assert Unblock.SWITCH.value in reasons and Unblock.ASSIST.value in reasons
    assert reasons.count("") > len(rows) // 2  # most steps are the filter's alone


def test_the_report_writes_it_and_a_recorded_run_has_no_reasons(tmp_path):
    n = 20
    states = np.stack([0.05 * np.arange(n), np.zeros(n), np.zeros(n)], axis=1)
    ep = Episode.from_arrays(np.arange(n) * 0.02, states, np.tile([0.5, 0.1], (n, 1)), np.tile([0.6, 0.1], (n, 1)),
                             np.zeros(n, int), np.linspace(1.0, 0.5, n))
    assert ep.unblocked is None  # a ROS run's log does not carry the law's reason
    paths = write_report(ep, tmp_path)
    rows = _rows(paths["steps"])
    assert len(rows) == n
    assert {r[STEP_COLUMNS.index("unblocked")] for r in rows} == {""}
    assert float(rows[-1][STEP_COLUMNS.index("x")]) == pytest.approx(0.95)
