"""`mbcbf eval` / `mbcbf sim` pass the learned selector's predictor settings: --intention-config, --defer-below."""
import dataclasses
import os

import pytest

from mbcbf.cli import build_parser, main
from mbcbf.intention.config import PredictorConfig, load_config
from mbcbf.intention.training.selector import DEFAULT_MODEL, LearnedSelector, learned_factory, predictor_config
from mbcbf.sim import selectors
from mbcbf.sim.learned_flags import learned_options

SHIPPED = load_config().predictor  # config/intention.yaml's predictor section


def _options(*argv):
    return learned_options(build_parser().parse_args(["eval", *argv]))


def _yaml(tmp_path, text, name="intention.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_without_the_flags_the_selector_reads_config_intention_yaml_itself():
    assert "predictor" not in _options()
    assert _options("--model", "m.pt") == {"model": "m.pt"}


def _predictor(*argv):
    """The PredictorConfig the learned selector builds from the command line's options."""
    return predictor_config(_options(*argv)["predictor"])


def test_defer_below_replaces_only_the_threshold_of_the_shipped_predictor():
    assert SHIPPED.defer_below not in (0.0, 0.7)  # else the test below could not tell the flag from the file
    assert _predictor("--defer-below", "0.7") == dataclasses.replace(SHIPPED, defer_below=0.7)
    assert _predictor("--defer-below", "0").defer_below == 0.0  # 0: never defer, not "not given"


def test_intention_config_gives_that_files_predictor_and_defer_below_overrides_it(tmp_path):
    path = _yaml(tmp_path, "predictor:\n  warmup: initial\n  hysteresis: 0.05\n  defer_below: 0.3\n")
    want = PredictorConfig(warmup="initial", hysteresis=0.05, defer_below=0.3)
    assert want != SHIPPED
    assert _predictor("--intention-config", path) == want
    both = _options("--intention-config", path, "--defer-below", "0.65", "--model", "x.pt")
    assert set(both) == {"model", "predictor"} and both["model"] == "x.pt"
    assert predictor_config(both["predictor"]) == dataclasses.replace(want, defer_below=0.65)


@pytest.mark.parametrize("flag, value, message", [
    ("--defer-below", "1.5", r"must be in \[0, 1\]"),
    ("--defer-below", "-0.1", r"must be in \[0, 1\]"),
    ("--defer-below", "nan", r"must be in \[0, 1\]"),
    ("--defer-below", "half", "must be a number"),
    ("--intention-config", "MISSING", "cannot read"),
    ("--intention-config", "predictor:\n  defer_below: 2\n", "PredictorConfig.defer_below"),
    ("--intention-config", "predictor:\n  defer_belo: 0.2\n", "unknown PredictorConfig keys"),
    ("--intention-config", "predictor: [1\n", "not valid YAML"),
    ("--intention-config", "features:\n  frame: robot\n", "no 'predictor' section"),
    ("--intention-config", "predictor:\n  warmup: sometimes\n", "PredictorConfig.warmup"),
])
@pytest.mark.parametrize("command", ["eval", "sim"])
def test_bad_values_are_refused_naming_the_flag(tmp_path, capsys, command, flag, value, message):
    if flag == "--intention-config":
        value = str(tmp_path / "missing.yaml") if value == "MISSING" else _yaml(tmp_path, value)
    argv = [command] + (["pass-left"] if command == "sim" else []) + [flag, value, "--out", str(tmp_path / "o")]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {flag}: " in err
    assert __import__("re").search(message, err), err
    assert not (tmp_path / "o").exists()  # refused before anything ran


class Spy:
    """Stands in for the registered "learned" factory and keeps the selectors it built."""

    def __init__(self):
        self.built = []

    def __call__(self, context, **options):
        sel = learned_factory(context, **options)
        self.built.append(sel)
        return sel


needs_model = pytest.mark.skipif(not os.path.isfile(DEFAULT_MODEL), reason="no shipped model")


@needs_model
@pytest.mark.parametrize("command", ["eval", "sim"])
def test_the_selector_that_runs_has_the_threshold_given(tmp_path, monkeypatch, capsys, command):
    spy = Spy()
    monkeypatch.setitem(selectors._REGISTRY, selectors.LEARNED, spy)  # register_learned keeps it
    path = _yaml(tmp_path, "predictor:\n  warmup: initial\n  defer_below: 0.2\n")
    common = ["--intention-config", path, "--defer-below", "0.8", "--duration", "1", "--out", str(tmp_path / "o")]
    if command == "eval":
        argv = ["eval", "--n", "2", "--selectors", "learned", "--no-progress"] + common
    else:
        argv = ["sim", "pass-left", "--selector", "learned"] + common
    assert main(argv) == 0
    assert len(spy.built) == (2 if command == "eval" else 1)  # one per episode
    for sel in spy.built:
        assert isinstance(sel, LearnedSelector)
        assert sel.estimator.defer_below == 0.8
        assert sel.estimator.warmup_request == sel.initial == 0  # warmup "initial" from the file
    assert "only set the 'learned' selector" not in capsys.readouterr().err


def test_the_flags_without_a_learned_selector_say_so(tmp_path, capsys):
    assert main(["eval", "--n", "1", "--selectors", "least-intervention", "--duration", "1", "--no-progress",
                 "--defer-below", "0.5", "--out", str(tmp_path / "o")]) == 0
    assert "--defer-below only set the 'learned' selector" in capsys.readouterr().err


def test_check_options_refuses_a_bad_predictor_without_loading_a_model(monkeypatch):
    import mbcbf.intention.training.selector as learned

    def no_model(path):
        raise AssertionError("check_options loaded a model")

    monkeypatch.setattr(learned, "cached_model", no_model)
    selectors.check_options("learned", predictor={"defer_below": 0.7}, model="anything.pt")
    with pytest.raises(ValueError, match="defer_below"):
        selectors.check_options("learned", predictor={"defer_below": 2})
    with pytest.raises(ValueError, match="on_error"):
        selectors.check_options("learned", on_error="ignore")
    selectors.check_options("not-registered", predictor={"defer_below": 2})  # make_selector reports that one
