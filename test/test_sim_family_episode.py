"""`mbcbf sim FAMILY/INDEX` runs the very episode that `mbcbf eval --families FAMILY` ran as row INDEX."""
import csv
import json

import pytest
import yaml

from mbcbf.cli import main
from mbcbf.sim.config import SIM_YAML, load_buildings
from mbcbf.sim.families import family_episode, family_scenarios

OVERLAY = "config/scene_building.yaml"


def test_family_episode_is_the_eval_s_scenario_and_seed():
    buildings = load_buildings(SIM_YAML, OVERLAY)
    cases = (("lab/3", 0, "lab", 3), ("corridor/2", 1, "corridor", 2), ("moving/0", 7, "moving", 0))
    for spec, seed, family, index in cases:
        scenario, episode_seed = family_episode(spec, seed, 25.0, buildings)
        want = family_scenarios(family, index + 1, seed, 25.0, buildings)[index]
        assert episode_seed == seed + index  # run_eval's seed for row `index`
        assert scenario.name == want.name and scenario.goal == want.goal and scenario.start == want.start
        assert scenario.driver == want.driver
        assert [o.to_dict() for o in scenario.obstacles] == [o.to_dict() for o in want.obstacles]
    # another seed is another scenario (the comparison above can tell them apart)
    assert family_episode("lab/3", 1, 25.0, buildings)[0].goal != family_episode("lab/3", 0, 25.0, buildings)[0].goal


def test_family_episode_refuses_what_is_not_one():
    assert family_episode("pass-left") is None
    assert family_episode("lab/x") is None and family_episode("lab/-1") is None and family_episode("lab/1/2") is None
    with pytest.raises(ValueError, match="unknown scenario family 'nosuch'; known: .*corridor"):
        family_episode("nosuch/3")


def test_mbcbf_sim_reproduces_an_eval_row(tmp_path):
    """The reference is `mbcbf eval` itself: the same episode's metrics, to the last digit."""
    common = ["--selector", "least-intervention"]
    ev, sim = tmp_path / "eval", tmp_path / "sim"
    assert main(["eval", "--families", "corridor", "--n", "2", "--seed", "3", "--duration", "6",
                 "--selectors", "least-intervention", "--overlay", OVERLAY, "--no-progress", "--out", str(ev)]) == 0
    rows = list(csv.DictReader(open(ev / "episodes.csv")))
    assert [r["index"] for r in rows] == ["0", "1"]
    assert main(["sim", "corridor/1", "--seed", "3", "--duration", "6", "--overlay", OVERLAY, "--out", str(sim)]
                + common) == 0
    m = json.loads((sim / "metrics.json").read_text())
    row = rows[1]
    assert float(row["min_h"]) == pytest.approx(m["min_h"], abs=1e-12)
    assert float(row["mean_intervention"]) == pytest.approx(m["mean_intervention"], abs=1e-12)
    assert float(row["switches"]) == m["switches"] and float(row["fallbacks"]) == m["fallbacks"]
    assert (row["reached_goal"] == "True") == m["reached_goal"]
    run = yaml.safe_load((sim / "run.yaml").read_text())["run"]
    assert run["family"] == "corridor" and run["index"] == 1 and run["family_seed"] == 3 and run["seed"] == 4
    assert "scenario_file" not in run
    # row 0 is another episode: the check above can fail
    assert float(rows[0]["min_h"]) != pytest.approx(m["min_h"], abs=1e-9)


def test_mbcbf_sim_refuses_an_unknown_family(tmp_path, capsys):
    with pytest.raises(SystemExit) as err:
        main(["sim", "nosuch/3", "--out", str(tmp_path)])
    assert err.value.code == 2
    assert "unknown scenario family 'nosuch'" in capsys.readouterr().err
