"""`mbcbf eval` / `mbcbf sim` write run.yaml (mbcbf.sim.run_record): what the run ran with, enough to rerun it
(`mbcbf eval --rerun`)."""
import csv
import dataclasses
import datetime
import hashlib
import os
import shutil
import subprocess
import sys
from importlib import metadata

import pytest

from mbcbf import FilterConfig
from mbcbf.cli import main
from mbcbf.config import REPO_ROOT, load_yaml
from mbcbf.intention.config import load_config
from mbcbf.intention.training.selector import DEFAULT_MODEL, LearnedSelector, learned_factory
from mbcbf.sim import run_record, selectors
from mbcbf.sim.blocked import default_blocked
from mbcbf.sim.config import load_buildings, load_driver_metrics, load_sim_yaml

SHIPPED = load_config().predictor
DEFAULT_YAML = os.path.join(REPO_ROOT, "config", "default.yaml")
needs_model = pytest.mark.skipif(not os.path.isfile(DEFAULT_MODEL), reason="no shipped model")
TOP_KEYS = {"format", "command", "command_line", "argv", "cwd", "date", "git", "versions", "run", "filter",
            "sim_config", "learned", "paths"}


def _eval(tmp_path, monkeypatch, *extra, out="o", selectors_="least-intervention,learned"):
    argv = ["eval", "--n", "1", "--families", "stop-near", "--selectors", selectors_, "--duration", "1",
            "--no-progress", "--out", str(tmp_path / out), *extra]
    monkeypatch.setattr(sys, "argv", ["/somewhere/bin/mbcbf", *argv])
    assert main(argv) == 0
    return load_yaml(tmp_path / out / "run.yaml")


def _sha256(path):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


@needs_model
def test_eval_records_every_setting_as_used(tmp_path, monkeypatch):
    assert SHIPPED.defer_below != 0.65  # else the override could not be told from the file
    doc = _eval(tmp_path, monkeypatch, "--defer-below", "0.65")
    assert set(doc) == TOP_KEYS and doc["command"] == "eval" and doc["format"] == run_record.FORMAT
    assert doc["command_line"].startswith("mbcbf eval --n 1 --families stop-near ")
    assert "--defer-below 0.65" in doc["command_line"]
    assert doc["run"] == {"selectors": ["least-intervention", "learned"], "families": ["stop-near"], "n": 1,
                          "seed": load_sim_yaml()[3].seed, "duration": 1.0}
    # the filter: every field, equal to config/default.yaml's as loaded
    used = FilterConfig.from_yaml(DEFAULT_YAML)
    assert set(doc["filter"]) == {f.name for f in dataclasses.fields(FilterConfig)}
    assert FilterConfig.from_dict(doc["filter"]) == used
    # config/sim.yaml's sections, every field
    sim, drv, labels, ev = load_sim_yaml()
    want = {"sim": sim, "driver": drv, "labels": labels, "eval": ev, "blocked": default_blocked(),
            "driver_metrics": load_driver_metrics(), "buildings": load_buildings()}
    assert set(doc["sim_config"]) == set(want)
    for name, value in want.items():
        assert doc["sim_config"][name] == run_record.plain(value), name
        assert set(doc["sim_config"][name]) == {f.name for f in dataclasses.fields(value)}
    # the learned selector: the model and its hash, the predictor with the override
    learned = doc["learned"]
    assert learned["model"] == os.path.realpath(DEFAULT_MODEL)
    assert learned["model_sha256"] == _sha256(DEFAULT_MODEL)
    assert learned["predictor"] == dataclasses.replace(SHIPPED, defer_below=0.65).to_dict()
    assert doc["paths"]["defer_below"] == 0.65
    # provenance
    head = subprocess.run(["git", "-C", REPO_ROOT, "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    assert doc["git"]["commit"] == head.strip() and isinstance(doc["git"]["dirty"], bool)
    for name in ("numpy", "osqp", "torch"):
        assert doc["versions"][name] == metadata.version(name)
    when = datetime.datetime.fromisoformat(doc["date"])
    assert abs((datetime.datetime.now(datetime.timezone.utc) - when).total_seconds()) < 600
    # nothing that was written before is lost
    for name in ("summary.md", "summary.csv", "episodes.csv", "families.png", "driver.md", "driver.csv",
                 "driver.png"):
        assert (tmp_path / "o" / name).is_file(), name


@needs_model
def test_the_files_and_flags_given_show_in_the_record(tmp_path, monkeypatch):
    cfg = load_yaml(DEFAULT_YAML)
    cfg["filter"].update(request_tolerance=0.003, footprint=[[-0.2, 0.3], [0.2, 0.3]])
    cfg["filter"]["unblock"]["backoff"]["speed"] = 0.3
    path = tmp_path / "filter.yaml"
    path.write_text(__import__("yaml").safe_dump(cfg))
    intent = tmp_path / "intention.yaml"
    intent.write_text("predictor:\n  warmup: initial\n  hysteresis: 0.05\n  defer_below: 0.3\n")
    doc = _eval(tmp_path, monkeypatch, "--config", str(path), "--walls-as-discs", "0.2", "--intention-config",
                str(intent), "--defer-below", "0.4", "--seed", "7")
    used = FilterConfig.from_yaml(str(path))
    assert used != FilterConfig.from_yaml(DEFAULT_YAML)
    assert FilterConfig.from_dict(doc["filter"]) == used
    assert doc["filter"]["footprint"] == [[-0.2, 0.3], [0.2, 0.3]]
    assert doc["filter"]["unblock"]["backoff"]["speed"] == 0.3
    # run.yaml's filter section is a filter YAML: --config run.yaml gives the same filter
    assert FilterConfig.from_yaml(str(tmp_path / "o" / "run.yaml")) == used
    assert doc["sim_config"]["sim"]["walls_as_discs"] == 0.2  # merged: the flag over config/sim.yaml
    assert doc["learned"]["predictor"] == {"hysteresis": 0.05, "hold_steps": 1, "initial": 0, "warmup": "initial",
                                           "defer_below": 0.4}
    assert doc["run"]["seed"] == 7
    assert doc["paths"]["intention_config"] == str(intent) and doc["paths"]["config"] == str(path)


def test_without_learned_there_is_no_model_in_the_record(tmp_path, monkeypatch):
    doc = _eval(tmp_path, monkeypatch, selectors_="least-intervention,0")
    assert doc["learned"] is None
    assert doc["run"]["selectors"] == ["least-intervention", 0]


def test_from_episodes_keeps_the_runs_record(tmp_path, monkeypatch):
    doc = _eval(tmp_path, monkeypatch, selectors_="least-intervention")
    before = (tmp_path / "o" / "run.yaml").read_text()
    assert main(["eval", "--from-episodes", str(tmp_path / "o" / "episodes.csv"), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "run.yaml").read_text() == before and doc["command"] == "eval"


def test_sim_records_the_scenario_and_settings(tmp_path, monkeypatch):
    argv = ["sim", "pass-left", "--selector", "least-intervention", "--seed", "3", "--duration", "1",
            "--out", str(tmp_path / "s")]
    monkeypatch.setattr(sys, "argv", ["mbcbf", *argv])
    assert main(argv) == 0
    doc = load_yaml(tmp_path / "s" / "run.yaml")
    assert set(doc) == TOP_KEYS and doc["command"] == "sim"
    scenario = os.path.join(REPO_ROOT, "config", "scenarios", "pass-left.yaml")
    assert doc["run"] == {"scenario": "pass-left", "scenario_file": os.path.realpath(scenario),
                          "scenario_sha256": _sha256(scenario), "selector": "least-intervention", "seed": 3,
                          "duration": 1.0, "hindsight": False}
    assert FilterConfig.from_dict(doc["filter"]) == FilterConfig.from_yaml(DEFAULT_YAML)
    assert doc["learned"] is None and (tmp_path / "s" / "metrics.json").is_file()


def _rows(path):
    with open(path, newline="") as fh:
        return [{k: v for k, v in r.items() if k != "mean_solve_ms"} for r in csv.DictReader(fh)]


class Spy:
    """Stands in for the registered "learned" factory and keeps the selectors it built."""

    def __init__(self):
        self.built = []
        self.describe_options = learned_factory.describe_options

    def __call__(self, context, **options):
        sel = learned_factory(context, **options)
        self.built.append(sel)
        return sel


@needs_model
def test_rerun_from_the_record_alone_gives_the_same_episodes(tmp_path, monkeypatch):
    intent = tmp_path / "intention.yaml"
    intent.write_text("predictor:\n  warmup: initial\n  defer_below: 0.2\n")
    _eval(tmp_path, monkeypatch, "--intention-config", str(intent), "--defer-below", "0.8", "--seed", "5")
    intent.unlink()  # the rerun must not need the files the first run named
    spy = Spy()
    monkeypatch.setitem(selectors._REGISTRY, selectors.LEARNED, spy)
    argv = ["eval", "--rerun", str(tmp_path / "o" / "run.yaml"), "--no-progress", "--out", str(tmp_path / "r")]
    assert main(argv) == 0
    assert _rows(tmp_path / "r" / "episodes.csv") == _rows(tmp_path / "o" / "episodes.csv")
    assert spy.built and all(isinstance(s, LearnedSelector) and s.estimator.defer_below == 0.8 and s.initial == 0
                             for s in spy.built)
    first, again = load_yaml(tmp_path / "o" / "run.yaml"), load_yaml(tmp_path / "r" / "run.yaml")
    for key in ("run", "filter", "sim_config", "learned"):
        assert again[key] == first[key], key


@needs_model
def test_rerun_refuses_a_changed_model_and_other_flags(tmp_path, monkeypatch, capsys):
    model = tmp_path / "model.pt"
    shutil.copy(DEFAULT_MODEL, model)
    _eval(tmp_path, monkeypatch, "--model", str(model))
    record = str(tmp_path / "o" / "run.yaml")
    with pytest.raises(SystemExit) as exc:
        main(["eval", "--rerun", record, "--n", "2", "--out", str(tmp_path / "r")])
    assert exc.value.code == 2 and "cannot be combined with --n" in capsys.readouterr().err
    with open(model, "ab") as fh:
        fh.write(b"\0")
    with pytest.raises(SystemExit) as exc:
        main(["eval", "--rerun", record, "--out", str(tmp_path / "r")])
    assert exc.value.code == 2 and "changed: sha256" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_the_sim_config_s_blocked_rule_is_the_one_the_metrics_use(tmp_path, monkeypatch):
    """--sim-config's blocked section sets the blocked-driver rule (it was always config/sim.yaml's): a rule that
    counts every step with a command as blocked (speed_max above any speed, no label excluded) gives a larger
    share than the shipped rule, and run.yaml records the rule used."""
    sim = load_yaml(os.path.join(REPO_ROOT, "config", "sim.yaml"))
    sim["blocked"].update(v_des_min=0.01, speed_max=50.0, w_des_min=0.01, yaw_rate_max=50.0, exclude_labels=[])
    path = tmp_path / "sim.yaml"
    path.write_text(__import__("yaml").safe_dump(sim))
    shipped = _eval(tmp_path, monkeypatch, out="a", selectors_="least-intervention")
    strict = _eval(tmp_path, monkeypatch, "--sim-config", str(path), out="b", selectors_="least-intervention")
    assert shipped["sim_config"]["blocked"] == run_record.plain(default_blocked())
    assert strict["sim_config"]["blocked"]["speed_max"] == 50.0

    def share(out):
        with open(tmp_path / out / "episodes.csv") as fh:
            return [float(r["blocked_share"]) for r in csv.DictReader(fh)]

    assert share("b")[0] > share("a")[0]


SCENE_BUILDING = os.path.join(REPO_ROOT, "config", "scene_building.yaml")


def test_the_overlay_is_the_building_profile_and_is_recorded(tmp_path, monkeypatch):
    """--overlay config/scene_building.yaml: the filter is config/default.yaml's with the scene's safety_filter.filter
    merged over it key by key (the five backups, terminal stop, the footprint, the law's back-off beside the rest of
    its section), the building families' margin is the scene's static_obstacles.margin, and run.yaml has both."""
    doc = _eval(tmp_path, monkeypatch, "--overlay", SCENE_BUILDING, "--families", "corridor",
                selectors_="least-intervention")
    used = FilterConfig.from_dict(doc["filter"])
    base = FilterConfig.from_yaml(DEFAULT_YAML)
    assert used == FilterConfig.from_yaml(DEFAULT_YAML, overlay=SCENE_BUILDING) != base
    scene = load_yaml(SCENE_BUILDING)
    assert doc["filter"]["backups"] == scene["safety_filter"]["filter"]["backups"]
    assert doc["filter"]["terminal"] == "stop" and len(used.footprint.circles) == 3
    assert used.unblock.backoff.speed == 0.3 and used.unblock.backoff.after == base.unblock.backoff.after
    assert used.unblock.hold == base.unblock.hold  # the keys the overlay does not set stay default.yaml's
    assert doc["sim_config"]["buildings"]["margin"] == scene["static_obstacles"]["margin"] == 0.05
    assert doc["paths"]["overlay"] == SCENE_BUILDING
    assert FilterConfig.from_yaml(str(tmp_path / "o" / "run.yaml")) == used  # --config run.yaml: the same filter


def test_a_bad_overlay_is_refused_by_name(tmp_path, capsys):
    (tmp_path / "none.yaml").write_text("obstacle_tracker:\n  tracker: {lost_time: 1.0}\n")
    (tmp_path / "bad.yaml").write_text("safety_filter: 3\n")
    (tmp_path / "key.yaml").write_text("safety_filter:\n  filter: {no_such_key: 1}\n")
    for name, needle in (("none.yaml", "sets neither safety_filter.filter nor static_obstacles.margin"),
                         ("bad.yaml", "'safety_filter' must be a mapping"), ("missing.yaml", "missing.yaml")):
        with pytest.raises(SystemExit) as exc:
            main(["eval", "--overlay", str(tmp_path / name), "--n", "1", "--out", str(tmp_path / "x")])
        assert exc.value.code == 2 and needle in capsys.readouterr().err, name
    with pytest.raises(ValueError, match="no_such_key"):
        FilterConfig.from_yaml(DEFAULT_YAML, overlay=str(tmp_path / "key.yaml"))
    assert not (tmp_path / "x").exists()


def test_rerun_refuses_an_overlay(tmp_path, monkeypatch, capsys):
    _eval(tmp_path, monkeypatch, selectors_="least-intervention")
    with pytest.raises(SystemExit) as exc:
        main(["eval", "--rerun", str(tmp_path / "o" / "run.yaml"), "--overlay", SCENE_BUILDING,
              "--out", str(tmp_path / "r")])
    assert exc.value.code == 2 and "cannot be combined with --overlay" in capsys.readouterr().err
