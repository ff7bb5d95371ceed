"""``mbcbf sim`` and ``mbcbf eval``: the simulation's command line (registered in mbcbf.cli.AREAS)."""
import argparse
import json
import sys
from pathlib import Path

from .config import CONFIG_DIR, SIM_YAML

DEFAULT_FILTER_YAML = str(CONFIG_DIR / "default.yaml")


def register_learned() -> bool:
    """The composition root: import the intention estimator, which registers the "learned" selector.

    False (and nothing registered) when the intention package is not there.
    """
    from .selectors import LEARNED_MODULE

    try:
        __import__(LEARNED_MODULE)
    except ModuleNotFoundError as err:
        if err.name is not None and LEARNED_MODULE.startswith(err.name):
            return False
        raise
    return True


def _selector_list(text: str):
    from .selectors import parse_spec

    return [parse_spec(s) for s in text.split(",") if s.strip()]


def _filter_config(path, overlay=None):
    """FilterConfig of the filter YAML ``path`` (None: the defaults), with a node-keyed ``overlay``'s
    safety_filter.filter section over it (``--overlay``: the building profile of config/scene_building.yaml)."""
    from .. import FilterConfig
    from ..config import DEFAULT_FILTER_CONFIG

    if not path and not overlay:
        return FilterConfig()
    return FilterConfig.from_yaml(path or DEFAULT_FILTER_CONFIG, overlay=overlay)


def _overlay(text: str) -> str:
    """``--overlay``: a readable YAML mapping that sets the filter or the building margin (a typo'd file or one
    with neither is refused, so the run does not silently ignore it)."""
    from ..config import OVERLAY_FILTER_KEYS, overlay_section

    try:
        found = overlay_section(text, *OVERLAY_FILTER_KEYS) or overlay_section(text, "static_obstacles").get("margin")
    except (OSError, ValueError) as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    if not found:
        raise argparse.ArgumentTypeError(f"{text}: sets neither safety_filter.filter nor static_obstacles.margin")
    return text


def _with_walls(sim, args):
    """SimConfig with ``--walls-as-discs`` applied (when given)."""
    import dataclasses

    spacing = getattr(args, "walls_as_discs", None)
    return sim if spacing is None else dataclasses.replace(sim, walls_as_discs=spacing)


def cmd_sim(args) -> int:
    from .config import load_blocked, load_buildings, load_driver_metrics, load_sim_yaml
    from .episode import run_episode
    from .plots import write_report
    from .run_record import file_sha256, started
    from .scenarios import scenario_path
    from .selectors import parse_spec

    start = started()
    register_learned()
    _check_predictor(args, _learned_options(args))
    spec = parse_spec(args.selector)
    _predictor_flags_unused(args, [spec])
    sim, drv, labels, ev = load_sim_yaml(args.sim_config)
    sim = _with_walls(sim, args)
    buildings = load_buildings(args.sim_config, args.overlay)
    scenario, seed, source = _sim_scenario(args, ev, buildings)
    filter_config = _filter_config(args.config, args.overlay)
    options = _learned_options(args) if spec == "learned" else None
    ep = run_episode(scenario, selector=spec, seed=seed,
                     filter_config=filter_config, sim=sim, driver_params=drv,
                     hindsight=labels if args.hindsight else None, duration=args.duration,
                     selector_options=options)
    name = scenario.name if source is None else args.scenario.replace("/", "-")
    out = Path(args.out) if args.out else Path("out") / f"sim-{name}-{ep.selector}"
    blocked = load_blocked(args.sim_config)
    paths = write_report(ep, out, blocked_rule=blocked)
    if source is None:
        scenario_file = scenario_path(args.scenario)
        source = {"scenario_file": str(scenario_file.resolve()), "scenario_sha256": file_sha256(scenario_file)}
    run = {"scenario": args.scenario, **source, "selector": spec, "seed": seed,
           "duration": args.duration if args.duration is not None else scenario.duration,
           "hindsight": bool(args.hindsight)}
    paths["run"] = _write_run_yaml(args, out, run, filter_config,
                                   (sim, drv, labels, ev, load_driver_metrics(args.sim_config), buildings, blocked),
                                   [spec], options or {}, start)
    m = ep.metrics(blocked)
    print(json.dumps({k: m[k] for k in ("scenario", "selector", "reached_goal", "time_to_goal", "min_h",
                                        "mean_intervention", "fallbacks", "switches")}))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def _sim_scenario(args, ev, buildings):
    """(scenario, episode seed, run.yaml's source fields or None) of ``mbcbf sim``'s positional argument: a
    scenario YAML or bundled name (seed ``--seed``), or FAMILY/INDEX -- the episode ``mbcbf eval --families FAMILY
    --seed SEED`` ran as row INDEX (mbcbf.sim.families.family_episode: that scenario, seed SEED + INDEX, the eval's
    duration and the building margin of ``--overlay``).  A bad name exits 2 with the reason."""
    from .families import family_episode, parse_family_episode
    from .scenarios import load_scenario, scenario_path

    try:
        parsed = None if scenario_path(args.scenario).exists() else parse_family_episode(args.scenario)
        if parsed is not None:
            duration = args.duration if args.duration is not None else ev.duration
            scenario, seed = family_episode(args.scenario, args.seed, duration, buildings)
            return scenario, seed, {"family": parsed[0], "index": parsed[1], "family_seed": args.seed}
        return load_scenario(args.scenario), args.seed, None
    except ValueError as err:
        print(f"mbcbf sim: error: argument scenario: {err}", file=sys.stderr)
        raise SystemExit(2) from None


def _write_run_yaml(args, out, run, filter_config, sim_used, selectors, options, start) -> str:
    """OUT/run.yaml (mbcbf.sim.run_record): the command line, commit, date, versions and every setting as used;
    ``sim_used`` is (sim, driver, labels, eval, driver_metrics, buildings, blocked) as the run used them, ``start``
    the date and git state at its start (run_record.started)."""
    from . import run_record
    from .selectors import LEARNED, describe_options

    sim, drv, labels, ev, dmc, buildings, blocked = sim_used
    learned = describe_options(LEARNED, **options) if LEARNED in selectors else None
    given = getattr(args, "intention_config", None)
    paths = {"config": args.config, "sim_config": str(args.sim_config), "overlay": getattr(args, "overlay", None),
             "model": getattr(args, "model", None),
             "intention_config": getattr(given, "path", None) if given is not None else None,
             "defer_below": getattr(args, "defer_below", None), "rerun": getattr(args, "rerun", None)}
    doc = run_record.record(getattr(args, "command", "eval"), run, filter_config,
                            run_record.sim_sections(sim, drv, labels, ev, dmc, buildings, blocked),
                            learned=learned, paths=paths, start=start)
    return run_record.write(out, doc)


INTENTION_YAML = ("config", "intention.yaml")  # repo_path of the intention YAML the "learned" selector reads


class PredictorSection(dict):
    """The predictor section of an intention YAML, and ``path``, the file it came from."""

    path = ""


def _intention_predictor(path: str) -> PredictorSection:
    """argparse type of ``--intention-config``: the ``predictor`` section of that intention YAML, as a mapping (its
    keys and values are checked by the learned selector's ``check_options`` before anything runs:
    ``_check_predictor``); a missing file, invalid YAML or a missing section is an error naming the flag."""
    from ..config import yaml_section

    try:
        section = PredictorSection(yaml_section(path, "predictor"))
    except OSError as err:
        raise argparse.ArgumentTypeError(f"cannot read {path!r}: {err.strerror or err}") from None
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    section.path = path
    return section


def _defer_below(text: str) -> float:
    """argparse type of ``--defer-below``: a number in [0, 1] (PredictorConfig.defer_below's rule)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number in [0, 1]; got {text!r}") from None
    if not 0.0 <= value <= 1.0:  # NaN fails too
        raise argparse.ArgumentTypeError(f"must be in [0, 1] (0: never defer); got {text!r}")
    return value


def _learned_options(args):
    """Options for the "learned" selector from the command line: ``--model PATH``, and ``predictor`` (a mapping)
    when ``--intention-config PATH`` or ``--defer-below P`` is given: that file's predictor section (default
    config/intention.yaml's) with defer_below replaced by P.  Without them the selector reads config/intention.yaml
    itself."""
    from ..config import repo_path, yaml_section

    options = {"model": args.model} if getattr(args, "model", None) else {}
    predictor = getattr(args, "intention_config", None)
    defer = getattr(args, "defer_below", None)
    if defer is not None:
        predictor = dict(yaml_section(repo_path(*INTENTION_YAML), "predictor") if predictor is None else predictor,
                         defer_below=defer)
    if predictor is not None:
        options["predictor"] = predictor
    return options


def _check_predictor(args, options) -> None:
    """Refuse a bad predictor (from --intention-config / --defer-below) before anything runs, naming the flag:
    the registered "learned" factory's ``check_options`` (mbcbf.sim.selectors.check_options) validates it."""
    from .selectors import LEARNED, check_options

    if "predictor" not in options:
        return
    try:
        check_options(LEARNED, predictor=options["predictor"])
    except (TypeError, ValueError) as err:
        given = getattr(args, "intention_config", None)
        if given is not None:
            flag = "--intention-config"
            path = getattr(given, "path", "")
            err = f"{path}: {err}" if path else err
        else:
            flag = f"--defer-below (with {'/'.join(INTENTION_YAML)}'s predictor)"
        print(f"mbcbf {getattr(args, 'command', 'eval')}: error: argument {flag}: {err}", file=sys.stderr)
        raise SystemExit(2) from None


def _predictor_flags_unused(args, selectors) -> None:
    """Say on stderr when --intention-config / --defer-below are given but no 'learned' selector runs."""
    from .selectors import LEARNED

    given = [flag for flag, dest in (("--intention-config", "intention_config"), ("--defer-below", "defer_below"))
             if getattr(args, dest, None) is not None]
    if given and LEARNED not in selectors:
        print(f"mbcbf {getattr(args, 'command', 'eval')}: {' and '.join(given)} only set the 'learned' selector, "
              "which this run does not include", file=sys.stderr)


def _learned_ready(config_path, options=None, overlay=None) -> bool:
    """Whether the "learned" selector can be built now (on the filter of ``config_path`` with ``overlay``); says why
    not on stderr."""
    from .. import BackupFilter
    from .selectors import LEARNED, SelectorContext, make_selector

    try:
        make_selector(LEARNED, SelectorContext(BackupFilter(_filter_config(config_path, overlay))),
                      **(options or {}))
    except ValueError as err:  # no intention module, or no usable model file
        print(f"mbcbf eval: leaving out selector 'learned': {err}", file=sys.stderr)
        return False
    return True


def _eval_settings(args):
    """What ``mbcbf eval`` runs with, from the command line: a mapping of run_eval's keyword arguments
    (selectors, n, seed, duration, families, filter_config, sim, driver_params, selector_options, metrics_config,
    buildings, blocked) and ``labels``, ``eval``."""
    from .config import load_blocked, load_buildings, load_driver_metrics, load_sim_yaml
    from .selectors import LEARNED

    _check_predictor(args, _learned_options(args))
    sim, drv, labels, ev = load_sim_yaml(args.sim_config)
    sim = _with_walls(sim, args)
    if args.selectors:
        selectors = _selector_list(args.selectors)
    else:
        selectors = list(ev.selectors)
        if LEARNED not in selectors and _learned_ready(args.config, _learned_options(args), args.overlay):
            selectors.append(LEARNED)
    _predictor_flags_unused(args, selectors)
    families = None
    if args.families:
        from .families import family_names

        families = family_names(args.families)
    return {"selectors": selectors, "n": args.n if args.n is not None else ev.n,
            "seed": args.seed if args.seed is not None else ev.seed,
            "duration": args.duration if args.duration is not None else ev.duration, "families": families,
            "filter_config": _filter_config(args.config, args.overlay), "sim": sim, "driver_params": drv,
            "selector_options": _learned_options(args), "metrics_config": load_driver_metrics(args.sim_config),
            "buildings": load_buildings(args.sim_config, args.overlay), "blocked": load_blocked(args.sim_config),
            "labels": labels, "eval": ev}


# flags --rerun takes from run.yaml (and --from-episodes)
RERUN_EXCLUSIVE = ("n", "seed", "families", "selectors", "duration", "model", "intention_config", "defer_below",
                   "walls_as_discs", "from_episodes", "overlay")


def _rerun_error(message: str):
    print(f"mbcbf eval: error: argument --rerun: {message}", file=sys.stderr)
    raise SystemExit(2)


def _rerun_settings(args):
    """``_eval_settings`` from an earlier run's run.yaml (``--rerun PATH``): every setting is the record's; a flag
    that would change one is refused, and so is a model whose sha256 differs; another commit or a dirty tree is
    warned about."""
    from . import run_record
    from .selectors import parse_spec

    clash = ["--" + name.replace("_", "-") for name in RERUN_EXCLUSIVE if getattr(args, name, None) is not None]
    clash += [flag for flag, dest, default in (("--config", "config", DEFAULT_FILTER_YAML),
                                               ("--sim-config", "sim_config", str(SIM_YAML)))
              if str(getattr(args, dest)) != default]
    if clash:
        _rerun_error(f"takes every setting from the run.yaml; cannot be combined with {', '.join(clash)}")
    try:
        doc = run_record.read(args.rerun)
        if doc["command"] != "eval":
            raise ValueError(f"{args.rerun} records an 'mbcbf {doc['command']}' run, not an eval")
        c = run_record.configs(doc)
        options = run_record.selector_options(doc)
    except (OSError, ValueError, TypeError, KeyError) as err:
        _rerun_error(str(err))
    for note in run_record.differences(doc):
        print(f"mbcbf eval: --rerun: note: {note}; the numbers may differ", file=sys.stderr)
    run = doc["run"]
    return {"selectors": [parse_spec(str(s)) for s in run["selectors"]], "n": int(run["n"]),
            "seed": int(run["seed"]), "duration": float(run["duration"]), "families": run["families"],
            "filter_config": c["filter"], "sim": c["sim"], "driver_params": c["driver"],
            "selector_options": options or {}, "metrics_config": c["driver_metrics"], "buildings": c["buildings"],
            "blocked": c["blocked"], "labels": c["labels"], "eval": c["eval"]}


def cmd_eval(args) -> int:
    from .config import load_driver_metrics
    from .evaluation import markdown_table, run_eval, summarise, write_tables

    if args.from_episodes and not getattr(args, "rerun", None):
        from .evaluation import read_episodes, write_driver_tables

        # runs nothing, so it writes no run.yaml (the folder's run.yaml, if any, stays the run's)
        dmc = load_driver_metrics(args.sim_config)
        paths = write_driver_tables(read_episodes(args.from_episodes), Path(args.out), dmc)
        print(f"wrote {', '.join(str(p) for p in paths.values())}")
        return 0
    from .run_record import started

    start = started()
    register_learned()
    settings = _rerun_settings(args) if getattr(args, "rerun", None) else _eval_settings(args)
    kwargs = {k: v for k, v in settings.items() if k not in ("labels", "eval")}
    rows = run_eval(progress=not args.no_progress, **kwargs)
    paths = write_tables(rows, args.out, settings["metrics_config"])
    run = {k: settings[k] for k in ("selectors", "families", "n", "seed", "duration")}
    paths["run"] = _write_run_yaml(args, args.out, run, settings["filter_config"],
                                   (settings["sim"], settings["driver_params"], settings["labels"], settings["eval"],
                                    settings["metrics_config"], settings["buildings"], settings["blocked"]),
                                   settings["selectors"], settings["selector_options"], start)
    sys.stdout.write(markdown_table(summarise(rows)))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def register(subparsers) -> None:
    """Add ``sim`` and ``eval`` to the mbcbf command."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--config", default=DEFAULT_FILTER_YAML,
                        help="filter YAML (section 'filter'; a run.yaml's filter section too)")
    common.add_argument("--sim-config", default=str(SIM_YAML), help="simulation YAML (config/sim.yaml)")
    common.add_argument("--overlay", type=_overlay, default=None, metavar="PATH",
                        help="a node-keyed YAML as the launch files load it, e.g. config/scene_building.yaml (the "
                             "building profile): its safety_filter.filter section over --config's filter, key by key, "
                             "and its static_obstacles.margin as the building families' margin")
    common.add_argument("--walls-as-discs", type=float, default=None, metavar="M",
                        help="the filter sees walls and box edges as discs every M metres (the discs-only baseline; "
                             "default: config/sim.yaml sim.walls_as_discs)")
    common.add_argument("--model", default=None, metavar="PATH",
                        help="intention model for the 'learned' selector (default models/intent-lstm.pt)")
    common.add_argument("--intention-config", type=_intention_predictor, default=None, metavar="PATH",
                        help="intention YAML whose 'predictor' section (defer_below, warmup, hysteresis, ...) the "
                             "'learned' selector runs with (default config/intention.yaml; the model's features "
                             "come from the model file)")
    common.add_argument("--defer-below", type=_defer_below, default=None, metavar="P",
                        help="the 'learned' selector requests least intervention while the model's top softmax "
                             "probability is below P, in [0, 1] (0: never defer; default: the intention YAML's "
                             "predictor.defer_below)")
    p = subparsers.add_parser("sim", parents=[common], help="simulate one scenario and plot it",
                              description="Run one scenario and write metrics.json, trajectory.png, safety.png, "
                                          "backup.png and run.yaml (what the run ran with).")
    p.add_argument("scenario", help="scenario YAML, a name under config/scenarios/ (e.g. pass-left), or FAMILY/INDEX "
                                    "(e.g. lab/12): row INDEX of an `mbcbf eval --families FAMILY` run's episodes.csv")
    p.add_argument("--selector", default="0", help="0|1|2|least-intervention|oracle|learned (default 0)")
    p.add_argument("--seed", type=int, default=0,
                   help="episode seed (driver and odometry noise); for FAMILY/INDEX the eval's --seed (the episode "
                        "runs with seed + INDEX, as that eval ran it)")
    p.add_argument("--duration", type=float, default=None, help="override the scenario's duration [s]")
    p.add_argument("--hindsight", action="store_true", help="also compute hindsight labels (slow)")
    p.add_argument("--out", default=None, help="output folder (default out/sim-<scenario>-<selector>)")
    p.set_defaults(func=cmd_sim)
    p = subparsers.add_parser("eval", parents=[common], help="compare selectors on seeded scenarios",
                              description="Run N seeded random scenarios (or N per named family) for each selector; "
                                          "write summary.md, summary.csv, episodes.csv, reach.png (random), "
                                          "families.png, the driver metrics driver.md, driver.csv, driver.png, "
                                          "and run.yaml: what the run ran with (mbcbf.sim.run_record).")
    p.add_argument("--n", type=int, default=None,
                   help="number of random scenarios, or of scenarios per family (default: config/sim.yaml)")
    p.add_argument("--families", default=None,
                   help="'all' (open space), 'buildings' (corridor, doorway, doorway-narrow, room, lab) or a "
                        "comma-separated list of the named families of mbcbf.sim.families instead of random scenarios")
    p.add_argument("--seed", type=int, default=None, help="base seed (default: config/sim.yaml)")
    p.add_argument("--selectors", default=None, help="comma-separated, e.g. 0,1,2,least-intervention,oracle")
    p.add_argument("--duration", type=float, default=None, help="episode length [s]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--from-episodes", default=None, metavar="CSV",
                   help="run nothing: write the driver tables (driver.md, driver.csv, driver.png) of an "
                        "episodes.csv an earlier eval wrote")
    p.add_argument("--rerun", default=None, metavar="RUN_YAML",
                   help="run the evaluation an earlier run's run.yaml records, with every setting from it (the "
                        "configs as used, the model checked by its sha256); only --out and --no-progress may be "
                        "given with it")
    p.add_argument("--out", default="out/eval", help="output folder (default out/eval)")
    p.set_defaults(func=cmd_eval)
